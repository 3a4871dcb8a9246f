// Backjumping with coalition nodes (docs/delegation.md "Coalition nodes", "Backjumping"): hand-
// built instances where a coalition node is the culprit of a later node's dead end (Search
// Upwards and Downwards find it, and its next (cover, positions) tuple is tried, skipping the
// decision in between), and where a coalition node itself dead-ends and the search must
// re-allocate an earlier node. Every answer passes the independent verifier and equals the
// optimum of the independent brute force; the backjump shows in the counters.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "delegation/allocator.h"
#include "delegation/bid_rules.h"
#include "delegation/coalition.h"
#include "delegation/guarantee.h"
#include "test_scenarios.h"
#include "tests/delegation/check_oracle.h"
#include "tests/test_scale.h"

namespace tstsim::delegation {
namespace {

using testing::four_place_scenario;
using testing::one_operator;
using testing::Scenario;
using testing::test_config;

constexpr std::int64_t kS = 1'000'000'000;

/// A deliver-box from and to `place` under `parent`, lasting 10 s on every platform, needing
/// `caps` (as the node's own capabilities), ending by `te_max_s` when given (> 0).
tst::NodeId action(Scenario& sc, tst::NodeId parent, const std::string& place,
                   std::vector<std::string> caps, double te_max_s = 0) {
  const tst::NodeId id = sc.tst.add_action(parent, "deliver-box");
  sc.tst.set_param(id, "from", tst::Param::of_text(place));
  sc.tst.set_param(id, "to", tst::Param::of_text(place));
  sc.tst.node(id).capabilities = std::move(caps);
  if (te_max_s > 0) sc.tst.node(id).te.max = static_cast<std::int64_t>(te_max_s * 1e9);
  for (const auto& m : sc.team)
    sc.cost.set_duration(m.model.name, "deliver-box@" + place + ">" + place, 10);
  return id;
}

/// The same with a coalition requirement covering `covers`.
tst::NodeId coalition(Scenario& sc, tst::NodeId parent, const std::string& place,
                      std::vector<std::string> covers, double te_max_s = 0) {
  const tst::NodeId id = action(sc, parent, place, {"fly", "carry-box"}, te_max_s);
  sc.tst.node(id).coalition = tst::Coalition{std::move(covers), 1, 0};
  return id;
}

/// `bid`: the rule every strategy runs with (unset: AllocationConfig's default).
AllocationResult run(const Scenario& sc, Strategy s, Backtracking b,
                     std::optional<BidRule> bid = std::nullopt) {
  AllocationConfig cfg = test_config(s, b, 1);
  if (bid) cfg.bid = *bid;
  return allocate_mission(sc.tst, sc.team, one_operator(), sc.model(), cfg);
}

const std::vector<Strategy> kStrategies{Strategy::kAuction, Strategy::kRandom,
                                        Strategy::kExhaustive};

/// Every strategy and backtracking mode: allocated, verified, and (but random) the brute
/// force's optimum. Returns the auction's run with backjumping. `bid` as in run().
AllocationResult check_all(const Scenario& sc, std::optional<BidRule> bid = std::nullopt) {
  const testing::BruteForce best = testing::brute_force(sc, testing::InForce{});
  EXPECT_TRUE(best.feasible);
  AllocationResult auction;
  for (Strategy s : kStrategies)
    for (Backtracking b : {Backtracking::kBackjump, Backtracking::kChronological}) {
      const AllocationResult r = run(sc, s, b, bid);
      const std::string what = std::string(to_string(s)) + " " + std::string(to_string(b));
      EXPECT_EQ(r.status, AllocationStatus::kAllocated) << what;
      if (r.status != AllocationStatus::kAllocated) continue;
      const verify::Verdict v = testing::verify_answer(sc, r);
      EXPECT_TRUE(v.ok()) << what << ": " << v.text;
      if (s != Strategy::kRandom) {
        EXPECT_EQ(r.makespan_ns, best.best) << what;
      }
      if (s == Strategy::kAuction && b == Backtracking::kChronological) {
        EXPECT_EQ(r.backjumps, 0U);
        EXPECT_GE(r.backtracks, 2U) << "the decision in between is retried first";
      }
      if (s == Strategy::kAuction && b == Backtracking::kBackjump) auction = r;
    }
  return auction;
}

TEST(CoalitionSearchTest, ACoalitionNodeIsTheCulpritOfALaterDeadEndAndStepsItsCover) {
  // C at L2 needs camera (P1) and relay (P2 or P3), by 20 s; F at L1 needs sonar (P2 only),
  // by 12 s; D at L3 needs thermal (P4 only) and is independent of both. The auction's first
  // cover for C is {P1, P2} (P2 is 5 s away, P3 8 s), but then P2 cannot do F in time either
  // way round: F's dead end is C's doing. Search Upwards disconnects C and D, F fits; Search
  // Downwards reconnects C and F fails again: C is the culprit, D is skipped, and C's next
  // tuples lead to the cover {P1, P3}: C 8..18 s, F 0..10 s on P2, D 5..15 s.
  Scenario sc = four_place_scenario(
      {{"camera"}, {"relay", "sonar"}, {"relay"}, {"thermal"}}, {"L0", "L1", "L3", "L0"},
      {{0, 50, 5, 50}, {50, 0, 5, 50}, {50, 50, 8, 0}, {0, 50, 50, 5}});
  const tst::NodeId root = sc.tst.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId c = coalition(sc, root, "L2", {"camera", "relay"}, 20);
  const tst::NodeId d = action(sc, root, "L3", {"thermal"});
  const tst::NodeId f = action(sc, root, "L1", {"sonar"}, 12);
  const AllocationResult r = check_all(sc);
  ASSERT_EQ(r.status, AllocationStatus::kAllocated);
  EXPECT_GE(r.backjumps, 1U);
  EXPECT_GE(r.nodes_skipped, 1U) << "D, between the culprit C and F, is discarded";
  EXPECT_EQ(r.members.at(c), (std::vector<std::string>{"P1", "P3"}));
  EXPECT_EQ(r.allocation.at(f), "P2");
  EXPECT_EQ(r.allocation.at(d), "P4");
  EXPECT_EQ(r.makespan_ns, 18 * kS);
}

TEST(CoalitionSearchTest, ACoalitionNodesDeadEndReallocatesAnEarlierNode) {
  // A at L1 (anyone, by 12 s) goes to P2, which is there (P3 is 1 s away); B at L3 needs
  // thermal (P4). C at L2 needs camera (P1) and relay (P2 only), by 20 s: with A on P2 no
  // (cover, positions) tuple of C fits, C dead-ends. Search Upwards disconnects A and B and C
  // fits; Search Downwards reconnects A and C fails: A is the culprit, B is skipped, A goes to
  // P3 (1..11 s), and C gets {P1, P2} (5..15 s).
  Scenario sc =
      four_place_scenario({{"camera"}, {"relay"}, {}, {"thermal"}}, {"L0", "L1", "L3", "L0"},
                          {{0, 50, 5, 50}, {50, 0, 5, 50}, {50, 1, 50, 0}, {0, 50, 50, 5}});
  const tst::NodeId root = sc.tst.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId a = action(sc, root, "L1", {"fly", "carry-box"}, 12);
  const tst::NodeId b = action(sc, root, "L3", {"thermal"});
  const tst::NodeId c = coalition(sc, root, "L2", {"camera", "relay"}, 20);
  // The premise is the auction in the file's order, A, B, then C: the marginal rule keeps the
  // TST's pre-order. A rule that prices by trials (network, trial, ordered) auctions the
  // coalition node C first (allocation_order, coalition.h): C takes {P1, P2} on empty
  // timelines, A goes to P3 and nothing dead-ends (the same answer, no backjump).
  const AllocationResult r = check_all(sc, BidRule::kMarginal);
  ASSERT_EQ(r.status, AllocationStatus::kAllocated);
  EXPECT_GE(r.backjumps, 1U);
  EXPECT_GE(r.nodes_skipped, 1U) << "B, between the culprit A and C, is discarded";
  EXPECT_EQ(r.allocation.at(a), "P3");
  EXPECT_EQ(r.allocation.at(b), "P4");
  EXPECT_EQ(r.members.at(c), (std::vector<std::string>{"P1", "P2"}));
  EXPECT_EQ(r.makespan_ns, 15 * kS);
}

/// The nodes of `names` in the order the allocation's trace shows their first auction (the
/// first "cfp auction" line naming each): the order in which the search took them.
std::vector<std::string> auction_order(const AllocationResult& r,
                                       const std::vector<std::string>& names) {
  std::vector<std::string> out;
  for (const std::string& line : r.trace) {
    if (line.find(" cfp auction ") == std::string::npos) continue;
    const std::string node = line.substr(line.rfind(' ') + 1);
    const bool wanted = std::find(names.begin(), names.end(), node) != names.end();
    if (wanted && std::find(out.begin(), out.end(), node) == out.end()) out.push_back(node);
  }
  return out;
}

// The order the allocator really auctions in (coalition.h, allocation_order; bid_rules.h,
// most_constrained_first), read from its own protocol trace: root (concurrent) holds A, B (one
// tree constraint, te(B) <= 500 s), the coalition C (camera and relay) and the sequence S of X
// then the coalition Y (relay). The paper's marginal rule auctions the pre-order A, B, C, X, Y.
// The rules that price by trials auction a concurrent node's coalition children first: under
// network and trial C, A, B, X, Y; under ordered, the most constrained first among the others,
// C, B, A, X, Y. A sequence never moves: X before Y, though Y is a coalition. Every answer is
// allocated and verified. (Mutations caught: the allocator's coalitions_first forced false,
// and ordered searching the file's order instead of most_constrained_first's.)
TEST(CoalitionSearchTest, TheAuctionOrderInTheTraceIsCoalitionsFirstUnderAConcurrentNode) {
  Scenario sc = four_place_scenario({{"camera"}, {"relay"}, {"relay"}}, {"L0", "L1", "L3"},
                                    {{0, 5, 5, 5}, {5, 0, 5, 5}, {5, 5, 5, 0}});
  const tst::NodeId root = sc.tst.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId a = action(sc, root, "L1", {"fly", "carry-box"});
  const tst::NodeId b = action(sc, root, "L3", {"fly", "carry-box"});
  const tst::NodeId c = coalition(sc, root, "L2", {"camera", "relay"});
  const tst::NodeId s = sc.tst.add_node(root, tst::NodeKind::kSequence);
  const tst::NodeId x = action(sc, s, "L1", {"fly", "carry-box"});
  const tst::NodeId y = coalition(sc, s, "L3", {"relay"});
  sc.tst.rename(a, "A");
  sc.tst.rename(b, "B");
  sc.tst.rename(c, "C");
  sc.tst.rename(x, "X");
  sc.tst.rename(y, "Y");
  sc.tst.add_tree_constraint(tst::TemporalConstraint{tst::TimeRef::te(b), tst::TimeRef::origin(),
                                                     tst::Relation::kLessEq, 500 * kS});
  const std::vector<std::string> names{"A", "B", "C", "X", "Y"};
  using Order = std::vector<std::string>;
  const std::vector<std::pair<BidRule, Order>> expected{
      {BidRule::kMarginal, {"A", "B", "C", "X", "Y"}},
      {BidRule::kNetwork, {"C", "A", "B", "X", "Y"}},
      {BidRule::kTrial, {"C", "A", "B", "X", "Y"}},
      {BidRule::kOrdered, {"C", "B", "A", "X", "Y"}}};
  for (const auto& [rule, order] : expected)
    for (Backtracking bt : {Backtracking::kBackjump, Backtracking::kChronological}) {
      SCOPED_TRACE(std::string(to_string(rule)) + " " + std::string(to_string(bt)));
      AllocationConfig cfg = test_config(Strategy::kAuction, bt, 1);
      cfg.bid = rule;
      cfg.record_trace = true;
      const AllocationResult r = allocate_mission(sc.tst, sc.team, one_operator(), sc.model(), cfg);
      ASSERT_EQ(r.status, AllocationStatus::kAllocated);
      const verify::Verdict v = testing::verify_answer(sc, r);
      EXPECT_TRUE(v.ok()) << v.text;
      EXPECT_EQ(r.backtracks + r.backjumps, 0U) << "each node auctioned once, in order";
      EXPECT_EQ(auction_order(r, names), order);
    }
}

// The operator's in-place repair with a coalition node. C at L2 is auctioned first: priced as
// a whole, {P1, P2} (C 5..15 s) beats {P1, P3} (8..18 s). G at L1 needs relay and goes to P2,
// which starts there, before C: G 0..10 s, C 15..25 s. The operator adds a 20 s deadline and
// rejects: G has no position by 20 s while C holds P2 (after C it ends at 30 s, on P3 at 60 s),
// so the search steps C, the culprit, through its next tuples to the cover {P1, P3}: C 8..18 s
// and G on P2 0..10 s. The same on links that lose a fifth of the messages: the same proposals,
// verified.
TEST(CoalitionSearchTest, TheOperatorsRepairInPlaceStepsACoalitionNodeToItsNextCover) {
  Scenario sc = four_place_scenario({{"camera"}, {"relay"}, {"relay"}}, {"L0", "L1", "L3"},
                                    {{0, 50, 5, 50}, {50, 0, 5, 50}, {50, 50, 8, 0}});
  const tst::NodeId root = sc.tst.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId c = coalition(sc, root, "L2", {"camera", "relay"});
  const tst::NodeId g = action(sc, root, "L1", {"relay"});
  OperatorScriptStep deadline;
  deadline.kind = OperatorScriptStep::Kind::kAddDeadline;
  deadline.deadline_ns = 20 * kS;
  OperatorScriptStep reject, approve;
  reject.kind = OperatorScriptStep::Kind::kReject;
  approve.kind = OperatorScriptStep::Kind::kApprove;
  const std::vector<OperatorSpec> ops{{"OP1", {deadline, reject, approve}}};
  testing::InForce in_force;
  in_force.deadline_ns = 20 * kS;
  const testing::BruteForce best = testing::brute_force(sc, in_force);
  ASSERT_TRUE(best.feasible);
  EXPECT_EQ(best.best, 18 * kS);
  for (const double loss : {0.0, 0.2}) {
    AllocationConfig cfg = test_config(Strategy::kAuction, Backtracking::kBackjump, 1);
    cfg.link.loss = loss;
    const AllocationResult r = allocate_mission(sc.tst, sc.team, ops, sc.model(), cfg);
    ASSERT_EQ(r.status, AllocationStatus::kAllocated) << "loss " << loss;
    ASSERT_EQ(r.proposals.size(), 2U) << "loss " << loss;
    EXPECT_EQ(r.proposals[0].makespan_ns, 25 * kS);
    EXPECT_FALSE(r.proposals[0].approved);
    EXPECT_TRUE(r.proposals[1].approved);
    EXPECT_EQ(r.makespan_ns, best.best) << "loss " << loss;
    EXPECT_EQ(r.members.at(c), (std::vector<std::string>{"P1", "P3"}));
    EXPECT_EQ(r.allocation.at(g), "P2");
    const verify::Verdict v = testing::verify_answer(sc, r, in_force);
    EXPECT_TRUE(v.ok()) << "loss " << loss << ": " << v.text;
    if (loss > 0) {
      EXPECT_GT(r.transport.retransmissions, 0U) << "the lossy links lost nothing";
    }
  }
}

// A position refused by precedence through a coalition node's shared ts/te: C (camera and
// relay: P1 and P2) comes before A in a sequence; every position of A before C on a member's
// timeline closes a cycle through the member's copy of te(C), which its link makes te(C). The
// exhaustive search tries those positions too: each is refused without a check, and the oracle
// finds each inconsistent when audited; the answer is the brute force's optimum, verified.
TEST(CoalitionCheckTest, APositionBeforeACoalitionPredecessorIsRefusedWithoutACheck) {
  Scenario sc =
      four_place_scenario({{"camera"}, {"relay"}}, {"L0", "L1"}, {{0, 50, 5, 20}, {50, 0, 5, 20}});
  const tst::NodeId root = sc.tst.add_root(tst::NodeKind::kSequence);
  const tst::NodeId c = coalition(sc, root, "L2", {"camera", "relay"});
  (void)action(sc, root, "L3", {"fly", "carry-box"});
  const testing::BruteForce best = testing::brute_force(sc, testing::InForce{});
  ASSERT_TRUE(best.feasible);
  std::uint64_t audited = 0, observed = 0;
  AllocationConfig cfg = test_config(Strategy::kExhaustive, Backtracking::kBackjump, 1);
  cfg.audit_prerefusals = true;
  const auto oracle = testing::oracle_observer(observed);
  cfg.on_check = [&](const CheckObservation& obs) {
    if (!obs.prerefused) return oracle(obs);
    ++audited;
    EXPECT_FALSE(tst::oracle_check(*obs.network).consistent);
  };
  const AllocationResult a = allocate_mission(sc.tst, sc.team, one_operator(), sc.model(), cfg);
  const AllocationResult r = run(sc, Strategy::kExhaustive, Backtracking::kBackjump);
  ASSERT_EQ(r.status, AllocationStatus::kAllocated);
  EXPECT_EQ(r.members.at(c), (std::vector<std::string>{"P1", "P2"}));
  EXPECT_EQ(r.makespan_ns, best.best);
  EXPECT_EQ(a.allocation, r.allocation);
  EXPECT_EQ(a.makespan_ns, r.makespan_ns);
  const verify::Verdict v = testing::verify_answer(sc, r);
  EXPECT_TRUE(v.ok()) << v.text;
  EXPECT_GE(r.prerefused_positions, 2U) << "A before C on P1 and on P2";
  EXPECT_GE(audited, 2U);
}

/// A rich scenario (test_scenarios.h: precedences, synchronizations, time bounds, deadlines)
/// whose deliver-box actions of one parity of their pre-order index are coalition nodes
/// covering x and y (the platforms' random extra capabilities).
Scenario coalition_rich_scenario(std::uint64_t seed,
                                 testing::Family family = testing::Family::kMetric) {
  Scenario sc = testing::rich_scenario(seed, family, 6, 3, true);
  int index = 0;
  for (tst::NodeId id : sc.tst.preorder()) {
    tst::Node& nd = sc.tst.node(id);
    if (nd.is_composite() || nd.action != "deliver-box") continue;
    if (index++ % 2 != static_cast<int>(seed % 2)) continue;
    nd.capabilities = {"fly", "carry-box"};
    nd.coalition = tst::Coalition{{"x", "y"}, 1, 0};
  }
  return sc;
}

// Checks in coalition missions (docs/delegation.md, "Coalition nodes", "The check"): a check
// after an insertion goes on from the labels, or restores them after an undone insertion, as
// without coalitions (the holders of a reset or restore include every member), and a timeline
// position whose chain passes a TST predecessor of the node (through a coalition node's shared
// ts/te too) is refused without a check. On 300 rich scenarios with coalition nodes, auction
// and exhaustive: every check's verdict and earliest times equal the centralized oracle's on
// the network the platforms hold; with audit_prerefusals every refused position is checked
// anyway and the oracle finds it inconsistent, and the run without the audit gives the same
// allocation, members and makespan; the verdict is the brute force's, exhaustive its optimum,
// and every answer passes the verifier. TSTSIM_TEST_SEED runs one seed.
/// A strategy under a bid rule.
struct Run {
  Strategy strategy;
  BidRule bid;
};

/// The body of the oracle tests below: every run of `runs` on the rich scenarios with coalition
/// nodes, every check against the oracle, audited, against the brute force and the verifier.
/// Returns how many instances the runs allocated in the coalition-first order (coalition.h,
/// allocation_order) that differs from the pre-order.
std::uint64_t check_against_the_oracle(const std::vector<Run>& runs,
                                       testing::Family family = testing::Family::kMetric) {
  constexpr std::uint64_t kFull = 300;
  const std::uint64_t n = test::scaled_count(kFull);
  const char* only = std::getenv("TSTSIM_TEST_SEED");
  std::uint64_t checks = 0, full = 0, restored = 0, prerefused = 0, audited = 0;
  std::uint64_t observed = 0, joint = 0, feasible = 0, infeasible = 0, messages = 0;
  std::uint64_t reordered = 0;
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    if (only && std::to_string(seed) != only) continue;
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scenario sc = coalition_rich_scenario(seed, family);
    bool any = false;
    for (tst::NodeId id : sc.tst.preorder()) any = any || sc.tst.node(id).coalition.has_value();
    if (!any) continue;
    const testing::BruteForce bf = testing::brute_force(sc, testing::InForce{});
    EXPECT_FALSE(bf.budget_hit);
    if (bf.budget_hit) continue;
    (bf.feasible ? feasible : infeasible) += 1;
    // Off the metric family the search may be sound only (guarantee.h): then an allocation
    // exists when one is found, and the exhaustive answer is at least the optimum.
    const bool complete =
        family == testing::Family::kMetric ||
        analyze_guarantee(sc.tst, sc.team, sc.model()).level == Guarantee::Level::kComplete;
    for (const Run& run : runs) {
      const Strategy s = run.strategy;
      SCOPED_TRACE(std::string(to_string(s)) + " " + std::string(to_string(run.bid)));
      if (s == Strategy::kAuction && prices_candidates(run.bid) &&
          allocation_order(sc.tst, true) != sc.tst.preorder())
        ++reordered;
      AllocationConfig cfg = test_config(s, Backtracking::kBackjump, seed);
      cfg.bid = run.bid;
      cfg.audit_prerefusals = true;
      const auto oracle = testing::oracle_observer(observed);
      cfg.on_check = [&](const CheckObservation& obs) {
        if (!obs.prerefused) return oracle(obs);
        ++audited;
        EXPECT_FALSE(tst::oracle_check(*obs.network).consistent)
            << "a position refused by precedence is consistent";
      };
      const AllocationResult a = allocate_mission(sc.tst, sc.team, one_operator(), sc.model(), cfg);
      AllocationConfig plain = test_config(s, Backtracking::kBackjump, seed);
      plain.bid = run.bid;
      const AllocationResult r =
          allocate_mission(sc.tst, sc.team, one_operator(), sc.model(), plain);
      EXPECT_EQ(a.allocation, r.allocation);
      EXPECT_EQ(a.members, r.members);
      EXPECT_EQ(a.makespan_ns, r.makespan_ns);
      if (complete) {
        EXPECT_EQ(r.status == AllocationStatus::kAllocated, bf.feasible);
      } else if (r.status == AllocationStatus::kAllocated) {
        EXPECT_TRUE(bf.feasible);
      }
      if (bf.feasible && r.status == AllocationStatus::kAllocated) {
        if (s == Strategy::kExhaustive && complete) {
          EXPECT_EQ(r.makespan_ns, bf.best);
        } else {
          EXPECT_GE(r.makespan_ns, bf.best);
        }
        const verify::Verdict v = testing::verify_answer(sc, r);
        EXPECT_TRUE(v.ok()) << "verifier: " << v.text;
        for (const auto& [node, who] : r.members) joint += who.size() >= 2 ? 1 : 0;
      }
      checks += r.consistency_checks;
      full += r.full_checks;
      restored += r.restored_checks;
      prerefused += r.prerefused_positions;
      messages += r.constraint.messages;
    }
  }
  std::printf(
      "coalition checks (%s): %llu instances (%llu feasible), %llu coalition nodes of 2+ members; "
      "%llu checks (%llu from scratch, %llu restored, %llu incremental), %llu positions refused "
      "by precedence (%llu audited), %llu constraint messages; %llu checks seen by the oracle\n",
      testing::to_string(family), static_cast<unsigned long long>(feasible + infeasible),
      static_cast<unsigned long long>(feasible), static_cast<unsigned long long>(joint),
      static_cast<unsigned long long>(checks), static_cast<unsigned long long>(full),
      static_cast<unsigned long long>(restored),
      static_cast<unsigned long long>(checks - full - restored),
      static_cast<unsigned long long>(prerefused), static_cast<unsigned long long>(audited),
      static_cast<unsigned long long>(messages), static_cast<unsigned long long>(observed));
  if (only || family != testing::Family::kMetric) return reordered;
  EXPECT_GT(feasible, test::scaled_threshold(std::uint64_t{50}, n, kFull));
  // 52 at full scale; the first fifth of the seeds (TSTSIM_TEST_SCALE=0.2) has 8, so the
  // threshold is set where the scaled prefix still clears it.
  EXPECT_GT(joint, test::scaled_threshold(std::uint64_t{30}, n, kFull));
  EXPECT_GT(checks - full - restored, test::scaled_threshold(std::uint64_t{200}, n, kFull));
  EXPECT_GT(restored, test::scaled_threshold(std::uint64_t{50}, n, kFull));
  EXPECT_GT(prerefused, test::scaled_threshold(std::uint64_t{20}, n, kFull));
  EXPECT_GT(audited, test::scaled_threshold(std::uint64_t{20}, n, kFull));
  return reordered;
}

// A repair with a coalition node pinned to its members (times free) while one member is out
// of the team (unavailable: out of radio contact), the leader or another. That member owns no
// node and is in no team list, yet its timeline constrains its copies of the node's ts/te and
// its links tie them to the node's: a check from scratch or a restore must reach it too
// (run_check's holders: every member a repair pinned). On the rich scenarios with coalition
// nodes: the first allocation's joint coalition nodes, each pinned in turn with all its
// members, the cut-off member's other nodes pinned to it, re-allocated by the auction (four
// bid rules) and the exhaustive search; every check's verdict and earliest times (the cut-off
// member's copies among them) against tst::oracle_check, the verdict the brute force's under
// the pins, the exhaustive answer its optimum, every answer verified. Mutation caught:
// run_check leaving the pinned members out of its holders (seed 27, N3 without P3, under
// network and trial: a trial insertion raised the cut-off member's copies and the restore
// that undid it left them raised; the oracle's earliest time differs). Leaving them out of
// a check from scratch only survives: the reset still reaches the member by values (the
// leader's te, or the other members' copies, rise from the reset labels and carry the check's
// reset flag to it), so that half of the rule is a guard the tests cannot tell from that path.
TEST(CoalitionCheckTest, ChecksReachAPinnedMemberOutsideTheTeam) {
  constexpr std::uint64_t kFull = 300;
  const std::uint64_t n = test::scaled_count(kFull);
  std::uint64_t repairs = 0, full = 0, restored = 0, observed = 0, allocated = 0;
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scenario base = coalition_rich_scenario(seed);
    const AllocationResult first =
        run(base, Strategy::kAuction, Backtracking::kBackjump, BidRule::kMarginal);
    if (first.status != AllocationStatus::kAllocated) continue;
    for (const auto& [node, who] : first.members) {
      if (who.size() < 2) continue;
      for (const bool leader_cut_off : {false, true}) {
        const std::string cut = leader_cut_off ? who.front() : who.back();
        SCOPED_TRACE(base.tst.node(node).name + " without " + cut);
        Scenario sc = coalition_rich_scenario(seed);
        testing::InForce in_force;
        FixedNode pin;
        pin.platform = who.front();
        pin.times = false;
        pin.members = who;
        in_force.fixed[node] = pin;
        for (const auto& [other, p] : first.allocation) {
          if (other == node || p != cut || sc.tst.node(other).is_composite()) continue;
          if (first.members.count(other) != 0) continue;
          FixedNode own;
          own.platform = cut;
          own.times = false;
          in_force.fixed[other] = own;
        }
        for (auto& m : sc.team) m.available = m.model.name != cut;
        const testing::BruteForce bf = testing::brute_force(sc, in_force);
        if (bf.budget_hit) continue;
        for (const auto& [s, bid] : {std::pair{Strategy::kAuction, BidRule::kMarginal},
                                     std::pair{Strategy::kAuction, BidRule::kNetwork},
                                     std::pair{Strategy::kAuction, BidRule::kTrial},
                                     std::pair{Strategy::kAuction, BidRule::kOrdered},
                                     std::pair{Strategy::kExhaustive, BidRule::kMarginal}}) {
          SCOPED_TRACE(std::string(to_string(s)) + " " + std::string(to_string(bid)));
          AllocationConfig cfg = test_config(s, Backtracking::kBackjump, seed);
          cfg.bid = bid;
          cfg.on_check = testing::oracle_observer(observed);
          des::Simulator sim;
          des::Network net(sim, des::RandomStream(seed), cfg.link);
          const AllocationResult r = reallocate(sim, net, sc.tst, in_force.fixed, des::Time{},
                                                sc.team, one_operator(), sc.model(), cfg);
          ++repairs;
          full += r.full_checks;
          restored += r.restored_checks;
          EXPECT_EQ(r.status == AllocationStatus::kAllocated, bf.feasible);
          if (r.status != AllocationStatus::kAllocated) continue;
          ++allocated;
          const verify::Verdict v = testing::verify_answer(sc, r, in_force);
          EXPECT_TRUE(v.ok()) << v.text;
          EXPECT_EQ(r.members.at(node), who);
          if (s == Strategy::kExhaustive && bf.feasible) {
            EXPECT_EQ(r.makespan_ns, bf.best);
          }
        }
      }
    }
  }
  std::printf(
      "pinned-member repairs: %llu runs (%llu allocated), %llu checks from scratch, "
      "%llu restored, %llu checks seen by the oracle\n",
      static_cast<unsigned long long>(repairs), static_cast<unsigned long long>(allocated),
      static_cast<unsigned long long>(full), static_cast<unsigned long long>(restored),
      static_cast<unsigned long long>(observed));
  EXPECT_GT(repairs, test::scaled_threshold(std::uint64_t{20}, n, kFull));
  EXPECT_GT(full, test::scaled_threshold(std::uint64_t{100}, n, kFull));
}

