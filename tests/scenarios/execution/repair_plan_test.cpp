// Tests of scenarios/execution/repair_plan.h: what a repair decides (impossible nodes, pinned
// nodes, what is left of the TST, in-place pins), on small hand-built TSTs, without physics.
// Every expectation is written out by hand from the rules in the header.
#include "scenarios/execution/repair_plan.h"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

namespace tstsim::scenarios {
namespace {

using tst::NodeId;
using tst::NodeKind;
using tst::NodeStatus;
using tst::Param;

vehicles::PlatformModel platform(const std::string& name, std::set<std::string, std::less<>> caps) {
  vehicles::PlatformModel m;
  m.name = name;
  m.capabilities = std::move(caps);
  return m;
}

NodeId deliver(tst::Tst& t, NodeId parent, const std::string& name, const std::string& box) {
  const NodeId n = t.add_action(parent, "deliver-box", name);
  t.set_param(n, "box", Param::of_text(box));
  return n;
}

// Names of the keys of a node map, for readable comparisons.
template <typename V>
std::map<std::string, V> by_name(const tst::Tst& t, const std::map<NodeId, V>& m) {
  std::map<std::string, V> out;
  for (const auto& [n, v] : m) out[t.node(n).name] = v;
  return out;
}

std::vector<std::string> names(const tst::Tst& t, const std::vector<NodeId>& v) {
  std::vector<std::string> out;
  for (NodeId n : v) out.push_back(t.node(n).name);
  return out;
}

TEST(RepairPlanTest, ALostBoxMakesItsNodesImpossible) {
  tst::Tst t;
  const NodeId root = t.add_root(NodeKind::kConcurrent, {}, "R");
  deliver(t, root, "A", "B1");
  deliver(t, root, "B", "B2");
  const auto p1 = platform("P1", {"fly", "carry-box"});
  RepairSituation s;
  s.lost_boxes["B1"] = "lost with P2";
  s.contact = {&p1};
  const auto imp = impossible_nodes(t, {}, s);
  EXPECT_EQ(by_name(t, imp), (std::map<std::string, std::string>{{"A", "box B1 lost with P2"}}));
}

TEST(RepairPlanTest, ALostCarrierStopsOnlyFlyCarrier) {
  tst::Tst t;
  const NodeId root = t.add_root(NodeKind::kConcurrent, {}, "R");
  const NodeId fc = t.add_action(root, "fly-carrier", "F");
  t.set_param(fc, "carrier", Param::of_text("C1"));
  const NodeId ld = t.add_action(root, "load-box", "L");
  t.set_param(ld, "carrier", Param::of_text("C1"));
  t.set_param(ld, "box", Param::of_text("B1"));
  const auto p1 = platform("P1", {"fly", "carry-box", "fly-carrier"});
  RepairSituation s;
  s.lost_carriers["C1"] = "lost with P2";
  s.contact = {&p1};
  EXPECT_EQ(by_name(t, impossible_nodes(t, {}, s)),
            (std::map<std::string, std::string>{{"F", "carrier C1 lost with P2"}}));
}

TEST(RepairPlanTest, NoCapablePlatformInContactUnlessCutOff) {
  tst::Tst t;
  const NodeId root = t.add_root(NodeKind::kConcurrent, {}, "R");
  const NodeId scan = t.add_action(root, "scan-area", "S");
  const NodeId scan2 = t.add_action(root, "scan-area", "S2");
  t.add_action(root, "fly-to", "G");
  const auto p1 = platform("P1", {"fly"});
  RepairSituation s;
  s.contact = {&p1};
  s.cut_off = {scan2};  // its platform is out of contact: it stays with it
  EXPECT_EQ(by_name(t, impossible_nodes(t, {}, s)),
            (std::map<std::string, std::string>{
                {"S", "no live platform can do scan-area (needs fly, scan)"}}));
  s.some_out_of_contact = true;
  EXPECT_EQ(impossible_nodes(t, {}, s).at(scan),
            "no live platform in radio contact can do scan-area (needs fly, scan)");
}

TEST(RepairPlanTest, DoneRunningAndAbortedNodesAreNeverImpossible) {
  tst::Tst t;
  const NodeId root = t.add_root(NodeKind::kConcurrent, {}, "R");
  const NodeId a = deliver(t, root, "A", "B1");
  const NodeId b = deliver(t, root, "B", "B1");
  const NodeId c = deliver(t, root, "C", "B1");
  const NodeId d = deliver(t, root, "D", "B1");
  const auto p1 = platform("P1", {"fly", "carry-box"});
  RepairSituation s;
  s.lost_boxes["B1"] = "lost";
  s.contact = {&p1};
  const NodeStatuses st = {
      {a, NodeStatus::kSucceeded}, {b, NodeStatus::kRunning}, {c, NodeStatus::kAborted}};
  // Only the pending D; a failed node would be listed too (it is re-allocated or aborted).
  EXPECT_EQ(by_name(t, impossible_nodes(t, st, s)),
            (std::map<std::string, std::string>{{"D", "box B1 lost"}}));
  (void)d;
}

TEST(RepairPlanTest, EverythingAfterAnImpossibleChildOfASequenceIsImpossible) {
  // R = seq(X, Y, conc(Z, seq(W, V))), with X's box lost: Y, Z, W, V come after X. Inside the
  // inner sequence, the closure applies on its own too.
  tst::Tst t;
  const NodeId root = t.add_root(NodeKind::kSequence, {}, "R");
  deliver(t, root, "X", "B1");
  t.add_action(root, "fly-to", "Y");
  const NodeId conc = t.add_node(root, NodeKind::kConcurrent, {}, "K");
  t.add_action(conc, "fly-to", "Z");
  const NodeId inner = t.add_node(conc, NodeKind::kSequence, {}, "Q");
  t.add_action(inner, "fly-to", "W");
  t.add_action(inner, "fly-to", "V");
  const auto p1 = platform("P1", {"fly", "carry-box"});
  RepairSituation s;
  s.lost_boxes["B1"] = "lost with P2";
  s.contact = {&p1};
  const std::string after = "comes after X, which cannot be done";
  EXPECT_EQ(
      by_name(t, impossible_nodes(t, {}, s)),
      (std::map<std::string, std::string>{
          {"X", "box B1 lost with P2"}, {"Y", after}, {"Z", after}, {"W", after}, {"V", after}}));
}

TEST(RepairPlanTest, AnAbortedNodeBlocksWhatFollowsButNotWhatIsDone) {
  // R = seq(X aborted, Y succeeded, Z running, U pending): only U.
  tst::Tst t;
  const NodeId root = t.add_root(NodeKind::kSequence, {}, "R");
  const NodeId x = t.add_action(root, "fly-to", "X");
  const NodeId y = t.add_action(root, "fly-to", "Y");
  const NodeId z = t.add_action(root, "fly-to", "Z");
  t.add_action(root, "fly-to", "U");
  const auto p1 = platform("P1", {"fly"});
  RepairSituation s;
  s.contact = {&p1};
  const NodeStatuses st = {
      {x, NodeStatus::kAborted}, {y, NodeStatus::kSucceeded}, {z, NodeStatus::kRunning}};
  EXPECT_EQ(by_name(t, impossible_nodes(t, st, s)),
            (std::map<std::string, std::string>{{"U", "comes after X, which cannot be done"}}));
  // In a concurrent node an impossible child blocks nothing.
  tst::Tst c;
  const NodeId cr = c.add_root(NodeKind::kConcurrent, {}, "R");
  deliver(c, cr, "A", "B1");
  c.add_action(cr, "fly-to", "B");
  const auto p2 = platform("P2", {"fly", "carry-box"});
  RepairSituation s2;
  s2.lost_boxes["B1"] = "lost";
  s2.contact = {&p2};
  EXPECT_EQ(impossible_nodes(c, {}, s2).size(), 1u);
}

TEST(RepairPlanTest, PinsDoneRunningAndCutOffNodesAndDropsTheRest) {
  tst::Tst t;
  const NodeId root = t.add_root(NodeKind::kConcurrent, {}, "R");
  const NodeId a = t.add_action(root, "fly-to", "A");  // succeeded
  const NodeId b = t.add_action(root, "fly-to", "B");  // running
  const NodeId c = t.add_action(root, "fly-to", "C");  // aborted
  const NodeId d = t.add_action(root, "fly-to", "D");  // impossible (failed)
  const NodeId e = t.add_action(root, "fly-to", "E");  // pending, platform cut off
  const NodeId f = t.add_action(root, "fly-to", "F");  // pending
  const NodeStatuses st = {{a, NodeStatus::kSucceeded},
                           {b, NodeStatus::kRunning},
                           {c, NodeStatus::kAborted},
                           {d, NodeStatus::kFailed}};
  const std::map<NodeId, ActualTimes> actual = {{a, {1, 5}}, {b, {3, std::nullopt}}};
  const std::map<NodeId, std::string> owner = {{a, "P1"}, {b, "P2"}, {c, "P1"},
                                               {d, "P1"}, {e, "P3"}, {f, "P1"}};
  const std::map<NodeId, std::int64_t> predicted = {{b, 10}};
  const std::map<NodeId, std::string> impossible = {{d, "box B1 lost"}};
  RepairPins p = pin_nodes(t, st, actual, owner, predicted, 8, {e}, impossible);
  ASSERT_EQ(p.fixed.size(), 3u);
  EXPECT_EQ(p.fixed.at(a).platform, "P1");
  EXPECT_EQ(p.fixed.at(a).start_ns, 1);
  EXPECT_EQ(p.fixed.at(a).end_ns, 5);
  EXPECT_TRUE(p.fixed.at(a).times);
  // Running: started at 3, predicted 10 long, now 8: ends at 13.
  EXPECT_EQ(p.fixed.at(b).platform, "P2");
  EXPECT_EQ(p.fixed.at(b).start_ns, 3);
  EXPECT_EQ(p.fixed.at(b).end_ns, 13);
  EXPECT_TRUE(p.fixed.at(b).times);
  // Cut off: platform pinned, times free.
  EXPECT_EQ(p.fixed.at(e).platform, "P3");
  EXPECT_FALSE(p.fixed.at(e).times);
  EXPECT_EQ(names(t, p.todo), (std::vector<std::string>{"F"}));
  EXPECT_EQ(names(t, p.dropped), (std::vector<std::string>{"C", "D"}));
  // Later than its predicted end, a running node ends no earlier than now.
  p = pin_nodes(t, st, actual, owner, predicted, 20, {e}, impossible);
  EXPECT_EQ(p.fixed.at(b).end_ns, 20);
}

TEST(RepairPlanTest, RemainingTstDropsSubtreesAndEmptiedComposites) {
  // R = seq(K = conc(A, B), C, L = conc(D)); dropping A, B and D leaves R = seq(C).
  tst::Tst t;
  const NodeId root = t.add_root(NodeKind::kSequence, {}, "R");
  const NodeId k = t.add_node(root, NodeKind::kConcurrent, {}, "K");
  const NodeId a = t.add_action(k, "fly-to", "A");
  const NodeId b = t.add_action(k, "fly-to", "B");
  t.add_action(root, "fly-to", "C");
  const NodeId l = t.add_node(root, NodeKind::kConcurrent, {}, "L");
  const NodeId d = t.add_action(l, "fly-to", "D");
  const tst::Tst rt = remaining_tst(t, {a, b, d});
  EXPECT_EQ(names(rt, rt.preorder()), (std::vector<std::string>{"R", "C"}));
  // Everything dropped: the root stays, alone.
  const NodeId c = *t.find("C");
  const tst::Tst none = remaining_tst(t, {a, b, c, d});
  EXPECT_EQ(names(none, none.preorder()), (std::vector<std::string>{"R"}));
  // Nothing dropped: unchanged.
  EXPECT_TRUE(remaining_tst(t, {}) == t);
}

TEST(RepairPlanTest, InPlaceKeepsNodesOfPlatformsInContactButTheFailedOne) {
  tst::Tst t;
  const NodeId root = t.add_root(NodeKind::kConcurrent, {}, "R");
  const NodeId a = t.add_action(root, "fly-to", "A");  // done, pinned already
  const NodeId f = t.add_action(root, "fly-to", "F");  // P1, in contact
  const NodeId g = t.add_action(root, "fly-to", "G");  // P2, lost
  const NodeId h = t.add_action(root, "fly-to", "H");  // P1, the failed node
  const NodeId u = t.add_action(root, "fly-to", "U");  // no owner yet
  std::map<NodeId, delegation::FixedNode> fixed;
  fixed[a] = {"P1", 1, 2, true, {}};
  const std::map<NodeId, std::string> owner = {{a, "P1"}, {f, "P1"}, {g, "P2"}, {h, "P1"}};
  const auto kept = in_place_pins(fixed, {f, g, h, u}, owner, {"P1", "P3"}, h);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_TRUE(kept.at(a).times);
  EXPECT_EQ(kept.at(f).platform, "P1");
  EXPECT_FALSE(kept.at(f).times);
  EXPECT_EQ(kept.count(g) + kept.count(h) + kept.count(u), 0u);
}

}  // namespace
}  // namespace tstsim::scenarios
