// Tests the contractor's trials decided in place (PlatformAgent::quick_trial, on by default)
// against the same search with every trial position walked in full
// (AllocationConfig::quick_trials = false): a refused or infeasible position decided from the
// timeline's estimates must leave everything as the full walk, its chain built and put back,
// does. Both runs must give the same answer, the same messages and bytes, the same checks and
// counters and the same protocol trace, line for line; the answers also pass the verifier.

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <utility>

#include "delegation/allocator.h"
#include "delegation/verify/verifier.h"
#include "tests/delegation/test_scenarios.h"
#include "tests/test_scale.h"

namespace tstsim::delegation {
namespace {

using testing::Family;
using testing::Scenario;

void expect_same_run(const AllocationResult& a, const AllocationResult& b) {
  EXPECT_EQ(a.allocation, b.allocation);
  EXPECT_EQ(a.timelines, b.timelines);
  ASSERT_EQ(a.schedule.size(), b.schedule.size());
  for (std::size_t i = 0; i < a.schedule.size(); ++i) {
    EXPECT_EQ(a.schedule[i].node, b.schedule[i].node);
    EXPECT_EQ(a.schedule[i].start_ns, b.schedule[i].start_ns);
    EXPECT_EQ(a.schedule[i].end_ns, b.schedule[i].end_ns);
  }
  EXPECT_EQ(a.makespan_ns, b.makespan_ns);
  for (const auto& [x, y] :
       {std::pair{&a.auction, &b.auction}, std::pair{&a.delegation, &b.delegation},
        std::pair{&a.constraint, &b.constraint}}) {
    EXPECT_EQ(x->messages, y->messages);
    EXPECT_EQ(x->bytes, y->bytes);
  }
  EXPECT_EQ(a.total_bytes, b.total_bytes);
  EXPECT_EQ(a.performative_of_message, b.performative_of_message);
  EXPECT_EQ(a.consistency_checks, b.consistency_checks);
  EXPECT_EQ(a.full_checks, b.full_checks);
  EXPECT_EQ(a.restored_checks, b.restored_checks);
  EXPECT_EQ(a.replaced_implied, b.replaced_implied);
  EXPECT_EQ(a.replaced_not_implied, b.replaced_not_implied);
  EXPECT_EQ(a.prerefused_positions, b.prerefused_positions);
  EXPECT_EQ(a.anchor_proofs, b.anchor_proofs);
  EXPECT_EQ(a.backtracks, b.backtracks);
  EXPECT_EQ(a.backjumps, b.backjumps);
  EXPECT_EQ(a.protocol_time, b.protocol_time);
  EXPECT_EQ(a.trace, b.trace);
}

// The allocation with the shortcut (cfg as given) and without it.
std::pair<AllocationResult, AllocationResult> run_both(const Scenario& sc, AllocationConfig cfg) {
  cfg.record_trace = true;
  cfg.quick_trials = true;
  AllocationResult fast =
      allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), cfg);
  cfg.quick_trials = false;
  AllocationResult full =
      allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), cfg);
  return {std::move(fast), std::move(full)};
}