TEST(CoalitionCheckTest, ChecksGoOnFromTheLabelsAndRefusePrecedenceAsTheOracleSays) {
  check_against_the_oracle(
      {{Strategy::kAuction, BidRule::kMarginal}, {Strategy::kExhaustive, BidRule::kMarginal}});
}

// The same under the bid rules that price by trials (network, trial), where the auction takes
// a concurrent node's coalition children first (coalition.h, allocation_order): the checks,
// restores and precedence refusals meet coalition nodes allocated before nodes the pre-order
// puts first.
TEST(CoalitionCheckTest, UnderTheTrialPricedOrderTooTheChecksAreTheOracles) {
  const std::uint64_t reordered = check_against_the_oracle(
      {{Strategy::kAuction, BidRule::kNetwork}, {Strategy::kAuction, BidRule::kTrial}});
  std::printf("coalition-first order differs from the pre-order in %llu runs\n",
              static_cast<unsigned long long>(reordered));
  if (std::getenv("TSTSIM_TEST_SEED")) return;
  EXPECT_GT(reordered, test::scaled_threshold(std::uint64_t{50}, test::scaled_count(300), 300))
      << "the coalition-first order is not exercised";
}

// The same where a member's join can loosen its chain (docs/delegation.md, "The check"): with
// travel that breaks the triangle inequality (non-metric) or a platform slower with a box
// (loaded), the chain through a member's copies of a coalition node need not imply the steps
// it replaces, and such a join's check starts from scratch; the others go on from the labels.
// Every check's verdict and earliest times against tst::oracle_check, audited, the verdicts
// the brute force's, exhaustive its optimum, answers verified.
TEST(CoalitionCheckTest, AJoinThatLoosensTheChainIsCheckedFromScratch) {
  for (const testing::Family family : {testing::Family::kNonMetric, testing::Family::kLoaded}) {
    SCOPED_TRACE(testing::to_string(family));
    check_against_the_oracle({{Strategy::kAuction, BidRule::kMarginal},
                              {Strategy::kAuction, BidRule::kTrial},
                              {Strategy::kExhaustive, BidRule::kMarginal}},
                             family);
  }
}

}  // namespace
}  // namespace tstsim::delegation
