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
  // B: two constraints inside it (counted once each) and one to E: 3. C: C2 -> E and
  // C1.ts >= 5 s (an end point at the origin): 2. E: 2. A, D: none.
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
  const tst::Tst o = most_constrained_first(t);
  // B (3) first; C and E (2 each) in the TST's order; then A and D (0) in the TST's order.
  // Inside B, B2 (3: the two synchronizations and E's predecessor) before B1 (2); the sequence C
  // keeps C1, C2 although C1 has one constraint and C2 one.
  EXPECT_EQ(names(o, o.preorder()),
            (std::vector<std::string>{"root", "B", "B2", "B1", "C", "C1", "C2", "E", "A", "D"}));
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

}  // namespace
}  // namespace tstsim::delegation
