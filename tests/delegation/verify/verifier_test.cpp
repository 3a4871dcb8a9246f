// Tests of delegation/verify/verifier.h: a correct answer is verified with hand-computed times;
// every kind of wrong answer is caught and named (mutations of a correct answer, and the
// answers of the counterexamples 1 and 2); the rebuilt TST network agrees with the tst
// module's own builder (two independent implementations) on random TSTs.
#include "delegation/verify/verifier.h"

#include <gtest/gtest.h>

#include <functional>

#include "tests/delegation/test_scenarios.h"
#include "tests/test_scale.h"
#include "tst/stn.h"
#include "tst/stn_oracle.h"
#include "tst/tst_network.h"
#include "vehicles/cost/table_cost_model.h"

namespace tstsim::verify {
namespace {

constexpr std::int64_t kS = 1'000'000'000;

Member member(const std::string& name, std::set<std::string, std::less<>> caps,
              const std::string& start) {
  Member m;
  m.model.name = name;
  m.model.capabilities = std::move(caps);
  m.model.start_place = start;
  m.start.place = start;
  m.start.airborne = true;
  return m;
}

tst::NodeId deliver(tst::Tst& t, tst::NodeId parent, const std::string& from,
                    const std::string& to) {
  const tst::NodeId id = t.add_action(parent, "deliver-box");
  t.set_param(id, "from", tst::Param::of_text(from));
  t.set_param(id, "to", tst::Param::of_text(to));
  return id;
}

// P1 and P2 at D; a = deliver D->A (P1 30 s, P2 200 s), b = deliver D->B (P1 200 s, P2 50 s),
// zero travel everywhere; concurrent root.
struct Fixture {
  tst::Tst tst;
  vehicles::TableCostModel cost;
  Problem problem;
  tst::NodeId root = tst::kNoNode, a = tst::kNoNode, b = tst::kNoNode;

  Fixture(const Fixture&) = delete;
  Fixture& operator=(const Fixture&) = delete;
  Fixture() {
    root = tst.add_root(tst::NodeKind::kConcurrent);
    a = deliver(tst, root, "D", "A");
    b = deliver(tst, root, "D", "B");
    for (const char* x : {"D", "A", "B"})
      for (const char* y : {"D", "A", "B"}) cost.set_travel("*", x, y, 0);
    cost.set_duration("P1", "deliver-box@D>A", 30);
    cost.set_duration("P2", "deliver-box@D>A", 200);
    cost.set_duration("P1", "deliver-box@D>B", 200);
    cost.set_duration("P2", "deliver-box@D>B", 50);
    problem.tst = &tst;
    problem.cost = &cost;
    problem.team = {member("P1", {"fly", "carry-box"}, "D"),
                    member("P2", {"fly", "carry-box", "x"}, "D")};
  }

