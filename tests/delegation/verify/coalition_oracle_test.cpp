// Tests of the oracle side of coalition nodes (docs/tst-format.md, "Coalition nodes"): the
// independent verifier's coalition checks (delegation/verify/verifier.h), each one made to fire
// by a mutation of a correct answer, and the brute force (delegation/verify/brute_force.h)
// against hand-computed optima (a two-member coalition; one platform covering two skills
// beating two) and against a naive enumeration written here (every platform set passing this
// file's own reading of the cover rules x every order of every timeline, each evaluated from
// scratch), on random tiny instances with non-metric travel.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <random>

#include "delegation/verify/brute_force.h"
#include "delegation/verify/verifier.h"
#include "tests/test_scale.h"
#include "vehicles/cost/table_cost_model.h"

namespace tstsim::verify {
namespace coalition_oracle_test {

constexpr std::int64_t kS = 1'000'000'000;
using Times = std::pair<std::int64_t, std::int64_t>;

Member member(const std::string& name, std::set<std::string, std::less<>> caps) {
  Member m;
  m.model.name = name;
  m.model.capabilities = std::move(caps);
  m.model.start_place = "D";
  m.start.place = "D";
  m.start.airborne = true;
  return m;
}

// An "inspect" action at `place` needing `caps`, optionally a coalition.
tst::NodeId inspect(tst::Tst& t, tst::NodeId parent, const std::string& place,
                    std::vector<std::string> caps, std::optional<tst::Coalition> co = {}) {
  const tst::NodeId id = t.add_action(parent, "inspect");
  t.set_param(id, "place", tst::Param::of_text(place));
  t.node(id).capabilities = std::move(caps);
  t.node(id).coalition = std::move(co);
  return id;
}

// The answer built from a timeline configuration: its earliest schedule (evaluate), leaders
// the first member in fleet order, composites owned by the first platform.
Answer answer_of(const Problem& p, const std::map<std::string, std::vector<tst::NodeId>>& lines,
                 const std::map<tst::NodeId, std::vector<std::string>>& members) {
  Answer a;
  a.timelines = lines;
  a.members_of = members;
  for (const auto& [platform, line] : lines)
    for (tst::NodeId x : line)
      if (!a.platform_of.count(x) || p.member_index(platform) < p.member_index(a.platform_of[x]))
        a.platform_of[x] = platform;
  for (tst::NodeId x : p.tst->preorder())
    if (!a.platform_of.count(x)) a.platform_of[x] = p.team.front().model.name;
  const Evaluation e = evaluate(p, lines);
  a.times = e.times;
  a.completion_ns = e.completion_ns;
  a.makespan_ns = e.makespan_ns;
  return a;
}

// One coalition node X at A covering {cam, relay}: P1 {cam} (travel 10 s, 70 s), P2 {relay}
// (travel 20 s, 60 s), P3 {cam} (travel 10 s, 30 s), P4 plain. The optimum is {P2, P3}: ts 20 s
// (P2 arrives last), te 80 s (P2's duration is the longer); makespan 80 s ({P1, P2}: 90 s).
struct Pair {
  tst::Tst tst;
  vehicles::TableCostModel cost;
  Problem problem;
  tst::NodeId root = tst::kNoNode, x = tst::kNoNode;

