// The network bid (delegation/network_bid.cpp, BidRule::kNetwork):
//  - on a hand-made instance with a synchronized pair (N.ts == Y.ts, Y on another platform),
//    the paper's marginal bid is 0 for the platform whose insertion delays Y and the whole
//    chain after it, and the allocation pays +20 s of makespan; the network bid prices that
//    platform at the delayed makespan and the allocation reaches the brute-force optimum;
//  - the trial rule (BidRule::kTrial, trial_positions.cpp) on a hand-made instance where the
//    node has one capable platform: the completion estimate puts it before a node that does not
//    wait, but it has to wait for a predecessor on another platform, and the estimate's order
//    loses 20 s; the trial insertions see the wait and the allocation reaches the optimum;
//  - the trial rule spends no check twice: the winning trial is kept as the real insertion, a
//    ranking made while the platform was priced is reused by the real cfp (counted checks), and
//    a replay hint that puts another position first undoes the kept trial (verified answers
//    after a withdrawal's new round);
//  - on small random instances every network-bid and trial-rule answer passes the independent
//    verifier and is never below the brute-force optimum, and the exhaustive strategy with
//    either rule still finds the optimum.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "delegation/allocator.h"
#include "delegation/guarantee.h"
#include "tests/delegation/test_scenarios.h"
#include "tests/test_scale.h"