  // P1 [a] 0-30, P2 [b] 0-50: the earliest schedule, makespan 50 s.
  [[nodiscard]] Answer good() const {
    Answer ans;
    ans.platform_of = {{root, "P1"}, {a, "P1"}, {b, "P2"}};
    ans.timelines = {{"P1", {a}}, {"P2", {b}}};
    ans.times = {{root, {0, 50 * kS}}, {a, {0, 30 * kS}}, {b, {0, 50 * kS}}};
    ans.completion_ns = {{"P1", 30 * kS}, {"P2", 50 * kS}};
    ans.makespan_ns = 50 * kS;
    return ans;
  }
};

TEST(VerifierTest, HandComputedAnswerIsVerified) {
  Fixture f;
  const Verdict v = verify(f.problem, f.good());
  EXPECT_TRUE(v.ok()) << v.text;
  EXPECT_EQ(v.text, "verified");
  const Evaluation e = evaluate(f.problem, f.good().timelines);
  ASSERT_TRUE(e.consistent);
  EXPECT_EQ(e.makespan_ns, 50 * kS);
  EXPECT_EQ(e.times.at(f.a), (std::pair<std::int64_t, std::int64_t>{0, 30 * kS}));
}

TEST(VerifierTest, EveryMutationOfTheAnswerIsCaughtAndNamed) {
  using K = Verdict::Kind;
  struct Case {
    const char* what;
    std::function<void(Fixture&, Answer&)> mutate;
    K kind;
    const char* text;  // a substring of the verdict's text
  };
  const std::vector<Case> cases = {
      {"node without platform", [](Fixture& g, Answer& x) { x.platform_of.erase(g.a); },
       K::kBadAllocation, "N1 has no platform"},
      {"platform not in the team",
       [](Fixture& g, Answer& x) {
         x.platform_of[g.b] = "P9";
         x.timelines.erase("P2");
         x.timelines["P9"] = {g.b};
       },
       K::kBadAllocation, "allocated to P9, which is not in the team"},
      {"unavailable platform", [](Fixture& g, Answer&) { g.problem.team[1].available = false; },
       K::kBadAllocation, "P2, which is not available"},
      {"incapable platform",
       [](Fixture& g, Answer&) {
         g.tst.node(g.a).capabilities = {"fly", "carry-box", "x"};
       },
       K::kBadAllocation, "N1 (deliver-box) is allocated to P1, which lacks x"},
      {"timeline of another platform",
       [](Fixture& g, Answer& x) {
         x.timelines = {{"P1", {}}, {"P2", {g.a, g.b}}};
       },
       K::kBadTimeline, "N1 is on P2's timeline but allocated to P1"},
      {"node on no timeline", [](Fixture&, Answer& x) { x.timelines["P1"].clear(); },
       K::kBadTimeline, "N1 is on no timeline"},
      {"node twice",
       [](Fixture& g, Answer& x) {
         x.timelines["P1"] = {g.a, g.a};
       },
       K::kBadTimeline, "N1 is on a timeline twice"},
      {"action too short", [](Fixture& g, Answer& x) { x.times[g.a].second = 20 * kS; },
       K::kViolated,
       "N1 (deliver-box) D→A takes 30.0 s on P1 violated: N1 starts 0.0 s, N1 ends 20.0 s"},
      {"not the earliest",
       [](Fixture& g, Answer& x) {
         x.times[g.a] = {5 * kS, 35 * kS};
         x.completion_ns["P1"] = 35 * kS;
       },
       K::kNotEarliest, "N1.ts is 5.0 s; the earliest solution has 0.0 s"},
      {"completion", [](Fixture&, Answer& x) { x.completion_ns["P1"] = 40 * kS; }, K::kCompletion,
       "P1 completes at 40.0 s as reported; rebuilt: 30.0 s"},
      {"completion of an idle platform",
       [](Fixture& g, Answer& x) {
         g.problem.team.push_back(member("P3", {"fly"}, "D"));
         x.completion_ns["P3"] = 0;
       },
       K::kCompletion, "reported for P3, which has no action"},
      {"makespan", [](Fixture&, Answer& x) { x.makespan_ns = 30 * kS; }, K::kMakespan,
       "makespan 30.0 s as reported; max(completions, N0.te) is 50.0 s"},
      {"cost model refuses",
       [](Fixture& g, Answer&) { g.tst.set_param(g.b, "to", tst::Param::of_text("Z")); },
       K::kCostFailed,
       "P2 cannot do N2 (deliver-box) coming from D: an action the cost model cannot price (D→Z: "
       "no tabled duration of action type 'deliver-box' for P2"},
      {"tree constraint",
       [](Fixture& g, Answer&) {
         (void)g.tst.add_tree_constraint(
             tst::TemporalConstraint::precedence(tst::TimeRef::te(g.a), tst::TimeRef::ts(g.b)));
       },
       K::kViolated, "N1.te <= N2.ts (tree constraint) violated: N1 ends 30.0 s, N2 starts 0.0 s"},
      {"time bound",
       [](Fixture& g, Answer&) {
         g.tst.set_time_bounds(g.b, tst::TimePoint::kEnd, {std::nullopt, 40 * kS});
       },
       K::kViolated, "N2.te <= 40.0 s (time bound of N2) violated: N2 ends 50.0 s"},
      {"operator deadline on te(root)",
       [](Fixture& g, Answer&) { g.problem.deadline_ns = 45 * kS; }, K::kViolated,
       "N0.te <= the mission deadline 45.0 s violated: N0 ends 50.0 s"},
      {"operator deadline on a completion (flying home)",
       [](Fixture& g, Answer& x) {
         g.problem.team[0].model.home_place = "H";
         g.cost.set_travel("*", "A", "H", 40);
         x.completion_ns["P1"] = 70 * kS;
         x.makespan_ns = 70 * kS;
         g.problem.deadline_ns = 60 * kS;
       },
       K::kViolated,
       "P1 completes within the mission deadline 60.0 s violated: P1 completes 70.0 s"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    Fixture g;  // fresh problem and answer for every case
    Answer ans = g.good();
    c.mutate(g, ans);
    const Verdict v = verify(g.problem, ans);
    EXPECT_EQ(v.kind, c.kind) << to_string(v.kind) << ": " << v.text;
    EXPECT_NE(v.text.find(c.text), std::string::npos) << v.text;
  }
}

// Issue 16, counterexample 1: the agents answered "allocated, 55 s" with b at [0, 50] and a at
// [0, 30] (P1 [a, d], P2 [b]) under a 60 s deadline and the operator's `a.te <= b.ts`.
TEST(VerifierTest, RejectsTheLostOperatorConstraintAnswer) {
  Fixture f;
  const tst::NodeId d = deliver(f.tst, f.root, "D", "D");
  f.cost.set_duration("P1", "deliver-box@D>D", 25);
  f.cost.set_duration("P2", "deliver-box@D>D", 20);
  f.problem.deadline_ns = 60 * kS;
  f.problem.added = {
      {tst::TemporalConstraint::precedence(tst::TimeRef::te(f.a), tst::TimeRef::ts(f.b)),
       "N1.te <= N2.ts"}};
  Answer ans;
  ans.platform_of = {{f.root, "P1"}, {f.a, "P1"}, {f.b, "P2"}, {d, "P1"}};
  ans.timelines = {{"P1", {f.a, d}}, {"P2", {f.b}}};
  ans.times = {
      {f.root, {0, 55 * kS}}, {f.a, {0, 30 * kS}}, {f.b, {0, 50 * kS}}, {d, {30 * kS, 55 * kS}}};
  ans.completion_ns = {{"P1", 55 * kS}, {"P2", 50 * kS}};
  ans.makespan_ns = 55 * kS;
  const Verdict v = verify(f.problem, ans);
  EXPECT_EQ(v.kind, Verdict::Kind::kViolated);
  EXPECT_EQ(v.text,
            "N1.te <= N2.ts (operator constraint) violated: N1 ends 30.0 s, N2 starts 0.0 s");
  f.problem.added.clear();
  EXPECT_TRUE(verify(f.problem, ans).ok()) << verify(f.problem, ans).text;
}

// Issue 16, counterexample 2: a tree constraint forces te(root) >= 200 s, one 10 s action, a
// 100 s operator deadline; the agents answered "allocated, makespan 10 s".
TEST(VerifierTest, RejectsADeadlineThatIgnoresTheRootsEnd) {
  tst::Tst t;
  const tst::NodeId root = t.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId x = deliver(t, root, "D", "D");
  (void)t.add_tree_constraint(t.parse_constraint("N0.te >= 200s", tst::kNoNode, "test"));
  vehicles::TableCostModel cost;
  cost.set_duration("*", "deliver-box@D>D", 10);
  Problem p;
  p.tst = &t;
  p.cost = &cost;
  p.team = {member("P1", {"fly", "carry-box"}, "D")};
  p.deadline_ns = 100 * kS;
  Answer ans;
  ans.platform_of = {{root, "P1"}, {x, "P1"}};
  ans.timelines = {{"P1", {x}}};
  ans.times = {{root, {0, 200 * kS}}, {x, {0, 10 * kS}}};
  ans.completion_ns = {{"P1", 10 * kS}};
  ans.makespan_ns = 10 * kS;
  const Verdict v = verify(p, ans);
  EXPECT_EQ(v.kind, Verdict::Kind::kViolated);
  EXPECT_EQ(v.text, "N0.te <= the mission deadline 100.0 s violated: N0 ends 3.3 min");
  // Without the deadline the makespan is te(root) = 200 s, not the 10 s completion.
  p.deadline_ns.reset();
  const Verdict m = verify(p, ans);
  EXPECT_EQ(m.kind, Verdict::Kind::kMakespan) << m.text;
  ans.makespan_ns = 200 * kS;
  EXPECT_TRUE(verify(p, ans).ok());
}

// A repair: a done node keeps its times, the platform starts from where it is now, new work
// starts at or after now; the verifier rebuilds exactly that.
TEST(VerifierTest, RepairProblemWithPinnedNodesAndNow) {
  Fixture f;
  // A is 15 s from D and B (metric: the closure leaves it as given).
  for (const char* x : {"D", "B"}) {
    f.cost.set_travel("*", "A", x, 15);
    f.cost.set_travel("*", x, "A", 15);
  }
  f.problem.pinned[f.a] = Pinned{"P1", true, 0, 30 * kS, {}};
  f.problem.now_ns = 40 * kS;
  f.problem.team[0].start.place = "A";  // P1 is at A now
  f.problem.team[1].available = false;  // P2 out of contact: takes nothing
  Answer ans;
  ans.platform_of = {{f.root, "P1"}, {f.a, "P1"}, {f.b, "P1"}};
  ans.timelines = {{"P1", {f.b}}};  // a is done: on no timeline
  // b: now 40 s + travel A->D 15 s, then 200 s on P1.
  ans.times = {{f.root, {0, 255 * kS}}, {f.a, {0, 30 * kS}}, {f.b, {55 * kS, 255 * kS}}};
  ans.completion_ns = {{"P1", 255 * kS}};
  ans.makespan_ns = 255 * kS;
  EXPECT_TRUE(verify(f.problem, ans).ok()) << verify(f.problem, ans).text;
  Answer early = ans;
  early.times[f.b] = {40 * kS, 240 * kS};
  early.times[f.root].second = 240 * kS;
  early.completion_ns["P1"] = 240 * kS;
  early.makespan_ns = 240 * kS;
  const Verdict v = verify(f.problem, early);
  EXPECT_EQ(v.kind, Verdict::Kind::kViolated);
  EXPECT_NE(v.text.find("P1 flies A→D (15.0 s) from its start at 40.0 s before N2 violated"),
            std::string::npos)
      << v.text;
  Answer moved = ans;
  moved.timelines["P1"] = {f.a, f.b};
  EXPECT_EQ(verify(f.problem, moved).kind, Verdict::Kind::kBadTimeline);
  Answer other = ans;
  other.platform_of[f.a] = "P2";
  EXPECT_EQ(verify(f.problem, other).text, "N1 is pinned to P1 but allocated to P2");
}

// The verifier's network of a TST (structure, bounds, node and tree constraints) has the same
// earliest times and verdict as tst::build_tst_network's: two independent implementations.
TEST(VerifierTest, TstNetworkAgreesWithTheTstModulesBuilder) {
  int inconsistent = 0;
  constexpr std::uint64_t kFull = 300;
  const std::uint64_t n = test::scaled_count(kFull);
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto family = static_cast<delegation::testing::Family>(seed % 3);
    delegation::testing::Scenario sc = delegation::testing::rich_scenario(seed, family);
    // A node constraint and a lower bound on te, which rich_scenario does not make.
    const auto prims = sc.tst.preorder();
    sc.tst.add_node_constraint(prims.back(),
                               sc.tst.parse_constraint("te - ts >= 7s", prims.back(), "test"));
    sc.tst.set_time_bounds(prims[1], tst::TimePoint::kEnd, {3 * kS, sc.tst.node(prims[1]).te.max});
    const Problem p = delegation::testing::problem_of(sc);
    const Network net(p);
    tst::Stn mine, theirs;
    for (std::size_t v = 1; v < net.num_vars(); ++v) (void)mine.add_variable(net.var_name(v));
    for (const Edge& e : net.problem_edges()) (void)mine.add_constraint(e.from, e.to, e.weight);
    const tst::TstNetwork tn = tst::build_tst_network(sc.tst, theirs);
    const tst::StnResult a = tst::oracle_check(mine), b = tst::oracle_check(theirs);
    ASSERT_EQ(a.consistent, b.consistent);
    if (!a.consistent) {
      ++inconsistent;
      continue;
    }
    for (tst::NodeId n : sc.tst.preorder()) {
      EXPECT_EQ(a.earliest[net.ts(n)], b.earliest[tn.of(n).ts]) << sc.tst.node(n).name;
      EXPECT_EQ(a.earliest[net.te(n)], b.earliest[tn.of(n).te]) << sc.tst.node(n).name;
      EXPECT_EQ(a.latest[net.te(n)], b.latest[tn.of(n).te]) << sc.tst.node(n).name;
    }
  }
  EXPECT_GT(inconsistent, test::scaled_threshold(5, n, kFull));
  EXPECT_LT(inconsistent, 200);
}

}  // namespace
}  // namespace tstsim::verify
