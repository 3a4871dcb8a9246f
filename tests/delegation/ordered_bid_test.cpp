// The ordered rule (BidRule::kOrdered, delegation/bid_rules.h): the trial rule over the pre-order
// of most_constrained_first, whose concurrent nodes list their children in decreasing number of
// the tree constraints reaching into their sub-TSTs:
//  - the order on a hand-built tree: counts per sub-TST, a constraint inside one sub-TST
//    counted once, ties and sequence children in the TST's order, nothing else changed;
//  - an ordered allocation's schedule is listed in the TST's own pre-order, not the search's;
//  - on small random instances every answer passes the independent verifier and is never below
//    the brute-force optimum, and the exhaustive strategy with the rule finds the optimum
//    (network_bid_test.cpp, OrderedBidTest.AnswersAreVerifiedAndTheExhaustiveSearchStaysExact).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "delegation/allocator.h"
#include "delegation/bid_rules.h"
#include "delegation/guarantee.h"
#include "tests/delegation/test_scenarios.h"
#include "tests/test_scale.h"

namespace tstsim::delegation {
namespace {

using tst::NodeId;
using tst::TemporalConstraint;
using tst::TimeRef;

std::vector<std::string> names(const tst::Tst& t, const std::vector<NodeId>& ids) {
  std::vector<std::string> out;
  for (NodeId id : ids) out.push_back(t.node(id).name);
  return out;
}

// root (concurrent): A; B (concurrent: B1, B2); C (sequence: C1, C2); D; E.
tst::Tst tree() {
  tst::Tst t;
  const NodeId root = t.add_root(tst::NodeKind::kConcurrent, {}, "root");
  (void)t.add_action(root, "fly-to", "A");
  const NodeId b = t.add_node(root, tst::NodeKind::kConcurrent, {}, "B");
  (void)t.add_action(b, "fly-to", "B1");
  (void)t.add_action(b, "fly-to", "B2");
  const NodeId c = t.add_node(root, tst::NodeKind::kSequence, {}, "C");
  (void)t.add_action(c, "fly-to", "C1");
  (void)t.add_action(c, "fly-to", "C2");
  (void)t.add_action(root, "fly-to", "D");
  (void)t.add_action(root, "fly-to", "E");
  return t;
}

TEST(MostConstrainedFirstTest, OrdersConcurrentChildrenByTheTreeConstraintsReachingThem) {
  tst::Tst t = tree();
  const auto at = [&](const char* name) { return *t.find(name); };
  // No tree constraint: the TST's own pre-order.
  EXPECT_EQ(most_constrained_first(t).preorder(), t.preorder());
  // B: two constraints inside it (counted once each, not once per end) and one to E: 3.
  // C: C2 -> E and C1.ts >= 5 s (an end point at the origin): 2. E: those two and two bounds of
  // its own: 4. A, D: none.
  t.add_tree_constraint(
      TemporalConstraint::same_time(TimeRef::ts(at("B1")), TimeRef::ts(at("B2"))));
  t.add_tree_constraint(
      TemporalConstraint::same_time(TimeRef::te(at("B1")), TimeRef::te(at("B2"))));
  t.add_tree_constraint(
      TemporalConstraint::precedence(TimeRef::te(at("B2")), TimeRef::ts(at("E"))));
  t.add_tree_constraint(
      TemporalConstraint::precedence(TimeRef::te(at("C2")), TimeRef::ts(at("E"))));
  t.add_tree_constraint(
      TemporalConstraint::max_gap(TimeRef::ts(at("C1")), TimeRef::origin(), -5'000'000'000));
  t.add_tree_constraint(
      TemporalConstraint::max_gap(TimeRef::ts(at("E")), TimeRef::origin(), -7'000'000'000));
  t.add_tree_constraint(
      TemporalConstraint::max_gap(TimeRef::origin(), TimeRef::te(at("E")), 900'000'000'000));
  const tst::Tst o = most_constrained_first(t);
  // E (4), B (3; 5 if a constraint inside it counted per end), C (2), then A and D (0) in the
  // TST's order. Inside B, B2 (3: the two synchronizations and E's predecessor) before B1 (2);
  // the sequence C keeps C1, C2.
  EXPECT_EQ(names(o, o.preorder()),
            (std::vector<std::string>{"root", "E", "B", "B2", "B1", "C", "C1", "C2", "A", "D"}));
  EXPECT_EQ(names(t, t.preorder()),
            (std::vector<std::string>{"root", "A", "B", "B1", "B2", "C", "C1", "C2", "D", "E"}));
  // Ids, names, kinds, parents and constraints are the TST's.
  EXPECT_EQ(o.node_ids(), t.node_ids());
  for (NodeId id : t.node_ids()) {
    EXPECT_EQ(o.node(id).name, t.node(id).name);
    EXPECT_EQ(o.node(id).parent, t.node(id).parent);
    EXPECT_EQ(o.node(id).kind, t.node(id).kind);
  }
  EXPECT_EQ(o.tree_constraints(), t.tree_constraints());
}

TEST(OrderedBidTest, TheScheduleIsListedInTheTstsOwnPreorder) {
  int reordered = 0;
  const std::uint64_t n = test::scaled_count(25);
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    for (const testing::Scenario& sc : testing::seed_scenarios(seed)) {
      const bool moved = most_constrained_first(sc.tst).preorder() != sc.tst.preorder();
      AllocationConfig c = testing::test_config(Strategy::kAuction, Backtracking::kBackjump, seed);
      c.bid = BidRule::kOrdered;
      c.max_checks = 60'000;
      const AllocationResult r =
          allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
      if (r.status != AllocationStatus::kAllocated) continue;
      reordered += moved ? 1 : 0;
      std::vector<NodeId> listed;
      for (const ScheduledNode& s : r.schedule) listed.push_back(s.node);
      EXPECT_EQ(listed, sc.tst.preorder()) << "seed " << seed;
      EXPECT_EQ(r.bid, BidRule::kOrdered);
      const verify::Verdict v = testing::verify_answer(sc, r);
      EXPECT_TRUE(v.ok()) << "seed " << seed << ": " << v.text;
    }
  }
  // The instances have precedence and synchronization constraints: some are searched in
  // another order.
  std::printf("%d allocated instances searched in another order\n", reordered);
  EXPECT_GE(reordered, test::scaled_threshold(5, n, 25));
}

// Found while making `ordered` the default (session 10; docs/delegation.md, "Bids"): seed 2236
// of the load-dependent family (PropertyTest.LoadDependentTravelAgreesWithBruteForce's family)
// with N0 = {N1, N2} listed {N2, N1} (most_constrained_first) is searched in another
// pre-order, and there the exhaustive strategy (the paper's bid, chronological backtracking)
// answers 333 s where the brute force finds 313 s; in the TST's own order it finds 313 s.
// Not a search defect but a non-monotone instance: the optimum has P2: N3 N1 N6 N7 (N3 a
// load-box at L1, N1 a deliver-box, N7 a load-box) and P1: N5 N4 N8. In the TST's order N1 is
// placed first and N3 goes before it, so N7 can follow the delivery. In the other order N1
// comes last: on the optimum's prefix (P2: N3; P1: N5 N4; consistent, 275 s) P2 carries B1
// after N3, the test cost model refuses a second load-box, and P2 answers N7's call with no bid
// (no position of N7 in [N3] is feasible: PlatformAgent::best_completion). That prefix is
// refused although its extension with N1 between N3 and N7 is consistent: condition 3 of the
// guarantee (docs/delegation.md, "Guarantee") fails, and so does 2 (N5's end state keeps B1).
// The guarantee analysis called the instance complete: it keyed a platform's between-action
// states by place alone, so the loaded state after a load-box was taken for the empty one at
// the same place. It now keeps what a platform carries in the state and says sound only.
TEST(OrderedBidTest, WhereTheChildOrderChangesTheExhaustiveOptimumTheGuaranteeIsSoundOnly) {
  testing::Scenario sc = testing::rich_scenario(2236, testing::Family::kLoaded);
  const Guarantee g = analyze_guarantee(sc.tst, sc.team, sc.model());
  EXPECT_EQ(g.level, Guarantee::Level::kSound);
  EXPECT_NE(g.reason.find("carrying box"), std::string::npos) << g.reason;
  const testing::BruteForce bf = testing::brute_force(sc, {}, 2'000'000);
  ASSERT_TRUE(bf.feasible);
  EXPECT_EQ(bf.best, std::int64_t{313'000'000'000});
  std::vector<std::int64_t> found;
  for (const bool reorder : {false, true}) {
    if (reorder) sc.tst = most_constrained_first(sc.tst);
    AllocationConfig c =
        testing::test_config(Strategy::kExhaustive, Backtracking::kChronological, 2236);
    c.bid = BidRule::kMarginal;
    const AllocationResult r =
        allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
    ASSERT_EQ(r.status, AllocationStatus::kAllocated);
    EXPECT_TRUE(testing::verify_answer(sc, r).ok());
    EXPECT_GE(r.makespan_ns, bf.best);
    found.push_back(r.makespan_ns);
  }
  // The miss is real and stays: the search is not complete on this instance, and says so.
  EXPECT_EQ(found, (std::vector<std::int64_t>{313'000'000'000, 333'000'000'000}));
}

// The load-dependent family (property_test.cpp's seeds) searched in most_constrained_first's
// order: on every instance the guarantee analysis calls complete, the exhaustive strategy's
// verdict and optimum are the brute force's; a miss on an instance called sound only is
// counted, not a failure. Every answer passes the verifier.
TEST(OrderedBidTest, InAnotherChildOrderTheExhaustiveSearchIsExactWhereTheGuaranteeIsComplete) {
  constexpr std::uint64_t kFull = 250;
  const std::uint64_t n = test::scaled_count(kFull);
  int compared = 0, complete_count = 0, misses = 0, capped = 0;
  for (std::uint64_t seed = 2001; seed < 2001 + n; ++seed) {
    testing::Scenario sc = testing::rich_scenario(seed, testing::Family::kLoaded);
    tst::Tst ordered = most_constrained_first(sc.tst);
    if (ordered.preorder() == sc.tst.preorder()) continue;
    const testing::BruteForce bf = testing::brute_force(sc, {}, 50'000);
    if (bf.budget_hit) continue;
    const bool complete =
        analyze_guarantee(sc.tst, sc.team, sc.model()).level == Guarantee::Level::kComplete;
    sc.tst = std::move(ordered);
    AllocationConfig c =
        testing::test_config(Strategy::kExhaustive, Backtracking::kChronological, seed);
    c.max_checks = 60'000;
    const AllocationResult r =
        allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), c);
    if (r.status == AllocationStatus::kSearchLimit) {
      ++capped;
      continue;
    }
    ++compared;
    complete_count += complete ? 1 : 0;
    const bool allocated = r.status == AllocationStatus::kAllocated;
    if (allocated) {
      const verify::Verdict v = testing::verify_answer(sc, r);
      EXPECT_TRUE(v.ok()) << "seed " << seed << ": " << v.text;
    }
    if (!bf.feasible) {
      EXPECT_FALSE(allocated) << "seed " << seed;
      continue;
    }
    if (allocated) {
      EXPECT_GE(r.makespan_ns, bf.best) << "seed " << seed;
    }
    if (allocated && r.makespan_ns == bf.best) continue;
    if (complete) {
      ADD_FAILURE() << "seed " << seed << " (guarantee complete): "
                    << (allocated ? std::to_string(r.makespan_ns) + " ns" : "no allocation")
                    << ", brute force " << bf.best << " ns";
    } else {
      ++misses;
    }
  }
  std::printf(
      "%d reordered loaded instances compared (%d called complete), %d misses on sound-only "
      "instances, %d runs at the check bound\n",
      compared, complete_count, misses, capped);
  EXPECT_GT(compared, test::scaled_threshold(40, n, kFull));
}

}  // namespace
}  // namespace tstsim::delegation
