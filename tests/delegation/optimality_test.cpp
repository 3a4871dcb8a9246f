// Bids, --improve and the lower bound against the exhaustive search (verify::brute_force) on
// random small instances (tests/delegation/test_scenarios.h):
//  - the lower bound (delegation/verify/lower_bound.h) never exceeds the brute-force optimum on
//    at least 300 instances, and equals it on trivially tight ones;
//  - every bid rule's answers pass the independent verifier and are never below the optimum;
//    the gaps to the optimum are printed (mean, share within 5 %);
//  - --improve with an unlimited budget reaches the optimum and says so (exhausted); with a
//    budget of one message it returns the first (auction) allocation, verified;
//  - bad --improve budgets are input errors.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "common/error.h"
#include "delegation/allocator.h"
#include "delegation/guarantee.h"
#include "delegation/verify/lower_bound.h"
#include "tests/delegation/test_scenarios.h"
#include "tests/test_scale.h"

namespace tstsim::delegation {
namespace {

using testing::Family;
using testing::Scenario;

constexpr std::uint64_t kMaxBruteForceSteps = 50'000;

// The instances of the comparisons: rich scenarios of the three families and the plain random
// ones, each on its own seed.
std::vector<Scenario> instances(std::uint64_t per_family) {
  std::vector<Scenario> out;
  for (std::uint64_t seed = 1; seed <= per_family; ++seed) {
    out.push_back(testing::random_scenario(seed));
    for (Family f : {Family::kMetric, Family::kNonMetric, Family::kLoaded})
      out.push_back(testing::rich_scenario(seed, f, 7, 3));
  }
  return out;
}

verify::Problem bound_problem(const Scenario& sc) {
  verify::Problem p = testing::problem_of(sc);
  if (sc.brute_force_model) p.cost = sc.brute_force_model.get();
  return p;
}

TEST(LowerBoundTest, NeverAboveTheBruteForceOptimum) {
  int compared = 0, equal = 0, none = 0;
  double gap_sum = 0;
  for (const Scenario& sc : instances(140)) {
    const testing::BruteForce bf = testing::brute_force(sc, {}, kMaxBruteForceSteps);
    if (bf.budget_hit || !bf.feasible) continue;
    const auto lb = verify::lower_bound(bound_problem(sc));
    if (!lb) {
      ++none;
      continue;
    }
    ++compared;
    EXPECT_LE(lb->bound_ns, bf.best)
        << "instance " << compared << ": critical path " << lb->critical_path_ns
        << ", sole platform " << lb->sole_platform_ns << ", assignment " << lb->assignment_ns;
    EXPECT_GE(lb->bound_ns, lb->critical_path_ns);
    if (lb->bound_ns == bf.best) ++equal;
    gap_sum += 100.0 * static_cast<double>(bf.best - lb->bound_ns) / static_cast<double>(bf.best);
  }
  std::printf(
      "lower bound: %d feasible instances compared with brute force, %d equal to the "
      "optimum, mean %.1f %% below it, %d without a bound\n",
      compared, equal, compared ? gap_sum / compared : 0.0, none);
  EXPECT_GE(compared, 300);
}

// One platform at L0 doing a sequence of actions that start where the previous one ended,
// without a home: the optimum is the sum of the durations, which is the critical path.
Scenario chain_scenario(int platforms) {
  Scenario sc;
  for (int p = 0; p < platforms; ++p) {
    TeamMember m;
    m.model.name = "P" + std::to_string(p + 1);
    m.model.operator_name = "OP1";
    m.model.capabilities = {"fly", "carry-box"};
    m.model.start_place = "L0";
    m.start.place = "L0";
    m.start.airborne = true;
    m.operator_name = "OP1";
    sc.team.push_back(m);
    for (const char* a : {"L0", "L1"})
      for (const char* b : {"L0", "L1"})
        sc.cost.set_travel(m.model.name, a, b, std::string(a) == b ? 0 : 40);
    sc.cost.set_duration(m.model.name, "deliver-box@L0>L1", 100);
    sc.cost.set_duration(m.model.name, "deliver-box@L1>L0", 70);
  }
  sc.tst.add_root(tst::NodeKind::kSequence);
  for (int k = 0; k < 3; ++k) {
    const tst::NodeId id = sc.tst.add_action(sc.tst.root(), "deliver-box");
    sc.tst.set_param(id, "from", tst::Param::of_text(k % 2 == 0 ? "L0" : "L1"));
    sc.tst.set_param(id, "to", tst::Param::of_text(k % 2 == 0 ? "L1" : "L0"));
  }
  return sc;
}

TEST(LowerBoundTest, EqualsTheOptimumOnTightInstances) {
  for (int platforms : {1, 2}) {
    const Scenario sc = chain_scenario(platforms);
    const testing::BruteForce bf = testing::brute_force(sc);
    ASSERT_TRUE(bf.feasible);
    const auto lb = verify::lower_bound(bound_problem(sc));
    ASSERT_TRUE(lb);
    EXPECT_EQ(bf.best, std::int64_t{270'000'000'000});
    EXPECT_EQ(lb->bound_ns, bf.best) << platforms << " platforms";
    EXPECT_EQ(lb->critical_path_ns, bf.best);
  }
  // One platform: the sole-platform and assignment parts are the whole work too.
  const auto lb1 = verify::lower_bound(bound_problem(chain_scenario(1)));
  EXPECT_EQ(lb1->sole_platform_ns, 270'000'000'000);
  EXPECT_EQ(lb1->assignment_ns, 270'000'000'000);
}

AllocationConfig config(BidRule bid, std::uint64_t seed) {
  AllocationConfig c = testing::test_config(Strategy::kAuction, Backtracking::kBackjump, seed);
  c.bid = bid;
  c.max_checks = 60'000;
  return c;
}

struct Gap {
  int runs = 0, within5 = 0, verified = 0, no_allocation = 0;
  double sum = 0;
  std::uint64_t messages = 0;
};

TEST(BidQualityTest, EveryRuleIsVerifiedAndMeasuredAgainstTheOptimum) {
  const BidRule rules[] = {BidRule::kMarginal, BidRule::kMakespan, BidRule::kScarce,
                           BidRule::kNetwork,  BidRule::kTrial,    BidRule::kOrdered};
  constexpr int kRules = 6;
  Gap gaps[kRules];
  int instances_compared = 0;
  std::uint64_t seed = 0;
  const std::uint64_t n = test::scaled_count(40);
  for (const Scenario& sc : instances(n)) {
    ++seed;
    const testing::BruteForce bf = testing::brute_force(sc, {}, kMaxBruteForceSteps);
    if (bf.budget_hit || !bf.feasible || bf.best == 0) continue;
    ++instances_compared;
    for (int k = 0; k < kRules; ++k) {
      const AllocationResult r = allocate_mission(sc.tst, sc.team, testing::one_operator(),
                                                  sc.model(), config(rules[k], seed));
      Gap& g = gaps[k];
      if (r.status != AllocationStatus::kAllocated) {
        ++g.no_allocation;
        continue;
      }
      const verify::Verdict v = testing::verify_answer(sc, r);
      EXPECT_TRUE(v.ok()) << to_string(rules[k]) << ": " << v.text;
      if (v.ok()) ++g.verified;
      if (!sc.brute_force_model) {
        EXPECT_GE(r.makespan_ns, bf.best) << to_string(rules[k]);
      }
      ++g.runs;
      const double gap =
          100.0 * static_cast<double>(r.makespan_ns - bf.best) / static_cast<double>(bf.best);
      g.sum += gap;
      if (gap <= 5.0) ++g.within5;
      g.messages += r.auction.messages + r.delegation.messages + r.constraint.messages;
    }
  }
  for (int k = 0; k < kRules; ++k) {
    const Gap& g = gaps[k];
    std::printf(
        "bid %-8s: %d instances, %d allocated (%d verified, %d without allocation), mean "
        "gap %.2f %% to the brute-force optimum, %.0f %% within 5 %%, %.1f messages per "
        "run\n",
        std::string(to_string(rules[k])).c_str(), instances_compared, g.runs, g.verified,
        g.no_allocation, g.runs ? g.sum / g.runs : 0.0, g.runs ? 100.0 * g.within5 / g.runs : 0.0,
        g.runs ? static_cast<double>(g.messages) / g.runs : 0.0);
    EXPECT_EQ(g.verified, g.runs);
  }
  EXPECT_GT(instances_compared, test::scaled_threshold(20, n, 40));
}

/// With an unlimited budget the branch and bound after `rule`'s first allocation reaches the
/// brute-force optimum and says it finished (kTrial: a first allocation priced by trials, then
/// the branch and bound without them).
void check_unlimited_improve(BidRule rule) {
  int compared = 0, exhausted = 0;
  std::uint64_t seed = 0;
  const std::uint64_t n = test::scaled_count(25);
  for (const Scenario& sc : instances(n)) {
    ++seed;
    if (sc.brute_force_model || sc.model_override) continue;  // metric tables: complete search
    const testing::BruteForce bf = testing::brute_force(sc, {}, kMaxBruteForceSteps);
    if (bf.budget_hit || !bf.feasible) continue;
    if (analyze_guarantee(sc.tst, sc.team, sc.model()).level != Guarantee::Level::kComplete)
      continue;
    AllocationConfig c = config(rule, seed);
    c.max_checks = 0;
    c.improve.kind = ImproveBudget::Kind::kUnlimited;
    const AllocationResult r =
        allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
    ASSERT_EQ(r.status, AllocationStatus::kAllocated);
    ++compared;
    EXPECT_TRUE(testing::verify_answer(sc, r).ok());
    EXPECT_EQ(r.makespan_ns, bf.best) << "seed " << seed;
    EXPECT_TRUE(r.exhausted);
    exhausted += r.exhausted ? 1 : 0;
    EXPECT_EQ(r.strategy, Strategy::kAuction);
  }
  std::printf("improve unlimited, bid %s: %d instances, %d exhausted at the brute-force optimum\n",
              std::string(to_string(rule)).c_str(), compared, exhausted);
  EXPECT_GT(compared, test::scaled_threshold(10, n, 25));
}

TEST(ImproveTest, UnlimitedBudgetReachesTheOptimumAndSaysSo) {
  check_unlimited_improve(BidRule::kMarginal);
}

TEST(ImproveTest, UnlimitedBudgetAfterTrialBidsReachesTheOptimum) {
  check_unlimited_improve(BidRule::kTrial);
}

TEST(ImproveTest, UnlimitedBudgetAfterOrderedBidsReachesTheOptimum) {
  check_unlimited_improve(BidRule::kOrdered);
}

// The branch and bound after the first proposal resolves its dead ends chronologically even
// when the run is configured to backjump (PlatformAgent::backjumping(), docs/delegation.md
// "Improve"): every backjump of an improve run is one the first allocation made, the run equals
// the one configured chronological, and both reach the brute-force optimum.
TEST(ImproveTest, TheBranchAndBoundBacktracksChronologically) {
  int compared = 0, backjumped_first = 0, same_first = 0;
  std::uint64_t backtracks_after = 0;
  std::uint64_t seed = 0;
  const std::uint64_t n = test::scaled_count(25);
  for (const Scenario& sc : instances(n)) {
    ++seed;
    if (sc.brute_force_model || sc.model_override) continue;  // metric tables: complete search
    const testing::BruteForce bf = testing::brute_force(sc, {}, kMaxBruteForceSteps);
    if (bf.budget_hit || !bf.feasible) continue;
    if (analyze_guarantee(sc.tst, sc.team, sc.model()).level != Guarantee::Level::kComplete)
      continue;
    AllocationConfig c = config(BidRule::kMarginal, seed);
    c.max_checks = 0;
    const AllocationResult first =
        allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
    ASSERT_EQ(first.status, AllocationStatus::kAllocated);
    c.improve.kind = ImproveBudget::Kind::kUnlimited;
    const AllocationResult r =
        allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
    c.backtracking = Backtracking::kChronological;
    AllocationConfig chrono_first = c;
    chrono_first.improve = ImproveBudget{};
    const AllocationResult cf =
        allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), chrono_first);
    const AllocationResult chrono =
        allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
    ASSERT_EQ(r.status, AllocationStatus::kAllocated);
    ++compared;
    EXPECT_EQ(r.backjumps, first.backjumps) << "seed " << seed;
    backjumped_first += first.backjumps > 0 ? 1 : 0;
    backtracks_after += r.backtracks - first.backtracks;
    EXPECT_EQ(r.makespan_ns, bf.best) << "seed " << seed;
    EXPECT_TRUE(r.exhausted);
    EXPECT_TRUE(testing::verify_answer(sc, r).ok());
    // When the first allocations are the same, so is everything after them.
    auto messages = [](const AllocationResult& a) {
      return a.auction.messages + a.delegation.messages + a.constraint.messages;
    };
    if (first.allocation == cf.allocation && messages(first) == messages(cf) &&
        first.backjumps == 0 && cf.backtracks == first.backtracks) {
      ++same_first;
      EXPECT_EQ(r.allocation, chrono.allocation) << "seed " << seed;
      EXPECT_EQ(r.backtracks, chrono.backtracks) << "seed " << seed;
      EXPECT_EQ(r.consistency_checks, chrono.consistency_checks) << "seed " << seed;
    }
  }
  std::printf(
      "improve unlimited under backjump: %d instances at the brute-force optimum, %llu "
      "backtracks after the first proposal, no backjump (%d first allocations backjumped; %d "
      "equal to the chronological run)\n",
      compared, static_cast<unsigned long long>(backtracks_after), backjumped_first, same_first);
  EXPECT_GT(compared, test::scaled_threshold(10, n, 25));
  EXPECT_GT(backtracks_after, 0u);
  EXPECT_GT(same_first, 0);
}

// While improving, a retract goes only to a platform the node's posts reached (docs/delegation.md
// "Improve"): posts go out with a check's `values` message only, so in the protocol trace after
// the first proposal two retracts of a node from one platform to another always have a `values`
// message between the same two platforms in between. Without the saving the retracts after a
// check that failed at its initiator come back to back.
TEST(ImproveTest, NoRetractGoesWhereTheNodesPostsNeverWent) {
  int runs = 0, pairs = 0;
  std::uint64_t seed = 0;
  const std::uint64_t n = test::scaled_count(25);
  for (const Scenario& sc : instances(n)) {
    ++seed;
    AllocationConfig c = config(BidRule::kTrial, seed);
    c.record_trace = true;
    c.improve.kind = ImproveBudget::Kind::kMessages;
    c.improve.count = 2'000;
    const AllocationResult r =
        allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
    if (r.status != AllocationStatus::kAllocated || r.proposals.empty()) continue;
    ++runs;
    EXPECT_TRUE(testing::verify_answer(sc, r).ok());
    const double t0 = r.proposals.front().received.to_seconds() - 1e-6;
    std::map<std::string, bool> open;  // "a b node" -> a retract was seen
    for (const std::string& line : r.trace) {
      double t = 0;
      char from[16], arrow[4], to[16], perf[32], cat[32], size[16], node[16];
      if (std::sscanf(line.c_str(), "[ %lfs] %15s %3s %15s %31s %31s %15s %15s", &t, from, arrow,
                      to, perf, cat, size, node) < 7 ||
          t < t0)
        continue;
      const std::string link = std::string(from) + " " + to;
      if (std::string(perf) == "values") {
        for (auto& [key, seen] : open)
          if (key.rfind(link + " ", 0) == 0) seen = true;
      } else if (std::string(perf) == "retract") {
        const std::string key = link + " " + node;
        auto it = open.find(key);
        if (it != open.end()) {
          ++pairs;
          EXPECT_TRUE(it->second) << "seed " << seed << ": " << line;
        }
        open[key] = false;
      }
    }
  }
  std::printf(
      "improve: %d runs, %d pairs of retracts of one node on one link after the first "
      "proposal, each with a values message between them\n",
      runs, pairs);
  EXPECT_GT(runs, test::scaled_threshold(20, n, 25));
  EXPECT_GT(pairs, 0);
}

TEST(ImproveTest, TinyBudgetReturnsTheFirstAllocationVerified) {
  int compared = 0, improved_somewhere = 0;
  std::uint64_t seed = 0;
  const std::uint64_t n = test::scaled_count(25);
  for (const Scenario& sc : instances(n)) {
    ++seed;
    AllocationConfig c = config(BidRule::kMarginal, seed);
    c.max_checks = 0;
    const AllocationResult first =
        allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
    if (first.status != AllocationStatus::kAllocated) continue;
    c.improve.kind = ImproveBudget::Kind::kMessages;
    c.improve.count = 1;
    const AllocationResult tiny =
        allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
    ASSERT_EQ(tiny.status, AllocationStatus::kAllocated);
    ++compared;
    EXPECT_TRUE(testing::verify_answer(sc, tiny).ok());
    EXPECT_EQ(tiny.makespan_ns, first.makespan_ns) << "seed " << seed;
    EXPECT_EQ(tiny.allocation, first.allocation) << "seed " << seed;
    // A larger budget never does worse than the first allocation.
    c.improve.count = 100'000;
    const AllocationResult more =
        allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
    EXPECT_LE(more.makespan_ns, first.makespan_ns);
    EXPECT_TRUE(testing::verify_answer(sc, more).ok());
    if (more.makespan_ns < first.makespan_ns) ++improved_somewhere;
  }
  std::printf(
      "improve messages=1: %d instances returned their first allocation; messages=100000 "
      "improved %d of them\n",
      compared, improved_somewhere);
  EXPECT_GT(compared, test::scaled_threshold(20, n, 25));
  EXPECT_GT(improved_somewhere, 0);
}

TEST(ImproveTest, BudgetTextIsReadOrRejected) {
  EXPECT_EQ(improve_budget_from_string("messages=40", "--improve").count, 40u);
  EXPECT_EQ(improve_budget_from_string("checks=3", "--improve").kind, ImproveBudget::Kind::kChecks);
  EXPECT_EQ(improve_budget_from_string("protocol_s=2.5", "--improve").protocol,
            des::Time::ms(2500));
  EXPECT_EQ(improve_budget_from_string("cpu_s=1", "--improve").cpu_s, 1.0);
  EXPECT_EQ(improve_budget_from_string("unlimited", "--improve").kind,
            ImproveBudget::Kind::kUnlimited);
  EXPECT_EQ(to_string(improve_budget_from_string("messages=40", "x")), "messages=40");
  for (const char* bad :
       {"", "messages", "messages=", "messages=0", "messages=-3", "messages=1e3", "protocol_s=0",
        "protocol_s=-1", "cpu_s=abc", "cpu_s=1s", "steps=4", "protocol_s=nan"})
    EXPECT_THROW((void)improve_budget_from_string(bad, "--improve"), InputError) << bad;
  EXPECT_EQ(bid_rule_from_string("scarce", "--bid"), BidRule::kScarce);
  EXPECT_EQ(bid_rule_from_string("network", "--bid"), BidRule::kNetwork);
  EXPECT_EQ(bid_rule_from_string("trial", "--bid"), BidRule::kTrial);
  EXPECT_EQ(to_string(BidRule::kTrial), "trial");
  EXPECT_EQ(bid_rule_from_string("ordered", "--bid"), BidRule::kOrdered);
  EXPECT_EQ(to_string(BidRule::kOrdered), "ordered");
  EXPECT_THROW((void)bid_rule_from_string("regret", "--bid"), InputError);
}

}  // namespace
}  // namespace tstsim::delegation
