// Tests of scenarios/mrta/mrta_scenario.h: the scenario of an MRTA instance loads, its makespan
// is the benchmark's (travel to the end depot counted, idle robots not; synchronized
// multi-skill tasks; precedence), checked by hand on small cases and against an independent
// brute force over MRTA schedules written here from the instance alone; the exhaustive
// strategy's optimum agrees with the verifier's brute force (delegation/verify/brute_force.h).
#include "scenarios/mrta/mrta_scenario.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include "delegation/allocator.h"
#include "delegation/verify/brute_force.h"
#include "scenarios/runner.h"
#include "scenarios/scenario.h"
#include "scenarios/verification.h"
#include "tst/tst_json.h"

namespace tstsim::mrta {
namespace {
using nlohmann::json;
constexpr std::int64_t kS = 1'000'000'000;

struct Loaded {
  std::unique_ptr<scenarios::Scenario> s;
  std::vector<delegation::TeamMember> team;
  std::vector<delegation::OperatorSpec> ops;
};

Loaded load(const MrtaInstance& in, MultiSkill mapping = MultiSkill::kSplit) {
  Loaded l;
  l.s = scenarios::scenario_from_json(mrta_scenario(in, "t", "test", mapping).scenario, "t#", ".");
  l.team = scenarios::make_team(*l.s);
  l.ops = scenarios::make_operators(*l.s);
  for (auto& op : l.ops) op.script.clear();
  return l;
}

delegation::AllocationResult allocate(const Loaded& l, delegation::Strategy strategy) {
  delegation::AllocationConfig c;
  c.strategy = strategy;
  c.seed = l.s->seed;
  c.link = l.s->link;
  c.mission_operator = l.s->mission_operator;
  c.record_trace = false;
  return delegation::allocate_mission(l.s->tst, l.team, l.ops, *l.s->cost_model, c);
}

// An instance over the places start (0), T1..TM, end (M+1) with the given travel matrix.
MrtaInstance instance(std::vector<std::vector<int>> q, std::vector<std::vector<int>> r,
                      std::vector<double> te, std::vector<std::vector<double>> tt,
                      std::vector<std::pair<int, int>> prec = {}) {
  MrtaInstance in;
  in.robots = static_cast<int>(q.size());
  in.skills = static_cast<int>(q[0].size());
  in.tasks = static_cast<int>(r.size()) - 2;
  for (auto& row : q) in.robot_skills.emplace_back(row.begin(), row.end());
  for (auto& row : r) in.task_skills.emplace_back(row.begin(), row.end());
  in.exec_s = std::move(te);
  in.travel_s = std::move(tt);
  for (int i = 0; i < in.tasks + 2; ++i) in.locations.emplace_back(i, 0.0);
  in.precedence = std::move(prec);
  return in;
}

// The benchmark's optimum, by brute force over MRTA schedules (independent of tstsim): every
// choice of one robot per needed skill (distinct robots within a task: the split the mapping
// makes), or with `any_cover` every set of robots holding the task's skills together (the
// benchmark's rule, which the coalition mapping keeps), x every order of each robot's tasks; the
// earliest times of that choice by longest path (a task starts when all its robots are there and
// its predecessors are done); makespan = the latest arrival at the end depot of a robot with a
// task. Infinity when none is feasible.
double mrta_optimum_s(const MrtaInstance& in, bool any_cover = false) {
  const int m = in.tasks;
  std::vector<std::vector<int>> crew(static_cast<std::size_t>(m + 1));  // robots of each task
  double best = std::numeric_limits<double>::infinity();
  auto evaluate = [&](const std::vector<std::vector<int>>& order) {
    // Longest path over tasks by repeated relaxation; a cycle never settles within m rounds.
    std::vector<double> start(static_cast<std::size_t>(m + 1), 0.0);
    bool settled = false;
    for (int round = 0; round <= m + 1 && !settled; ++round) {
      settled = true;
      for (int i = 1; i <= m; ++i) {
        double t = 0;
        for (int r = 0; r < in.robots; ++r) {
          const auto& o = order[static_cast<std::size_t>(r)];
          const auto it = std::find(o.begin(), o.end(), i);
          if (it == o.end()) continue;
          t = std::max(t, it == o.begin() ? in.travel_s[0][static_cast<std::size_t>(i)]
                                          : start[static_cast<std::size_t>(*(it - 1))] +
                                                in.exec_s[static_cast<std::size_t>(*(it - 1))] +
                                                in.travel_s[static_cast<std::size_t>(*(it - 1))]
                                                           [static_cast<std::size_t>(i)]);
        }
        for (auto [a, b] : in.precedence)
          if (b == i) t = std::max(t, start[a] + in.exec_s[a]);
        if (t > start[i]) {
          start[i] = t;
          settled = false;
        }
      }
    }
    if (!settled) return;  // a cycle between orders and precedence: infeasible
    double makespan = 0;
    for (const auto& o : order)
      if (!o.empty())
        makespan = std::max(makespan, start[o.back()] + in.exec_s[o.back()] +
                                          in.travel_s[o.back()][static_cast<std::size_t>(m + 1)]);
    best = std::min(best, makespan);
  };
  std::function<void(std::vector<std::vector<int>>&, int)> orders =
      [&](std::vector<std::vector<int>>& order, int r) {
        if (r == in.robots) return evaluate(order);
        auto& o = order[static_cast<std::size_t>(r)];
        std::sort(o.begin(), o.end());
        do orders(order, r + 1);
        while (std::next_permutation(o.begin(), o.end()));
      };
  std::function<void(int, std::size_t)> assign = [&](int i, std::size_t k) {
    if (i > m) {
      std::vector<std::vector<int>> order(static_cast<std::size_t>(in.robots));
      for (int t = 1; t <= m; ++t)
        for (int r : crew[static_cast<std::size_t>(t)])
          order[static_cast<std::size_t>(r)].push_back(t);
      return orders(order, 0);
    }
    const std::vector<int> need = in.skills_of_task(i);
    auto& c = crew[static_cast<std::size_t>(i)];
    if (any_cover) {
      // The benchmark's own rule: any set of robots that together hold the task's skills.
      for (int mask = 1; mask < (1 << in.robots); ++mask) {
        bool covers = true;
        for (int sk : need) {
          bool held = false;
          for (int r = 0; r < in.robots; ++r)
            held = held ||
                   ((mask >> r & 1) &&
                    in.robot_skills[static_cast<std::size_t>(r)][static_cast<std::size_t>(sk)]);
          covers = covers && held;
        }
        if (!covers) continue;
        for (int r = 0; r < in.robots; ++r)
          if (mask >> r & 1) c.push_back(r);
        assign(i + 1, 0);
        c.clear();
      }
      return;
    }
    if (k == need.size()) return assign(i + 1, 0);
    for (int r = 0; r < in.robots; ++r) {
      if (!in.robot_skills[static_cast<std::size_t>(r)][static_cast<std::size_t>(need[k])])
        continue;
      if (std::find(c.begin(), c.end(), r) != c.end()) continue;
      c.push_back(r);
      assign(i, k + 1);
      c.pop_back();
    }
  };
  assign(1, 0);
  return best;
}

const std::vector<std::vector<double>> kSquare = {
    // start (0,0), T1 (10,0), T2 (0,10), end (10,10)
    {0, 10, 10, 14},
    {10, 0, 14, 10},
    {10, 14, 0, 10},
    {14, 10, 10, 0}};

// One robot, two tasks: travel start->T1, T1, T1->T2, T2, T2->end, in the better order.
TEST(MrtaScenario, MakespanCountsTheTravelToTheEndDepot) {
  const MrtaInstance in = instance({{1}}, {{0}, {1}, {1}, {0}}, {0, 8, 5, 0}, kSquare);
  const auto r = allocate(load(in), delegation::Strategy::kExhaustive);
  ASSERT_EQ(r.status, delegation::AllocationStatus::kAllocated);
  // T1 first: 10 + 8 + 14 + 5 + 10 = 47; T2 first: 10 + 5 + 14 + 8 + 10 = 47.
  EXPECT_EQ(r.makespan_ns, 47 * kS);
  EXPECT_DOUBLE_EQ(mrta_optimum_s(in), 47.0);
}

// A robot with no task does not count, even though its home is the end depot.
TEST(MrtaScenario, IdleRobotsDoNotCount) {
  const MrtaInstance in =
      instance({{1, 0}, {0, 1}}, {{0, 0}, {1, 0}, {1, 0}, {0, 0}}, {0, 8, 5, 0}, kSquare);
  const auto r = allocate(load(in), delegation::Strategy::kAuction);
  ASSERT_EQ(r.status, delegation::AllocationStatus::kAllocated);
  EXPECT_EQ(r.makespan_ns, 47 * kS);
  EXPECT_EQ(r.platform_completion_ns.count("R2"), 0u) << "R2 has no task";
}

// T2 needs both skills and follows T1: R2 (skill 1) waits at T2 until R1 (skill 0) has done T1
// and flown over; both parts of T2 start and end together.
TEST(MrtaScenario, MultiSkillTaskStartsAndEndsTogether) {
  const MrtaInstance in =
      instance({{1, 0}, {0, 1}}, {{0, 0}, {1, 0}, {1, 1}, {0, 0}}, {0, 8, 5, 0}, kSquare, {{1, 2}});
  const MrtaMapping m = mrta_scenario(in, "t", "test");
  EXPECT_TRUE(m.exact());
  const Loaded l = load(in);
  const auto r = allocate(l, delegation::Strategy::kExhaustive);
  ASSERT_EQ(r.status, delegation::AllocationStatus::kAllocated);
  // R1: T1 at 10..18, at T2 at 32; R2 there at 10 waits; T2 at 32..37; home at 47.
  EXPECT_EQ(r.makespan_ns, 47 * kS);
  EXPECT_DOUBLE_EQ(mrta_optimum_s(in), 47.0);
  std::map<std::string, std::pair<std::int64_t, std::int64_t>> times;
  for (const auto& n : r.schedule) times[n.name] = {n.start_ns, n.end_ns};
  EXPECT_EQ(times["T2_s0"], (std::pair<std::int64_t, std::int64_t>{32 * kS, 37 * kS}));
  EXPECT_EQ(times["T2_s1"], times["T2_s0"]);
}

// A robot holding two skills of one multi-skill task: the split is a restriction, said so.
TEST(MrtaScenario, NamesTheRestrictionOfTheSplit) {
  const MrtaInstance in =
      instance({{1, 1}, {0, 1}}, {{0, 0}, {1, 0}, {1, 1}, {0, 0}}, {0, 8, 5, 0}, kSquare);
  const MrtaMapping m = mrta_scenario(in, "t", "test");
  ASSERT_EQ(m.restrictions.size(), 1u);
  EXPECT_NE(m.restrictions[0].find("robot R1 holds 0, 1"), std::string::npos) << m.restrictions[0];
  EXPECT_NE(m.scenario["description"].get<std::string>().find("is a restriction"),
            std::string::npos);
  EXPECT_NE(mrta_scenario(
                instance({{1, 0}, {0, 1}}, {{0, 0}, {1, 0}, {1, 1}, {0, 0}}, {0, 8, 5, 0}, kSquare),
                "t", "test")
                .scenario["description"]
                .get<std::string>()
                .find("the mapping is exact"),
            std::string::npos);
}

// What the mapping cannot keep is a note: a dummy task's execution time, a skill nobody holds.
TEST(MrtaScenario, NotesWhatItDoesNotCount) {
  const MrtaMapping m = mrta_scenario(
      instance({{1, 0}}, {{0, 0}, {1, 0}, {0, 1}, {0, 0}}, {0, 8, 5, 3}, kSquare), "t", "test");
  EXPECT_FALSE(m.exact());
  ASSERT_EQ(m.notes.size(), 2u);
  EXPECT_EQ(m.notes[0], "T_e[3] = 3.0 s of a dummy depot task is not counted");
  EXPECT_EQ(m.notes[1], "skill 1 is needed but no robot holds it");
}

MrtaGeneratorSpec small_spec(std::uint64_t seed) {
  MrtaGeneratorSpec spec;
  spec.tasks = 5;
  spec.robots = 3;
  spec.skills = 2;
  spec.multi_skill = 0.3;
  spec.precedence = 2;
  spec.one_skill_per_robot = true;  // the split is exact
  spec.seed = seed;
  return spec;
}

// On random exact instances: the exhaustive strategy's optimum is the benchmark's optimum (the
// brute force above) and the verifier's brute force optimum; the auction and random strategies
// are never better.
TEST(MrtaScenario, ExhaustiveOptimumIsTheBenchmarkOptimum) {
  int multi = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const MrtaInstance in = generate_mrta(small_spec(seed));
    for (int i = 1; i <= in.tasks; ++i) multi += in.skills_of_task(i).size() > 1 ? 1 : 0;
    ASSERT_TRUE(mrta_scenario(in, "t", "test").exact());
    const Loaded l = load(in);
    const auto e = allocate(l, delegation::Strategy::kExhaustive);
    ASSERT_EQ(e.status, delegation::AllocationStatus::kAllocated) << "seed " << seed;
    const double oracle = mrta_optimum_s(in);
    EXPECT_EQ(e.makespan_ns, static_cast<std::int64_t>(oracle) * kS) << "seed " << seed;
    const auto in_force = scenarios::operator_in_force(l.team, l.ops, l.s->mission_operator);
    const verify::Problem problem = scenarios::allocation_problem(*l.s, l.team, in_force);
    const verify::BruteForceResult bf = verify::brute_force(problem);
    ASSERT_TRUE(bf.feasible()) << "seed " << seed;
    EXPECT_EQ(bf.best_makespan_ns, e.makespan_ns) << "seed " << seed;
    for (auto strategy : {delegation::Strategy::kAuction, delegation::Strategy::kRandom}) {
      const auto a = allocate(l, strategy);
      ASSERT_EQ(a.status, delegation::AllocationStatus::kAllocated) << "seed " << seed;
      EXPECT_GE(a.makespan_ns, e.makespan_ns) << "seed " << seed;
    }
  }
  EXPECT_GE(multi, 3) << "the instances should hold multi-skill tasks";
}

// The ordered rule (delegation/bid_rules.h: trial insertions, the nodes auctioned most
// constrained first) against the trial rule (the TST's pre-order) on instances of `bench
// quality`'s MRTA family: every answer verified and never below the benchmark's optimum (the
// brute force over MRTA schedules above), and the ordered rule's mean gap to it is below the
// trial rule's (12 seeds: 2.3 % against 6.3 %).
TEST(MrtaScenario, OrderedBidsBeatTheTrialRuleOnTheBenchFamily) {
  double gap_sum[2] = {0, 0};
  const delegation::BidRule rules[2] = {delegation::BidRule::kTrial, delegation::BidRule::kOrdered};
  constexpr int kSeeds = 12;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    MrtaGeneratorSpec spec;  // bench_quality.cpp's mrta family
    spec.tasks = 8;
    spec.robots = 3;
    spec.skills = 3;
    spec.precedence = 3;
    spec.multi_skill = 0.25;
    spec.one_skill_per_robot = true;
    spec.seed = seed;
    const MrtaInstance in = generate_mrta(spec);
    const double oracle = mrta_optimum_s(in);
    ASSERT_TRUE(std::isfinite(oracle)) << "seed " << seed;
    const Loaded l = load(in);
    for (int k = 0; k < 2; ++k) {
      delegation::AllocationConfig c;
      c.seed = l.s->seed;
      c.link = l.s->link;
      c.mission_operator = l.s->mission_operator;
      c.record_trace = false;
      c.bid = rules[k];
      const auto r = delegation::allocate_mission(l.s->tst, l.team, l.ops, *l.s->cost_model, c);
      ASSERT_EQ(r.status, delegation::AllocationStatus::kAllocated) << "seed " << seed;
      const scenarios::Verification v = scenarios::check_allocation(*l.s, r);
      EXPECT_TRUE(v.verdict.ok()) << "seed " << seed << ": " << v.verdict.text;
      const double makespan_s = static_cast<double>(r.makespan_ns) / kS;
      EXPECT_GE(makespan_s, oracle) << "seed " << seed;
      gap_sum[k] += 100.0 * (makespan_s - oracle) / oracle;
    }
  }
  std::printf("bench mrta family, %d seeds: trial mean gap %.2f %%, ordered %.2f %%\n", kSeeds,
              gap_sum[0] / kSeeds, gap_sum[1] / kSeeds);
  EXPECT_LT(gap_sum[1], gap_sum[0]);
}

