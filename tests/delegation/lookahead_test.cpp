// Look-ahead bids for sub-TSTs (delegation/lookahead.cpp, AllocationConfig::lookahead):
//  - on a hand-built carrier group (load, carry, drop) the paper's node-by-node auction splits
//    the group across two platforms and pays 30 s more than keeping it on one; the look-ahead
//    prices the whole group on each platform, finds it shorter than the node-by-node
//    allocation and keeps it together, at the brute-force optimum;
//  - on small random instances every distributed check of a run with the look-ahead agrees
//    with the centralized STN oracle, every answer passes the independent verifier, the verdict
//    (allocated or not) equals the brute force's, and the exhaustive strategy with the look-ahead
//    still reaches the brute-force optimum.
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "delegation/allocator.h"
#include "delegation/guarantee.h"
#include "tests/delegation/check_oracle.h"
#include "tests/delegation/test_scenarios.h"
#include "tests/test_scale.h"
#include "tst/stn_oracle.h"

namespace tstsim::delegation {
namespace {

using testing::Family;
using testing::Scenario;

constexpr std::int64_t kS = 1'000'000'000;  // ns per s

// Places D (depot), E (carrier destination), S (survivor): D-E 50 s, E-S 40 s, D-S 10 s
// (metric). A starts at D with its home at D; B starts at D with its home at E. Root sequence
// (the carrier group): load at D (100 s), carry D -> E (50 s), drop E -> S (40 s).
// The paper's auction: load to A (B would have to fly home to E: +50 s); carry to B (50 s,
// ending at its home, against A's 50 s plus 50 s back home); drop to B (40 s + 40 s home,
// against A's 50 s to E + 40 s + 10 s home). B ends home at 230 s. The group on A ends at
// 100 + 50 + 40 + 10 = 200 s, on B at 230 s: the optimum is 200 s.
Scenario carrier_group_scenario() {
  Scenario sc;
  for (const char* name : {"A", "B"}) {
    TeamMember m = testing::airborne_member(name, {"fly", "carry-box"}, "D");
    m.model.home_place = std::string(name) == "A" ? "D" : "E";
    sc.team.push_back(m);
    const std::vector<std::pair<std::string, std::string>> legs = {
        {"D", "E"}, {"E", "S"}, {"D", "S"}};
    const std::vector<double> secs = {50, 40, 10};
    for (const char* p : {"D", "E", "S"}) sc.cost.set_travel(name, p, p, 0);
    for (std::size_t i = 0; i < legs.size(); ++i) {
      sc.cost.set_travel(name, legs[i].first, legs[i].second, secs[i]);
      sc.cost.set_travel(name, legs[i].second, legs[i].first, secs[i]);
    }
    sc.cost.set_duration(name, "load", 100);
    sc.cost.set_duration(name, "carry", 50);
    sc.cost.set_duration(name, "drop", 40);
  }
  const tst::NodeId root = sc.tst.add_root(tst::NodeKind::kSequence, {}, "group");
  auto action = [&](const std::string& name, const std::string& from, const std::string& to) {
    const tst::NodeId id = sc.tst.add_action(root, name, name);
    sc.tst.node(id).capabilities = {"fly", "carry-box"};
    sc.tst.set_param(id, "from", tst::Param::of_text(from));
    sc.tst.set_param(id, "to", tst::Param::of_text(to));
    return id;
  };
  (void)action("load", "D", "D");
  (void)action("carry", "D", "E");
  (void)action("drop", "E", "S");
  return sc;
}

// The carrier-group tests' premise is the paper's node-by-node auction (BidRule::kMarginal):
// it splits the group at 230 s. The trial-priced default (kOrdered) reaches the 200 s optimum
// node by node (KeepsACarrierGroupTogetherThatTheNodeByNodeAuctionSplits checks that too), so
// there the group has nothing to win.
AllocationResult allocate(const Scenario& sc, bool lookahead, Strategy strategy,
                          std::uint64_t* checks_seen = nullptr, BidRule bid = BidRule::kMarginal) {
  AllocationConfig c = testing::test_config(strategy, Backtracking::kBackjump, 1);
  c.bid = bid;
  c.lookahead = lookahead;
  if (checks_seen) c.on_check = testing::oracle_observer(*checks_seen);
  return allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
}

TEST(LookaheadTest, KeepsACarrierGroupTogetherThatTheNodeByNodeAuctionSplits) {
  const Scenario sc = carrier_group_scenario();
  const testing::BruteForce bf = testing::brute_force(sc);
  ASSERT_TRUE(bf.feasible);
  EXPECT_EQ(bf.best, 200 * kS);
  const tst::NodeId load = *sc.tst.find("load");
  const tst::NodeId carry = *sc.tst.find("carry");
  const tst::NodeId drop = *sc.tst.find("drop");

  // Node by node (the paper's auction): the group is split, 230 s.
  const AllocationResult plain = allocate(sc, false, Strategy::kAuction);
  ASSERT_EQ(plain.status, AllocationStatus::kAllocated);
  EXPECT_TRUE(testing::verify_answer(sc, plain).ok());
  EXPECT_EQ(plain.allocation.at(load), "A");
  EXPECT_EQ(plain.allocation.at(carry), "B");
  EXPECT_EQ(plain.allocation.at(drop), "B");
  EXPECT_EQ(plain.makespan_ns, 230 * kS);
  EXPECT_EQ(plain.lookahead_groups, 0u);

  // With the look-ahead: the whole group on A, 200 s (the optimum).
  std::uint64_t checks_seen = 0;
  const AllocationResult ahead = allocate(sc, true, Strategy::kAuction, &checks_seen);
  ASSERT_EQ(ahead.status, AllocationStatus::kAllocated);
  EXPECT_EQ(checks_seen, ahead.consistency_checks);
  const verify::Verdict v = testing::verify_answer(sc, ahead);
  EXPECT_TRUE(v.ok()) << v.text;
  for (const tst::NodeId n : {load, carry, drop}) EXPECT_EQ(ahead.allocation.at(n), "A");
  EXPECT_EQ(ahead.makespan_ns, bf.best);
  EXPECT_EQ(ahead.lookahead_groups, 1u);
  EXPECT_EQ(ahead.lookahead_taken, 1u);
  // The group trials and the node-by-node trial are real protocol work.
  EXPECT_GT(ahead.consistency_checks, plain.consistency_checks);
  EXPECT_GT(ahead.delegation.messages, plain.delegation.messages);

  // The trial-priced default bid (kOrdered) prices each node by the mission makespan after its
  // insertion: node by node it reaches the optimum already (200 s), and the look-ahead, which
  // compares, keeps that allocation (the group is not strictly shorter).
  for (const bool on : {false, true}) {
    const AllocationResult o = allocate(sc, on, Strategy::kAuction, nullptr, BidRule::kOrdered);
    ASSERT_EQ(o.status, AllocationStatus::kAllocated);
    const verify::Verdict vo = testing::verify_answer(sc, o);
    EXPECT_TRUE(vo.ok()) << vo.text;
    EXPECT_EQ(o.makespan_ns, bf.best) << "lookahead " << on;
    EXPECT_EQ(o.lookahead_groups, on ? 1u : 0u);
    EXPECT_EQ(o.lookahead_taken, 0u);
  }

  // The exhaustive strategy finds the same optimum with and without it.
  for (const bool on : {false, true}) {
    const AllocationResult x = allocate(sc, on, Strategy::kExhaustive);
    ASSERT_EQ(x.status, AllocationStatus::kAllocated);
    EXPECT_TRUE(testing::verify_answer(sc, x).ok());
    EXPECT_EQ(x.makespan_ns, bf.best) << "lookahead " << on;
    EXPECT_TRUE(x.exhausted);
  }
}

TEST(LookaheadTest, TheGroupBidsGoOverLossyReorderingLinks) {
  // The whole-group cfp and its trial's checks, label reads and retractions go through the
  // reliable transport like every other message: the answer is the loss-free one.
  const Scenario sc = carrier_group_scenario();
  const AllocationResult clean = allocate(sc, true, Strategy::kAuction);
  ASSERT_EQ(clean.status, AllocationStatus::kAllocated);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    AllocationConfig c = testing::test_config(Strategy::kAuction, Backtracking::kBackjump, seed);
    c.bid = BidRule::kMarginal;  // the premise: the group wins (see allocate())
    c.lookahead = true;
    c.link.jitter = des::Time::ms(3);
    c.link.loss = 0.4;
    c.link.duplication = 0.2;
    c.link.reorder = 0.3;
    c.link.reorder_delay = des::Time::ms(15);
    const AllocationResult r =
        allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
    ASSERT_EQ(r.status, AllocationStatus::kAllocated) << "seed " << seed;
    EXPECT_TRUE(testing::verify_answer(sc, r).ok()) << "seed " << seed;
    EXPECT_EQ(r.allocation, clean.allocation) << "seed " << seed;
    EXPECT_EQ(r.makespan_ns, clean.makespan_ns) << "seed " << seed;
    EXPECT_EQ(r.lookahead_taken, 1u) << "seed " << seed;
    EXPECT_GT(r.transport.retransmissions, 0u) << "seed " << seed;
  }
}

TEST(LookaheadTest, KeepsTheNodeByNodeAllocationWhenItIsNotWorse) {
  // One platform: the group and the node-by-node allocation are the same; the trial is kept
  // (no second allocation of the group).
  Scenario sc = carrier_group_scenario();
  sc.team.pop_back();
  const AllocationResult plain = allocate(sc, false, Strategy::kAuction);
  const AllocationResult ahead = allocate(sc, true, Strategy::kAuction);
  ASSERT_EQ(plain.status, AllocationStatus::kAllocated);
  ASSERT_EQ(ahead.status, AllocationStatus::kAllocated);
  EXPECT_TRUE(testing::verify_answer(sc, ahead).ok());
  EXPECT_EQ(ahead.makespan_ns, plain.makespan_ns);
  EXPECT_EQ(ahead.allocation, plain.allocation);
  EXPECT_EQ(ahead.lookahead_groups, 1u);
  EXPECT_EQ(ahead.lookahead_taken, 0u);
}

// Under the paper's bid and under the default (trial-priced, ordered) bid: the look-ahead's
// answers verify, its verdict is the brute force's and the exhaustive optimum holds. Only under
// the paper's bid must some group win: the trial-priced node-by-node auction is at most as long
// as the group on every sub-TST of these instances (0 taken of 45 at full scale).
void check_lookahead_answers(BidRule bid) {
  SCOPED_TRACE("bid " + std::string(to_string(bid)));
  int compared = 0, infeasible = 0, exhaustive_compared = 0, groups = 0, taken = 0;
  int better = 0, worse = 0;
  std::uint64_t checks_seen = 0;
  const std::uint64_t n = test::scaled_count(25);
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    for (const Scenario& sc : testing::seed_scenarios(seed)) {
      const testing::BruteForce bf = testing::brute_force(sc, {}, 50'000);
      if (bf.budget_hit) continue;
      AllocationConfig c = testing::test_config(Strategy::kAuction, Backtracking::kBackjump, seed);
      c.bid = bid;
      c.lookahead = true;
      c.max_checks = 60'000;
      c.on_check = testing::oracle_observer(checks_seen);
      const AllocationResult r =
          allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
      ASSERT_NE(r.status, AllocationStatus::kSearchLimit) << "seed " << seed;
      groups += static_cast<int>(r.lookahead_groups);
      taken += static_cast<int>(r.lookahead_taken);
      // Where the guarantee analysis calls the search sound only, a missed allocation or
      // optimum is not a failure (as in property_test.cpp); answers must still verify.
      const bool complete =
          analyze_guarantee(sc.tst, sc.team, sc.model()).level == Guarantee::Level::kComplete;
      if (!bf.feasible) {
        EXPECT_NE(r.status, AllocationStatus::kAllocated) << "seed " << seed;
        ++infeasible;
        continue;
      }
      if (r.status != AllocationStatus::kAllocated) {
        EXPECT_FALSE(complete) << "seed " << seed << ": no allocation, brute force " << bf.best;
        continue;
      }
      const verify::Verdict v = testing::verify_answer(sc, r);
      EXPECT_TRUE(v.ok()) << "seed " << seed << ": " << v.text;
      if (!sc.brute_force_model) {
        EXPECT_GE(r.makespan_ns, bf.best) << "seed " << seed;
      }
      ++compared;
      AllocationConfig p = c;
      p.lookahead = false;
      p.on_check = nullptr;
      const AllocationResult plain =
          allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), p);
      if (plain.status == AllocationStatus::kAllocated) {
        better += r.makespan_ns < plain.makespan_ns ? 1 : 0;
        worse += r.makespan_ns > plain.makespan_ns ? 1 : 0;
      }
      // The branch and bound with the look-ahead: still the optimum.
      if (sc.brute_force_model) continue;  // non-metric tables: the brute force's own closure
      AllocationConfig e = c;
      e.strategy = Strategy::kExhaustive;
      e.on_check = nullptr;
      const AllocationResult x =
          allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), e);
      if (x.status == AllocationStatus::kSearchLimit || !complete) continue;
      ASSERT_EQ(x.status, AllocationStatus::kAllocated) << "seed " << seed;
      EXPECT_TRUE(testing::verify_answer(sc, x).ok()) << "seed " << seed;
      EXPECT_EQ(x.makespan_ns, bf.best) << "seed " << seed;
      EXPECT_TRUE(x.exhausted);
      ++exhaustive_compared;
    }
  }
  std::printf(
      "lookahead (bid %s): %d feasible instances (%d infeasible confirmed), %d sub-TSTs compared, "
      "group "
      "taken on %d; against the plain auction %d better, %d worse; exhaustive compared on %d\n",
      std::string(to_string(bid)).c_str(), compared, infeasible, groups, taken, better, worse,
      exhaustive_compared);
  EXPECT_GE(compared, test::scaled_threshold(40, n, 25));
  EXPECT_GT(groups, 0);
  if (bid == BidRule::kMarginal) {
    EXPECT_GT(taken, 0);
  }
  EXPECT_GT(checks_seen, 0u);
  EXPECT_GE(exhaustive_compared, test::scaled_threshold(20, n, 25));
}

TEST(LookaheadTest, AnswersAreVerifiedTheVerdictIsBruteForcesAndTheExhaustiveOptimumHolds) {
  check_lookahead_answers(BidRule::kMarginal);
  check_lookahead_answers(BidRule::kOrdered);
}

}  // namespace
}  // namespace tstsim::delegation