TEST(QuickTrialTest, DecidesEveryTrialAsTheFullWalkDoes) {
  const std::uint64_t n = test::scaled_count(60);
  std::uint64_t quick = 0, prerefused = 0, runs = 0, loaded_quick = 0;
  for (const Family family : {Family::kMetric, Family::kNonMetric, Family::kLoaded}) {
    for (std::uint64_t seed = 1; seed <= n; ++seed) {
      SCOPED_TRACE(std::string(testing::to_string(family)) + " seed " + std::to_string(seed));
      Scenario sc = testing::rich_scenario(seed, family, 10, 3, seed % 2 == 0);
      if (seed % 3 == 0) testing::zero_durations(sc);  // zero-weight cycles: no refusal
      for (const Strategy s : {Strategy::kAuction, Strategy::kExhaustive}) {
        for (const BidRule bid : {BidRule::kMarginal, BidRule::kOrdered}) {
          AllocationConfig cfg = testing::test_config(s, Backtracking::kBackjump, seed);
          if (s == Strategy::kExhaustive) cfg.max_checks = 3000;
          cfg.bid = bid;
          const auto [fast, full] = run_both(sc, cfg);
          expect_same_run(fast, full);
          EXPECT_EQ(full.quick_trial_positions, 0U);
          if (!fast.schedule.empty()) {
            const verify::Verdict v = testing::verify_answer(sc, fast);
            EXPECT_TRUE(v.ok()) << "verifier: " << v.text;
          }
          ++runs;
          prerefused += fast.prerefused_positions;
          (family == Family::kLoaded ? loaded_quick : quick) += fast.quick_trial_positions;
          if (HasFatalFailure()) return;
        }
      }
    }
  }
  std::printf("%llu runs: %llu positions decided in place, %llu refused by precedence\n",
              static_cast<unsigned long long>(runs), static_cast<unsigned long long>(quick),
              static_cast<unsigned long long>(prerefused));
  // The table families' cost model is energy-blind, the loaded family's (a generic CostModel)
  // is not: there every trial is walked.
  EXPECT_GT(quick, 10 * n);
  EXPECT_EQ(loaded_quick, 0U);
}

// A hand-built timeline where the shortcut must step aside. P1 (at L0) takes, in this order
// (a sequence), H (a hover, an action type of no place: it starts and ends where P1 is), Z
// (deliver from L1 to L0) and K (deliver from L0 to L2, a place no travel leaves). K must end
// within 15 s of the start, so its place at the end fails the check, and the search tries the
// other two: between H and Z an estimate of the new timeline fails (Z from L2; decided in
// place: not a refusal), and before H, H now ends at L2 instead of L0, so the old estimates
// after it do not hold (Z from L2 fails there too): the full walk must decide, and it finds an
// estimate failing, not a refused position. No allocation exists. Both runs must agree on every
// count (the refusals above all).
TEST(QuickTrialTest, AMovedSuccessorOrAFailingEstimateIsNoRefusal) {
  Scenario sc;
  TeamMember p1 = testing::airborne_member("P1", {"fly", "carry-box", "hover"}, "L0");
  sc.team = {p1};
  for (const auto& [a, b] : std::vector<std::pair<std::string, std::string>>{
           {"L0", "L1"}, {"L1", "L0"}, {"L0", "L2"}, {"L1", "L2"}})
    sc.cost.set_travel("*", a, b, 10);
  sc.cost.set_duration("*", "hover", 5);
  sc.cost.set_duration("*", "deliver-box@L1>L0", 10);
  sc.cost.set_duration("*", "deliver-box@L0>L2", 10);
  tst::Tst& t = sc.tst;
  t.add_root(tst::NodeKind::kSequence);
  (void)t.add_action(t.root(), "hover");
  const tst::NodeId z = t.add_action(t.root(), "deliver-box");
  t.set_param(z, "from", tst::Param::of_text("L1"));
  t.set_param(z, "to", tst::Param::of_text("L0"));
  const tst::NodeId k = t.add_action(t.root(), "deliver-box");
  t.set_param(k, "from", tst::Param::of_text("L0"));
  t.set_param(k, "to", tst::Param::of_text("L2"));
  t.add_tree_constraint(tst::TemporalConstraint::max_gap(tst::TimeRef::ts(t.root()),
                                                         tst::TimeRef::te(k), 15'000'000'000));
  for (const BidRule bid : {BidRule::kMarginal, BidRule::kOrdered}) {
    AllocationConfig cfg = testing::test_config(Strategy::kAuction, Backtracking::kBackjump, 1);
    cfg.bid = bid;
    const auto [fast, full] = run_both(sc, cfg);
    expect_same_run(fast, full);
    EXPECT_TRUE(fast.schedule.empty());
    EXPECT_TRUE(testing::brute_force(sc).feasible == false);
    // K between H and Z is decided in place (a failing estimate), and so is Z before H when the
    // search backs up (refused: H precedes it); K before H is walked.
    EXPECT_GE(fast.quick_trial_positions, 2U);
  }
}

}  // namespace
}  // namespace tstsim::delegation