namespace tstsim::delegation {
namespace {

using testing::Family;
using testing::Scenario;

constexpr std::int64_t kS = 1'000'000'000;  // ns per s

// Platforms A {a, n}, B {b}, C {n, c}; places L0 and L1, 10 s apart; no homes.
// Root concurrent, in pre-order: Y, Y2 (b, 100 s each, Y before Y2) on B: B's chain [0, 200];
// G1, G2 (a, 10 s at L0) on A, G1 at the mission start, G2.ts == Y2.ts: A idles from 10 s to
// 100 s; H (c, 100 s at L0) on C; then N (n, 50 s at L1) with N.ts == Y.ts.
// A can insert N in its idle gap: its own completion stays 110 s (marginal bid 0), but N then
// starts at 20 s and so must Y: B's chain ends at 220 s. C (starting at L1) does N first at
// [0, 50] and H after it: its completion rises by 50 s, Y stays at 0 and the makespan at 200 s.
Scenario sync_pair_scenario() {
  Scenario sc;
  const std::vector<std::pair<std::string, std::set<std::string>>> team = {
      {"A", {"a", "n"}}, {"B", {"b"}}, {"C", {"n", "c"}}};
  for (const auto& [name, caps] : team) {
    sc.team.push_back(
        testing::airborne_member(name, {caps.begin(), caps.end()}, name == "C" ? "L1" : "L0"));
    testing::two_place_travel(sc, name);
    sc.cost.set_duration(name, "job-y", 100);
    sc.cost.set_duration(name, "job-g", 10);
    sc.cost.set_duration(name, "job-h", 100);
    sc.cost.set_duration(name, "job-n", 50);
  }
  const tst::NodeId root = sc.tst.add_root(tst::NodeKind::kConcurrent, {}, "root");
  auto action = [&](const std::string& name, const std::string& type, const std::string& cap,
                    const std::string& place) {
    const tst::NodeId id = sc.tst.add_action(root, type, name);
    sc.tst.node(id).capabilities = {cap};
    sc.tst.set_param(id, "place", tst::Param::of_text(place));
    return id;
  };
  const tst::NodeId y = action("Y", "job-y", "b", "L0");
  const tst::NodeId y2 = action("Y2", "job-y", "b", "L0");
  const tst::NodeId g1 = action("G1", "job-g", "a", "L0");
  const tst::NodeId g2 = action("G2", "job-g", "a", "L0");
  (void)action("H", "job-h", "c", "L0");
  const tst::NodeId n = action("N", "job-n", "n", "L1");
  using tst::TemporalConstraint;
  using tst::TimeRef;
  sc.tst.add_tree_constraint(TemporalConstraint::precedence(TimeRef::te(y), TimeRef::ts(y2)));
  sc.tst.add_tree_constraint(TemporalConstraint::max_gap(TimeRef::origin(), TimeRef::ts(g1), 0));
  sc.tst.add_tree_constraint(TemporalConstraint::same_time(TimeRef::ts(g2), TimeRef::ts(y2)));
  sc.tst.add_tree_constraint(TemporalConstraint::same_time(TimeRef::ts(n), TimeRef::ts(y)));
  return sc;
}

struct SyncPairRun {
  AllocationResult result;
  std::map<std::string, BidObservation> bids_for_n;  // by platform
};

SyncPairRun allocate_sync_pair(const Scenario& sc, BidRule rule,
                               Strategy strategy = Strategy::kAuction) {
  AllocationConfig c = testing::test_config(strategy, Backtracking::kBackjump, 1);
  c.bid = rule;
  SyncPairRun run;
  const tst::NodeId n = *sc.tst.find("N");
  c.on_bid = [&](const BidObservation& o) {
    if (o.node == n) run.bids_for_n[o.platform] = o;
  };
  run.result = allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
  return run;
}

TEST(NetworkBidTest, SeesTheDelayOfASynchronizedPartnerThatTheMarginalBidMisses) {
  const Scenario sc = sync_pair_scenario();
  const testing::BruteForce bf = testing::brute_force(sc);
  ASSERT_TRUE(bf.feasible);
  EXPECT_EQ(bf.best, 200 * kS);
  const tst::NodeId n = *sc.tst.find("N");

  // The paper's bid: A bids 0 (N fits in its idle gap), C bids 50 s; A gets N and the
  // synchronized Y moves from 0 to 20 s, B's chain with it.
  const SyncPairRun marginal = allocate_sync_pair(sc, BidRule::kMarginal);
  ASSERT_EQ(marginal.result.status, AllocationStatus::kAllocated);
  EXPECT_TRUE(testing::verify_answer(sc, marginal.result).ok());
  ASSERT_EQ(marginal.bids_for_n.size(), 2u);
  EXPECT_EQ(marginal.bids_for_n.at("A").bid_ns, 0);
  EXPECT_EQ(marginal.bids_for_n.at("C").bid_ns, 50 * kS);
  EXPECT_FALSE(marginal.bids_for_n.at("A").network_makespan_ns);
  EXPECT_EQ(marginal.result.allocation.at(n), "A");
  EXPECT_EQ(marginal.result.makespan_ns, 220 * kS);

  // The network bid: the same answers to the cfp, and trial prices A 220 s, C 200 s.
  const SyncPairRun network = allocate_sync_pair(sc, BidRule::kNetwork);
  ASSERT_EQ(network.result.status, AllocationStatus::kAllocated);
  const verify::Verdict v = testing::verify_answer(sc, network.result);
  EXPECT_TRUE(v.ok()) << v.text;
  ASSERT_EQ(network.bids_for_n.size(), 2u);
  EXPECT_EQ(network.bids_for_n.at("A").bid_ns, 0);
  EXPECT_EQ(network.bids_for_n.at("A").network_makespan_ns, 220 * kS);
  EXPECT_EQ(network.bids_for_n.at("C").bid_ns, 50 * kS);
  EXPECT_EQ(network.bids_for_n.at("C").network_makespan_ns, 200 * kS);
  EXPECT_EQ(network.result.allocation.at(n), "C");
  EXPECT_EQ(network.result.makespan_ns, bf.best);
  // The trials' checks are real checks: more of them than the marginal run's.
  EXPECT_GT(network.result.consistency_checks, marginal.result.consistency_checks);
  EXPECT_GT(network.result.constraint.messages, marginal.result.constraint.messages);

  // The bidders' own-timeline rules do not see it either.
  for (BidRule rule : {BidRule::kMakespan, BidRule::kScarce}) {
    const SyncPairRun r = allocate_sync_pair(sc, rule);
    ASSERT_EQ(r.result.status, AllocationStatus::kAllocated);
    EXPECT_EQ(r.result.makespan_ns, 220 * kS) << to_string(rule);
  }
}

// Platforms A {a} (starts at L0) and B {b}; places L0 and L1, 10 s apart; no homes. Root
// concurrent, in pre-order: X (a, 10 s at L1), P (b, 50 s at L0), Y (a, 10 s at L0) with
// P.te <= Y.ts. When Y is auctioned A holds [X]; A's completion estimate ignores Y's wait for
// P (on B): Y first (Y [0, 10], X [20, 30]: 30 s) beats X first (X [10, 20], Y [30, 40]: 40 s).
// In the network Y waits until 50 s: Y first gives Y [50, 60], X [70, 80] (makespan 80 s), X
// first gives X [10, 20], Y [50, 60] (60 s, the optimum).
Scenario waiting_node_scenario() {
  Scenario sc;
  for (const auto& [name, cap] :
       std::vector<std::pair<std::string, std::string>>{{"A", "a"}, {"B", "b"}}) {
    sc.team.push_back(testing::airborne_member(name, {cap}, "L0"));
    testing::two_place_travel(sc, name);
    sc.cost.set_duration(name, "job-x", 10);
    sc.cost.set_duration(name, "job-p", 50);
    sc.cost.set_duration(name, "job-y", 10);
  }
  const tst::NodeId root = sc.tst.add_root(tst::NodeKind::kConcurrent, {}, "root");
  auto action = [&](const std::string& name, const std::string& type, const std::string& cap,
                    const std::string& place) {
    const tst::NodeId id = sc.tst.add_action(root, type, name);
    sc.tst.node(id).capabilities = {cap};
    sc.tst.set_param(id, "place", tst::Param::of_text(place));
    return id;
  };
  (void)action("X", "job-x", "a", "L1");
  const tst::NodeId p = action("P", "job-p", "b", "L0");
  const tst::NodeId y = action("Y", "job-y", "a", "L0");
  sc.tst.add_tree_constraint(
      tst::TemporalConstraint::precedence(tst::TimeRef::te(p), tst::TimeRef::ts(y)));
  return sc;
}

TEST(TrialPositionsTest, SeesTheWaitForAPredecessorOnAnotherPlatform) {
  const Scenario sc = waiting_node_scenario();
  const testing::BruteForce bf = testing::brute_force(sc);
  ASSERT_TRUE(bf.feasible);
  EXPECT_EQ(bf.best, 60 * kS);
  const tst::NodeId x = *sc.tst.find("X");
  const tst::NodeId y = *sc.tst.find("Y");
  auto run = [&](BidRule rule) {
    AllocationConfig c = testing::test_config(Strategy::kAuction, Backtracking::kBackjump, 1);
    c.bid = rule;
    return allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
  };
  // Every node has one capable platform: the bid rules tie, only positions differ.
  for (BidRule rule : {BidRule::kMarginal, BidRule::kNetwork}) {
    const AllocationResult r = run(rule);
    ASSERT_EQ(r.status, AllocationStatus::kAllocated) << to_string(rule);
    EXPECT_TRUE(testing::verify_answer(sc, r).ok()) << to_string(rule);
    EXPECT_EQ(r.makespan_ns, 80 * kS) << to_string(rule);
    EXPECT_EQ(r.timelines.at("A"), (std::vector<tst::NodeId>{y, x})) << to_string(rule);
  }
  const AllocationResult marginal = run(BidRule::kMarginal);
  const AllocationResult trial = run(BidRule::kTrial);
  ASSERT_EQ(trial.status, AllocationStatus::kAllocated);
  const verify::Verdict v = testing::verify_answer(sc, trial);
  EXPECT_TRUE(v.ok()) << v.text;
  EXPECT_EQ(trial.makespan_ns, bf.best);
  EXPECT_EQ(trial.timelines.at("A"), (std::vector<tst::NodeId>{x, y}));
  // The trials are real checks (Y's two positions), counted in the protocol's totals. Y first
  // is priced first (its estimate is lower), X first last; X first wins, so its trial is kept
  // as the real insertion: one check more than the marginal run, not two.
  EXPECT_EQ(trial.consistency_checks, marginal.consistency_checks + 1);
  EXPECT_GT(trial.constraint.messages, marginal.constraint.messages);
}

// Platforms A {a} (starts at L1) and B {b} (at L0); places L0 and L1, 10 s apart; no homes.
// In pre-order: X (a, 10 s at L0), Z (b, 50 s at L0) with X.te <= Z.ts, Y (a, 10 s at L1).
// For Y, A's own completion favours Y first (Y [0, 10], X [20, 30]: 30 s against X [10, 20],
// Y [30, 40]: 40 s), and so does its completion label after the trial (no waits), but Y first
// delays X and so Z on B: makespan 80 s against 70 s (the optimum) with X first. Only the
// mission makespan ranks the positions right.
Scenario delayed_successor_scenario() {
  Scenario sc;
  for (const auto& [name, cap] :
       std::vector<std::pair<std::string, std::string>>{{"A", "a"}, {"B", "b"}}) {
    sc.team.push_back(testing::airborne_member(name, {cap}, name == "A" ? "L1" : "L0"));
    testing::two_place_travel(sc, name);
    sc.cost.set_duration(name, "job-x", 10);
    sc.cost.set_duration(name, "job-z", 50);
    sc.cost.set_duration(name, "job-y", 10);
  }
  const tst::NodeId root = sc.tst.add_root(tst::NodeKind::kConcurrent, {}, "root");
  auto action = [&](const std::string& name, const std::string& type, const std::string& cap,
                    const std::string& place) {
    const tst::NodeId id = sc.tst.add_action(root, type, name);
    sc.tst.node(id).capabilities = {cap};
    sc.tst.set_param(id, "place", tst::Param::of_text(place));
    return id;
  };
  const tst::NodeId x = action("X", "job-x", "a", "L0");
  const tst::NodeId z = action("Z", "job-z", "b", "L0");
  (void)action("Y", "job-y", "a", "L1");
  sc.tst.add_tree_constraint(
      tst::TemporalConstraint::precedence(tst::TimeRef::te(x), tst::TimeRef::ts(z)));
  return sc;
}

TEST(TrialPositionsTest, RanksByTheMissionMakespanNotTheContractorsOwnCompletion) {
  const Scenario sc = delayed_successor_scenario();
  const testing::BruteForce bf = testing::brute_force(sc);
  ASSERT_TRUE(bf.feasible);
  EXPECT_EQ(bf.best, 70 * kS);
  const tst::NodeId x = *sc.tst.find("X");
  const tst::NodeId y = *sc.tst.find("Y");
  for (BidRule rule : {BidRule::kMarginal, BidRule::kTrial}) {
    AllocationConfig c = testing::test_config(Strategy::kAuction, Backtracking::kBackjump, 1);
    c.bid = rule;
    const AllocationResult r =
        allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
    ASSERT_EQ(r.status, AllocationStatus::kAllocated) << to_string(rule);
    const verify::Verdict v = testing::verify_answer(sc, r);
    EXPECT_TRUE(v.ok()) << to_string(rule) << ": " << v.text;
    const bool trial = rule == BidRule::kTrial;
    EXPECT_EQ(r.makespan_ns, (trial ? 70 : 80) * kS) << to_string(rule);
    EXPECT_EQ(r.timelines.at("A"),
              trial ? (std::vector<tst::NodeId>{x, y}) : (std::vector<tst::NodeId>{y, x}))
        << to_string(rule);
  }
}

// The real cfp after a network bid's pricing: the winner ranked its positions by trials while
// it was priced, on the same network (the other bidders' trials are all undone), and reuses that
// ranking instead of pricing its positions a second time. In the synchronized-pair instance, N
// is priced on A (its three positions) and on C (its two: N before or after H), and C wins; the
// real cfp to C then runs one check (N's insertion), not C's two trials again as well (16 checks
// without the reuse, measured by disabling it). The check count is the claim; the constraint
// messages per check depend on the consistency check's own proofs (anchors), so they are not
// pinned here.
TEST(TrialPositionsTest, ReusesThePricedRankingForTheRealCfp) {
  const Scenario sc = sync_pair_scenario();
  const testing::BruteForce bf = testing::brute_force(sc);
  ASSERT_TRUE(bf.feasible);
  const SyncPairRun trial = allocate_sync_pair(sc, BidRule::kTrial);
  ASSERT_EQ(trial.result.status, AllocationStatus::kAllocated);
  const verify::Verdict v = testing::verify_answer(sc, trial.result);
  EXPECT_TRUE(v.ok()) << v.text;
  EXPECT_EQ(trial.result.allocation.at(*sc.tst.find("N")), "C");
  EXPECT_EQ(trial.result.makespan_ns, bf.best);
  EXPECT_EQ(trial.result.consistency_checks, 14u);
}

// A new round after a withdrawal starts with replay hints (the last allocation's positions): a
// hinted position goes first, so a kept winning trial at another position must be undone
// first. Every answer of the re-allocation without the withdrawn platform passes the verifier.
TEST(TrialPositionsTest, AReplayHintBeforeAKeptTrialGivesVerifiedAnswers) {
  int allocated = 0;
  const std::uint64_t n = test::scaled_count(10);
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    for (const Scenario& sc : testing::seed_scenarios(seed)) {
      OperatorSpec op{"OP1", {}};
      OperatorScriptStep withdraw, reject, approve;
      withdraw.kind = OperatorScriptStep::Kind::kWithdraw;
      withdraw.platform = sc.team.back().model.name;
      reject.kind = OperatorScriptStep::Kind::kReject;
      approve.kind = OperatorScriptStep::Kind::kApprove;
      op.script = {withdraw, reject, approve};
      AllocationConfig c = testing::test_config(Strategy::kAuction, Backtracking::kBackjump, seed);
      c.bid = BidRule::kTrial;
      c.max_checks = 60'000;
      const AllocationResult r = allocate_mission(sc.tst, sc.team, {op}, sc.model(), c);
      if (r.status != AllocationStatus::kAllocated) continue;
      ++allocated;
      for (const auto& [node, platform] : r.allocation)
        EXPECT_NE(platform, sc.team.back().model.name) << "seed " << seed;
      const verify::Verdict v = testing::verify_answer(sc, r);
      EXPECT_TRUE(v.ok()) << "seed " << seed << ": " << v.text;
    }
  }
  EXPECT_GE(allocated, test::scaled_threshold(10, n, 10));
}

/// Every answer of `rule` on small random instances passes the verifier and is never below the
/// brute-force optimum; the exhaustive strategy with `rule` reaches the optimum.
void check_answers_and_exhaustive(BidRule rule) {
  int compared = 0, optimal = 0, exhaustive_compared = 0;
  double gap_sum = 0;
  const std::uint64_t n = test::scaled_count(25);
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    for (const Scenario& sc : testing::seed_scenarios(seed)) {
      const testing::BruteForce bf = testing::brute_force(sc, {}, 50'000);
      if (bf.budget_hit) continue;
      AllocationConfig c = testing::test_config(Strategy::kAuction, Backtracking::kBackjump, seed);
      c.bid = rule;
      c.max_checks = 60'000;
      const AllocationResult r =
          allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
      // Where the guarantee analysis calls the search sound only, a missed allocation or
      // optimum is not a failure (as in property_test.cpp); answers must still verify.
      const bool complete =
          analyze_guarantee(sc.tst, sc.team, sc.model()).level == Guarantee::Level::kComplete;
      if (!bf.feasible) {
        EXPECT_NE(r.status, AllocationStatus::kAllocated) << "seed " << seed;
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
      if (r.makespan_ns == bf.best) ++optimal;
      if (bf.best > 0)
        gap_sum +=
            100.0 * static_cast<double>(r.makespan_ns - bf.best) / static_cast<double>(bf.best);
      // The branch and bound with network-priced candidates: still the optimum.
      if (sc.brute_force_model) continue;  // non-metric tables: the brute force's own closure
      AllocationConfig e = c;
      e.strategy = Strategy::kExhaustive;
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
      "%s bid: %d feasible instances, %d at the brute-force optimum, mean gap %.2f %%; "
      "exhaustive with it compared on %d\n",
      std::string(to_string(rule)).c_str(), compared, optimal, compared ? gap_sum / compared : 0.0,
      exhaustive_compared);
  EXPECT_GE(compared, test::scaled_threshold(40, n, 25));
  EXPECT_GE(exhaustive_compared, test::scaled_threshold(20, n, 25));
}

TEST(NetworkBidTest, AnswersAreVerifiedAndTheExhaustiveSearchStaysExact) {
  check_answers_and_exhaustive(BidRule::kNetwork);
}

TEST(TrialPositionsTest, AnswersAreVerifiedAndTheExhaustiveSearchStaysExact) {
  check_answers_and_exhaustive(BidRule::kTrial);
}

// The ordered rule (ordered_bid_test.cpp) searches another pre-order of the same tree.
TEST(OrderedBidTest, AnswersAreVerifiedAndTheExhaustiveSearchStaysExact) {
  check_answers_and_exhaustive(BidRule::kOrdered);
}

}  // namespace
}  // namespace tstsim::delegation