// The coalition mapping: a multi-skill task is one action node with the coalition requirement
// covers = its skills and own capability mrta-robot, which every robot holds; single-skill tasks
// are as in the split; exact (no restriction) even when a robot holds two of a task's skills;
// the TST round-trips through its JSON.
TEST(MrtaScenario, CoalitionMappingMakesCoalitionNodes) {
  const MrtaInstance in =
      instance({{1, 1}, {0, 1}}, {{0, 0}, {1, 0}, {1, 1}, {0, 0}}, {0, 8, 5, 0}, kSquare, {{1, 2}});
  const MrtaMapping m = mrta_scenario(in, "t", "test", MultiSkill::kCoalition);
  EXPECT_TRUE(m.exact());
  EXPECT_TRUE(m.restrictions.empty());
  const std::string desc = m.scenario["description"];
  EXPECT_NE(desc.find("multi-skill tasks are coalition nodes"), std::string::npos) << desc;
  EXPECT_NE(desc.find("the mapping is exact"), std::string::npos) << desc;
  for (const auto& p : m.scenario["fleet"])
    EXPECT_NE(std::find(p["capabilities"].begin(), p["capabilities"].end(), kRobotCapability),
              p["capabilities"].end());
  const Loaded l = load(in, MultiSkill::kCoalition);
  const tst::Tst& t = l.s->tst;
  ASSERT_TRUE(t.find("T2").has_value());
  const tst::Node& t2 = t.node(*t.find("T2"));
  EXPECT_EQ(t2.kind, tst::NodeKind::kAction);
  ASSERT_TRUE(t2.coalition.has_value());
  EXPECT_EQ(t2.coalition->covers, (std::vector<std::string>{"skill0", "skill1"}));
  EXPECT_EQ(t2.coalition->min_size, 1);
  EXPECT_EQ(t2.coalition->max_size, 0);
  EXPECT_EQ(t2.capabilities, std::vector<std::string>{kRobotCapability});
  EXPECT_FALSE(t.find("T2_s0").has_value());
  const tst::Node& t1 = t.node(*t.find("T1"));
  EXPECT_FALSE(t1.coalition.has_value());
  EXPECT_EQ(t1.capabilities, std::vector<std::string>{"skill0"});
  EXPECT_TRUE(tst::tst_from_json(tst::tst_to_json(t), "rt#") == t);
  // The split of the same instance is a restriction (R1 holds both skills of T2).
  EXPECT_FALSE(mrta_scenario(in, "t", "test", MultiSkill::kSplit).restrictions.empty());
  // The brute force's optimum on the coalition scenario: R1 does T1 (10..18) and T2 alone
  // (32..37), home at 47; R2 could join T2 but is never needed (minimal covers).
  const auto in_force = scenarios::operator_in_force(l.team, l.ops, l.s->mission_operator);
  const verify::BruteForceResult bf =
      verify::brute_force(scenarios::allocation_problem(*l.s, l.team, in_force));
  ASSERT_TRUE(bf.feasible());
  EXPECT_EQ(bf.best_makespan_ns, 47 * kS);
  EXPECT_DOUBLE_EQ(mrta_optimum_s(in, true), 47.0);
}