  Pair(const Pair&) = delete;
  Pair& operator=(const Pair&) = delete;
  Pair() {
    root = tst.add_root(tst::NodeKind::kConcurrent);
    x = inspect(tst, root, "A", {"fly"}, tst::Coalition{{"cam", "relay"}});
    for (const char* p : {"P1", "P3", "P4"}) cost.set_travel(p, "D", "A", 10);
    cost.set_travel("P2", "D", "A", 20);
    cost.set_duration("P1", "inspect@A", 70);
    cost.set_duration("P2", "inspect@A", 60);
    cost.set_duration("P3", "inspect@A", 30);
    cost.set_duration("P4", "inspect@A", 5);
    problem.tst = &tst;
    problem.cost = &cost;
    problem.team = {member("P1", {"fly", "cam"}), member("P2", {"fly", "relay"}),
                    member("P3", {"fly", "cam"}), member("P4", {"fly"})};
  }
  // The hand-computed optimum.
  [[nodiscard]] Answer good() const {
    Answer a;
    a.platform_of = {{root, "P2"}, {x, "P2"}};
    a.members_of = {{x, {"P2", "P3"}}};
    a.timelines = {{"P2", {x}}, {"P3", {x}}};
    a.times = {{root, {0, 80 * kS}}, {x, {20 * kS, 80 * kS}}};
    a.completion_ns = {{"P2", 80 * kS}, {"P3", 80 * kS}};
    a.makespan_ns = 80 * kS;
    return a;
  }
};

TEST(CoalitionOracleTest, OptimumNeedsATwoMemberCoalition) {
  Pair f;
  const Verdict v = verify(f.problem, f.good());
  EXPECT_TRUE(v.ok()) << v.text;
  const BruteForceResult b = brute_force(f.problem);
  ASSERT_TRUE(b.feasible());
  EXPECT_EQ(b.best_makespan_ns, 80 * kS);
  EXPECT_EQ(b.best_members_of,
            (std::map<tst::NodeId, std::vector<std::string>>{{f.x, {"P2", "P3"}}}));
  EXPECT_EQ(b.best_timelines,
            (std::map<std::string, std::vector<tst::NodeId>>{{"P2", {f.x}}, {"P3", {f.x}}}));
  // The brute force's answer is the hand-computed one.
  const Answer a = answer_of(f.problem, b.best_timelines, b.best_members_of);
  EXPECT_EQ(a.times.at(f.x), (Times{20 * kS, 80 * kS}));
  EXPECT_TRUE(verify(f.problem, a).ok()) << verify(f.problem, a).text;
  // Without a relay holder there is no allocation.
  f.problem.team[1].available = false;
  EXPECT_FALSE(brute_force(f.problem).feasible());
}

// X at A covers {cam, relay}: P1 holds both (50 s), P2 {cam} and P3 {relay} 20 s each; Y at B
// needs cam (P2 30 s, P1 200 s). Travel 10 s everywhere. X = {P2, P3} then Y on P2 ends at 70 s;
// X = {P1} with Y on P2 ends at 60 s: one platform covering two skills is the optimum (the
// split of the task into one action per skill could not express it).
TEST(CoalitionOracleTest, OnePlatformCoveringTwoSkillsBeatsTwo) {
  tst::Tst t;
  vehicles::TableCostModel cost;
  const tst::NodeId root = t.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId x = inspect(t, root, "A", {"fly"}, tst::Coalition{{"cam", "relay"}});
  const tst::NodeId y = inspect(t, root, "B", {"fly", "cam"});
  for (const char* a : {"D", "A", "B"})
    for (const char* b : {"D", "A", "B"}) cost.set_travel("*", a, b, 10);
  cost.set_duration("P1", "inspect@A", 50);
  cost.set_duration("*", "inspect@A", 20);
  cost.set_duration("P1", "inspect@B", 200);
  cost.set_duration("*", "inspect@B", 30);
  Problem p;
  p.tst = &t;
  p.cost = &cost;
  p.team = {member("P1", {"fly", "cam", "relay"}), member("P2", {"fly", "cam"}),
            member("P3", {"fly", "relay"})};
  const BruteForceResult b = brute_force(p);
  ASSERT_TRUE(b.feasible());
  EXPECT_EQ(b.best_makespan_ns, 60 * kS);
  EXPECT_EQ(b.best_members_of, (std::map<tst::NodeId, std::vector<std::string>>{{x, {"P1"}}}));
  EXPECT_EQ(b.best_timelines,
            (std::map<std::string, std::vector<tst::NodeId>>{{"P1", {x}}, {"P2", {y}}}));
  const Answer a = answer_of(p, b.best_timelines, b.best_members_of);
  EXPECT_TRUE(verify(p, a).ok()) << verify(p, a).text;
  // The two-member answer is valid too, and worse.
  const Answer two = answer_of(p, {{"P2", {x, y}}, {"P3", {x}}}, {{x, {"P2", "P3"}}});
  EXPECT_TRUE(verify(p, two).ok()) << verify(p, two).text;
  EXPECT_EQ(two.makespan_ns, 70 * kS);
  // {P1, P2} is not minimal (P2 can be dropped): rejected, and never the brute force's answer.
  const Answer extra = answer_of(p, {{"P1", {x}}, {"P2", {x, y}}}, {{x, {"P1", "P2"}}});
  const Verdict v = verify(p, extra);
  EXPECT_EQ(v.kind, Verdict::Kind::kBadCoalition);
  EXPECT_NE(v.text.find("not a minimal cover: P2 can be dropped"), std::string::npos) << v.text;
}

TEST(CoalitionOracleTest, NonMinimalAnswerIsRejected) {
  Pair f;
  // {P1, P2, P3}: covers, but P1 (or P3) can be dropped.
  Answer a = answer_of(f.problem, {{"P1", {f.x}}, {"P2", {f.x}}, {"P3", {f.x}}},
                       {{f.x, {"P1", "P2", "P3"}}});
  Verdict v = verify(f.problem, a);
  EXPECT_EQ(v.kind, Verdict::Kind::kBadCoalition);
  EXPECT_EQ(v.text, "N1's members P1, P2, P3 are not a minimal cover: P1 can be dropped");
  EXPECT_EQ(v.platform, "P1");
  // {P2, P3, P4}: P4 holds nothing of the cover.
  a = answer_of(f.problem, {{"P2", {f.x}}, {"P3", {f.x}}, {"P4", {f.x}}},
                {{f.x, {"P2", "P3", "P4"}}});
  v = verify(f.problem, a);
  EXPECT_EQ(v.kind, Verdict::Kind::kBadCoalition);
  EXPECT_NE(v.text.find("P4 can be dropped"), std::string::npos) << v.text;
}

// Each check of the verifier on coalition nodes, made to fire alone by one mutation of the
// hand-computed answer (or of the problem).
TEST(CoalitionOracleTest, EveryCoalitionCheckFiresAndIsNamed) {
  using K = Verdict::Kind;
  struct Case {
    const char* what;
    std::function<void(Pair&, Answer&)> mutate;
    K kind;
    const char* text;      // a substring of the verdict's text
    const char* platform;  // the verdict's platform
  };
  const std::vector<Case> cases = {
      {"no members", [](Pair& g, Answer& a) { a.members_of.erase(g.x); }, K::kBadCoalition,
       "N1 is a coalition node without members", "P2"},
      {"empty members", [](Pair& g, Answer& a) { a.members_of[g.x].clear(); }, K::kBadCoalition,
       "N1 is a coalition node without members", "P2"},
      {"members on a single node", [](Pair& g, Answer&) { g.tst.node(g.x).coalition.reset(); },
       K::kBadCoalition, "N1 has members but is not a coalition node", "P2"},
      {"member not in the team",
       [](Pair& g, Answer& a) {
         a.members_of[g.x] = {"P2", "P9"};
         a.timelines.erase("P3");
         a.timelines["P9"] = {g.x};
       },
       K::kBadAllocation, "N1 is allocated to P9, which is not in the team", "P9"},
      {"member not available", [](Pair& g, Answer&) { g.problem.team[2].available = false; },
       K::kBadAllocation, "N1 is allocated to P3, which is not available", "P3"},
      {"member lacks the node's own capabilities",
       [](Pair& g, Answer&) {
         g.tst.node(g.x).capabilities = {"fly", "armour"};
       },
       K::kBadAllocation, "N1 (inspect) is allocated to P2, which lacks armour", "P2"},
      {"members do not cover",
       [](Pair& g, Answer& a) {
         a.members_of[g.x] = {"P1", "P3"};
         a.platform_of[g.x] = "P1";
         a.timelines = {{"P1", {g.x}}, {"P3", {g.x}}};
       },
       K::kBadCoalition, "N1's members P1, P3 do not cover relay", "P1"},
      {"not minimal",
       [](Pair& g, Answer& a) {
         a.members_of[g.x] = {"P1", "P2", "P3"};
         a.platform_of[g.x] = "P1";
         a.timelines["P1"] = {g.x};
       },
       K::kBadCoalition, "are not a minimal cover: P1 can be dropped", "P1"},
      {"size above max", [](Pair& g, Answer&) { g.tst.node(g.x).coalition->max_size = 1; },
       K::kBadCoalition, "N1 has 2 members; its size is 1..1", "P2"},
      {"size below min", [](Pair& g, Answer&) { g.tst.node(g.x).coalition->min_size = 3; },
       K::kBadCoalition, "N1 has 2 members; its size is 3..any", "P2"},
      {"leader not the first member", [](Pair& g, Answer& a) { a.platform_of[g.x] = "P3"; },
       K::kBadCoalition, "N1's leader is P3 but its first member is P2", "P3"},
      {"members not in fleet order",
       [](Pair& g, Answer& a) {
         a.members_of[g.x] = {"P3", "P2"};
       },
       K::kBadCoalition, "N1's members are not distinct in fleet order (P2 after P3)", "P2"},
      {"member twice",
       [](Pair& g, Answer& a) {
         a.members_of[g.x] = {"P2", "P2"};
       },
       K::kBadCoalition, "not distinct in fleet order", "P2"},
      {"not on a member's timeline", [](Pair&, Answer& a) { a.timelines.erase("P3"); },
       K::kBadTimeline, "N1 is not on member P3's timeline", "P3"},
      {"on a non-member's timeline", [](Pair& g, Answer& a) { a.timelines["P4"] = {g.x}; },
       K::kBadTimeline, "N1 is on P4's timeline but allocated to P2, P3", "P4"},
      {"twice on a member's timeline",
       [](Pair& g, Answer& a) {
         a.timelines["P3"] = {g.x, g.x};
       },
       K::kBadTimeline, "N1 is on a timeline twice", "P3"},
      {"a member's travel to the node",
       [](Pair& g, Answer& a) {
         a.times[g.x] = {10 * kS, 70 * kS};  // P3 arrives at 10 s, P2 only at 20 s
         a.times[g.root] = {0, 70 * kS};
       },
       K::kViolated, "N1 starts 10.0 s", "P2"},
      {"a member's duration bound",
       [](Pair& g, Answer& a) {
         a.times[g.x] = {20 * kS, 50 * kS};  // P3's 30 s holds, P2's 60 s does not
         a.times[g.root] = {0, 50 * kS};
       },
       K::kViolated, "N1 ends 50.0 s", "P2"},
      {"a member's completion", [](Pair&, Answer& a) { a.completion_ns["P3"] = 90 * kS; },
       K::kCompletion, "P3 completes at 90.0 s as reported; rebuilt: 80.0 s", "P3"},
      {"not the earliest times",
       [](Pair& g, Answer& a) {
         a.times[g.x] = {20 * kS, 90 * kS};
         a.times[g.root] = {0, 90 * kS};
         a.completion_ns = {{"P2", 90 * kS}, {"P3", 90 * kS}};
         a.makespan_ns = 90 * kS;
       },
       K::kNotEarliest, ".te is 90.0 s; the earliest solution has 80.0 s", ""},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    Pair f;
    Answer a = f.good();
    c.mutate(f, a);
    const Verdict v = verify(f.problem, a);
    EXPECT_EQ(v.kind, c.kind) << to_string(v.kind) << ": " << v.text;
    EXPECT_NE(v.text.find(c.text), std::string::npos) << v.text;
    EXPECT_EQ(v.platform, c.platform) << v.text;
  }
}

// ---- brute force against a naive enumeration written here ----------------------------------

// This file's own reading of the cover rules: every member holds the node's own capabilities,
// the members hold every capability of covers, none can be dropped, size within bounds.
bool valid_members(const Problem& p, tst::NodeId n, const std::vector<int>& who) {
  const tst::Node& x = p.tst->node(n);
  const std::vector<std::string> base = p.tst->required_capabilities(n);
  auto holds = [&](int m, const std::string& c) { return p.team[m].model.has(c); };
  for (int m : who) {
    if (!p.team[m].available) return false;
    for (const auto& c : base)
      if (!holds(m, c)) return false;
  }
  if (!x.coalition) return who.size() == 1;
  const tst::Coalition& co = *x.coalition;
  auto covers_without = [&](int skip) {
    for (const auto& c : co.covers) {
      bool any = false;
      for (int m : who)
        if (m != skip && holds(m, c)) any = true;
      if (!any) return false;
    }
    return true;
  };
  if (!covers_without(-1)) return false;
  for (int m : who)
    if (covers_without(m)) return false;
  const int size = static_cast<int>(who.size());
  return size >= co.min_size && (co.max_size == 0 || size <= co.max_size);
}

struct Naive {
  bool feasible = false;
  std::int64_t best = std::numeric_limits<std::int64_t>::max();
};

// Every platform subset of every node (kept when valid_members) x every order of every
// timeline, each configuration evaluated from scratch.
Naive naive(const Problem& p) {
  Naive out;
  const Network net(p);
  const std::vector<tst::NodeId> nodes = net.timeline_nodes();
  const int team = static_cast<int>(p.team.size());
  std::vector<std::vector<tst::NodeId>> lines(p.team.size());
  std::function<void(std::size_t)> orders = [&](std::size_t m) {
    if (m == lines.size()) {
      std::map<std::string, std::vector<tst::NodeId>> timelines;
      for (std::size_t k = 0; k < lines.size(); ++k)
        if (!lines[k].empty()) timelines[p.team[k].model.name] = lines[k];
      const Evaluation e = evaluate(p, timelines);
      if (e.consistent && e.makespan_ns < out.best) {
        out.feasible = true;
        out.best = e.makespan_ns;
      }
      return;
    }
    const std::vector<tst::NodeId> line = lines[m];
    std::sort(lines[m].begin(), lines[m].end());
    do {
      orders(m + 1);
    } while (std::next_permutation(lines[m].begin(), lines[m].end()));
    lines[m] = line;
  };
  std::function<void(std::size_t)> assign = [&](std::size_t i) {
    if (i == nodes.size()) {
      orders(0);
      return;
    }
    for (int mask = 1; mask < (1 << team); ++mask) {
      std::vector<int> who;
      for (int m = 0; m < team; ++m)
        if (mask & (1 << m)) who.push_back(m);
      if (!valid_members(p, nodes[i], who)) continue;
      for (int m : who) lines[m].push_back(nodes[i]);
      assign(i + 1);
      for (int m : who) lines[m].pop_back();
    }
  };
  assign(0);
  return out;
}

// Random tiny instances: 4 platforms with random skills of {a, b, c} (each with probability
// 2/3), 2 or 3 inspect nodes under
// a sequence or a concurrent root (sometimes with a precedence), each a coalition with
// probability 2/3 (random covers and size bounds), random durations per platform and random
// (non-metric, asymmetric) travel per platform.
struct Tiny {
  tst::Tst tst;
  vehicles::TableCostModel cost;
  Problem problem;
  Tiny(const Tiny&) = delete;
  Tiny& operator=(const Tiny&) = delete;
  explicit Tiny(std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    const std::vector<std::string> skills = {"a", "b", "c"};
    const std::vector<std::string> places = {"D", "A", "B", "C"};
    const int platforms = 4;
    for (int k = 0; k < platforms; ++k) {
      std::set<std::string, std::less<>> caps{"fly"};
      for (const auto& s : skills)
        if (pick(0, 2) != 0) caps.insert(s);
      problem.team.push_back(member("P" + std::to_string(k + 1), caps));
      if (pick(0, 5) == 0) problem.team.back().available = false;
    }
    const tst::NodeId root =
        tst.add_root(pick(0, 1) ? tst::NodeKind::kSequence : tst::NodeKind::kConcurrent);
    const int count = pick(2, 3);
    std::vector<tst::NodeId> ids;
    for (int i = 0; i < count; ++i) {
      std::optional<tst::Coalition> co;
      if (pick(0, 2) != 0) {
        tst::Coalition c;
        for (const auto& s : skills)
          if (pick(0, 1)) c.covers.push_back(s);
        if (c.covers.empty()) c.covers.push_back(skills[pick(0, 2)]);
        if (c.covers.size() > 1 && pick(0, 2) == 0) c.min_size = 2;
        if (pick(0, 3) == 0) c.max_size = pick(c.min_size, 2);
        co = c;
      }
      const std::string place = places[1 + pick(0, 2)];
      ids.push_back(inspect(tst, root, place, {"fly"}, co));
    }
    if (tst.node(root).kind == tst::NodeKind::kConcurrent && pick(0, 1))
      (void)tst.add_tree_constraint(
          tst::TemporalConstraint::precedence(tst::TimeRef::te(ids[0]), tst::TimeRef::ts(ids[1])));
    for (int k = 0; k < platforms; ++k) {
      const std::string name = "P" + std::to_string(k + 1);
      for (const auto& a : places) {
        for (const auto& b : places) cost.set_travel(name, a, b, a == b ? 0 : pick(1, 40));
        if (a != "D") cost.set_duration(name, "inspect@" + a, pick(5, 60));
      }
    }
    problem.tst = &tst;
    problem.cost = &cost;
  }
};

TEST(CoalitionOracleTest, BruteForceSameVerdictAndOptimumAsNaiveEnumeration) {
  constexpr std::uint64_t kFull = 300;
  const std::uint64_t n = test::scaled_count(kFull);
  int feasible = 0, infeasible = 0, coalitions_used = 0, multi_member = 0;
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Tiny f(seed);
    const Naive nv = naive(f.problem);
    const BruteForceResult b = brute_force(f.problem);
    ASSERT_EQ(b.feasible(), nv.feasible);
    (nv.feasible ? feasible : infeasible) += 1;
    if (!nv.feasible) continue;
    EXPECT_EQ(b.best_makespan_ns, nv.best);
    // The members reported are those on the timelines, and pass this file's rules.
    for (const auto& [node, who] : b.best_members_of) {
      ++coalitions_used;
      if (who.size() > 1) ++multi_member;
      std::vector<int> idx;
      for (const auto& w : who) {
        idx.push_back(f.problem.member_index(w));
        const auto& line = b.best_timelines.at(w);
        EXPECT_NE(std::find(line.begin(), line.end(), node), line.end());
      }
      EXPECT_TRUE(std::is_sorted(idx.begin(), idx.end()));
      EXPECT_TRUE(valid_members(f.problem, node, idx));
    }
    const Answer a = answer_of(f.problem, b.best_timelines, b.best_members_of);
    EXPECT_EQ(a.makespan_ns, b.best_makespan_ns);
    const Verdict v = verify(f.problem, a);
    EXPECT_TRUE(v.ok()) << v.text;
    BruteForceOptions first;
    first.optimum = false;
    EXPECT_TRUE(brute_force(f.problem, first).feasible());
  }
  std::printf(
      "coalition brute force vs naive: %d feasible, %d infeasible, %d coalition nodes in "
      "optima (%d with several members)\n",
      feasible, infeasible, coalitions_used, multi_member);
  EXPECT_GT(feasible, test::scaled_threshold(180, n, kFull));
  EXPECT_GT(infeasible, test::scaled_threshold(40, n, kFull));
  EXPECT_GT(multi_member, test::scaled_threshold(30, n, kFull));
}

}  // namespace coalition_oracle_test
}  // namespace tstsim::verify