// On random instances with robots of up to 3 skills and multi-skill tasks: the verifier's brute
// force on the coalition scenario has the benchmark's optimum (any covering robot set, the brute
// force over MRTA schedules above) on every instance; the split's optimum is never better, and
// worse on some.
TEST(MrtaScenario, CoalitionMappingIsExact) {
  int multi = 0, split_worse = 0, split_infeasible = 0;
  const int instances = 30;
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(instances); ++seed) {
    MrtaGeneratorSpec spec;
    spec.tasks = 3;
    spec.robots = 3;
    spec.skills = 3;
    spec.multi_skill = 0.6;
    spec.precedence = 1;
    spec.max_robot_skills = 3;
    spec.seed = seed;
    const MrtaInstance in = generate_mrta(spec);
    for (int i = 1; i <= in.tasks; ++i) multi += in.skills_of_task(i).size() > 1 ? 1 : 0;
    const MrtaMapping m = mrta_scenario(in, "t", "test", MultiSkill::kCoalition);
    ASSERT_TRUE(m.exact()) << "seed " << seed;
    const Loaded l = load(in, MultiSkill::kCoalition);
    const auto in_force = scenarios::operator_in_force(l.team, l.ops, l.s->mission_operator);
    const verify::BruteForceResult bf =
        verify::brute_force(scenarios::allocation_problem(*l.s, l.team, in_force));
    const double oracle = mrta_optimum_s(in, true);
    ASSERT_TRUE(bf.feasible()) << "seed " << seed;
    EXPECT_EQ(bf.best_makespan_ns, static_cast<std::int64_t>(oracle) * kS) << "seed " << seed;
    const double split = mrta_optimum_s(in, false);
    EXPECT_GE(split, oracle) << "seed " << seed;
    split_worse += split > oracle ? 1 : 0;
    split_infeasible += std::isinf(split) ? 1 : 0;
  }
  std::printf(
      "coalition mapping: %d instances, %d multi-skill tasks; split worse on %d (no "
      "allocation on %d)\n",
      instances, multi, split_worse, split_infeasible);
  EXPECT_GE(multi, 20);
  EXPECT_GE(split_worse, 1);
}

}  // namespace
}  // namespace tstsim::mrta
