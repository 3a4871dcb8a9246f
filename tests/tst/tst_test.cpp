#include "tst/tst.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace tstsim::tst {
namespace {

constexpr std::int64_t kS = 1'000'000'000;

// The paper's Fig. 1: S(N0) over C(N1) over scans N2, N3, then fly-to N4.
Tst fig1() {
  Tst t;
  const NodeId n0 = t.add_root(NodeKind::kSequence);
  const NodeId n1 = t.add_node(n0, NodeKind::kConcurrent);
  const NodeId n2 = t.add_action(n1, "scan-area");
  const NodeId n3 = t.add_action(n1, "scan-area");
  const NodeId n4 = t.add_action(n0, "fly-to");
  t.set_param(n4, "to", Param::of_text("Dest4"));
  EXPECT_EQ(n2, 2);
  EXPECT_EQ(n3, 3);
  return t;
}

template <typename F>
InputError expect_input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "expected InputError";
  return InputError("", "");
}

TEST(Tst, BuildsFig1) {
  const Tst t = fig1();
  EXPECT_EQ(t.size(), 5u);
  EXPECT_EQ(t.root(), 0);
  EXPECT_EQ(t.node(0).name, "N0");
  EXPECT_EQ(t.node(0).children, (std::vector<NodeId>{1, 4}));
  EXPECT_EQ(t.node(1).children, (std::vector<NodeId>{2, 3}));
  EXPECT_EQ(t.preorder(), (std::vector<NodeId>{0, 1, 2, 3, 4}));
  EXPECT_EQ(t.subtree(1), (std::vector<NodeId>{1, 2, 3}));
  EXPECT_TRUE(t.is_ancestor(0, 3));
  EXPECT_FALSE(t.is_ancestor(4, 3));
  EXPECT_EQ(t.find("N4"), 4);
  EXPECT_FALSE(t.find("N9"));
  EXPECT_TRUE(t.fully_expanded());
  EXPECT_NO_THROW(t.validate());
}

TEST(Tst, CapabilitiesFromActionTypeOrExplicit) {
  Tst t = fig1();
  EXPECT_EQ(t.required_capabilities(2), (std::vector<std::string>{"fly", "scan"}));
  EXPECT_EQ(t.required_capabilities(4), (std::vector<std::string>{"fly"}));
  EXPECT_TRUE(t.required_capabilities(0).empty());
  t.node(4).capabilities = {"fly", "night-vision"};
  EXPECT_EQ(t.required_capabilities(4), (std::vector<std::string>{"fly", "night-vision"}));
  EXPECT_EQ(default_capabilities("fly-carrier"), (std::vector<std::string>{"fly", "fly-carrier"}));
  EXPECT_EQ(default_capabilities("load-box"), (std::vector<std::string>{"fly", "carry-box"}));
  EXPECT_TRUE(default_capabilities("dance").empty());
}

TEST(Tst, StructureRules) {
  Tst t = fig1();
  // Children only under composite nodes.
  auto e = expect_input_error([&] { t.add_action(4, "fly-to"); });
  EXPECT_EQ(e.where(), "tst node N5");
  EXPECT_NE(e.detail().find("not a sequence or concurrent"), std::string::npos);
  // A second root.
  e = expect_input_error([&] { t.add_root(NodeKind::kSequence); });
  EXPECT_NE(e.detail().find("already has a root"), std::string::npos);
  // Duplicate and invalid names.
  e = expect_input_error([&] { t.add_action(1, "fly-to", "N2"); });
  EXPECT_NE(e.detail().find("duplicate node name 'N2'"), std::string::npos);
  e = expect_input_error([&] { t.add_action(1, "fly-to", "9lives"); });
  EXPECT_NE(e.detail().find("not valid"), std::string::npos);
  // Composite without children.
  Tst u;
  const NodeId r = u.add_root(NodeKind::kSequence);
  e = expect_input_error([&] { u.validate(); });
  EXPECT_EQ(e.where(), "tst node N0 children");
  // Unknown action type without capabilities.
  u.add_action(r, "dance");
  e = expect_input_error([&] { u.validate(); });
  EXPECT_EQ(e.where(), "tst node N1 action");
  u.node(1).capabilities = {"dance"};
  EXPECT_NO_THROW(u.validate());
  // Goal nodes: leaves; the tree is then not fully expanded.
  u.add_node(r, NodeKind::kGoal, "deliver boxes");
  EXPECT_FALSE(u.fully_expanded());
  EXPECT_NO_THROW(u.validate());
}

TEST(Tst, NegativeDurationAndBadBounds) {
  Tst t = fig1();
  t.add_node_constraint(2, t.parse_constraint("te - ts <= -5s", 2, "x"));
  auto e = expect_input_error([&] { t.validate(); });
  EXPECT_EQ(e.where(), "tst node N2 constraints[0]");
  EXPECT_NE(e.detail().find("negative duration"), std::string::npos);
  t.remove_node_constraint(2, 0);
  t.set_time_bounds(3, TimePoint::kStart, {20 * kS, 10 * kS});
  e = expect_input_error([&] { t.validate(); });
  EXPECT_EQ(e.where(), "tst node N3 ts");
  EXPECT_NE(e.detail().find("min is greater than max"), std::string::npos);
  t.set_time_bounds(3, TimePoint::kStart, {30 * kS, {}});
  t.set_time_bounds(3, TimePoint::kEnd, {{}, 10 * kS});
  e = expect_input_error([&] { t.validate(); });
  EXPECT_NE(e.detail().find("negative duration"), std::string::npos);
  t.set_time_bounds(3, TimePoint::kEnd, {-1 * kS, {}});
  e = expect_input_error([&] { t.validate(); });
  EXPECT_NE(e.detail().find(">= 0"), std::string::npos);
}

TEST(Tst, NodeConstraintMayOnlyUseOwnTimes) {
  Tst t = fig1();
  auto e = expect_input_error(
      [&] { t.add_node_constraint(2, t.parse_constraint("N3.te <= N2.ts", 2, "x")); });
  EXPECT_NE(e.detail().find("own ts/te"), std::string::npos);
}

TEST(Tst, PrecedenceCycleThroughStructure) {
  Tst t = fig1();
  // N4 comes after N1 in the sequence; demanding N4 end before N2 starts is a cycle.
  t.add_tree_constraint(t.parse_constraint("N4.te <= N2.ts", kNoNode, "x"));
  auto e = expect_input_error([&] { t.validate(); });
  EXPECT_EQ(e.where(), "tst constraints[0]");
  EXPECT_NE(e.detail().find("precedence cycle"), std::string::npos);
  EXPECT_NE(e.detail().find("N4.te <= N2.ts"), std::string::npos) << e.detail();
  // A node before its own ancestor is a cycle too.
  Tst u = fig1();
  u.add_tree_constraint(TemporalConstraint::precedence(TimeRef::te(2), TimeRef::ts(1)));
  EXPECT_THROW(u.validate(), InputError);
  // A gap that allows slack is not a precedence cycle.
  Tst v = fig1();
  v.add_tree_constraint(t.parse_constraint("N2.ts - N4.te <= 60s", kNoNode, "x"));
  EXPECT_NO_THROW(v.validate());
}

TEST(Tst, ConstraintTextRoundTrips) {
  const Tst t = fig1();
  const char* texts[] = {"N2.te <= N4.ts",     "N4.ts - N2.te <= 90s", "N2.ts == N3.ts",
                         "N0.te <= 30min",     "N2.ts >= 10s",         "N4.ts - N2.te >= -1500ms",
                         "N3.te - N3.ts <= 2h"};
  for (const char* text : texts) {
    const TemporalConstraint c = t.parse_constraint(text, kNoNode, "x");
    EXPECT_EQ(t.format_constraint(c), text);
    EXPECT_EQ(t.parse_constraint(t.format_constraint(c), kNoNode, "x"), c);
  }
  // Equivalent spellings normalise to the same constraint.
  EXPECT_EQ(t.parse_constraint("N4.ts >= N2.te", kNoNode, "x"),
            t.parse_constraint("N2.te - N4.ts <= 0", kNoNode, "x"));
  EXPECT_EQ(t.format_constraint(t.parse_constraint("10s <= N2.ts", kNoNode, "x")), "N2.ts >= 10s");
  EXPECT_EQ(t.format_constraint(t.parse_constraint("N4.ts >= N2.te", kNoNode, "x")),
            "N2.te <= N4.ts");
  EXPECT_EQ(t.format_constraint(t.parse_constraint("N4.ts - N2.te >= 5s", kNoNode, "x")),
            "N4.ts - N2.te >= 5s");
  EXPECT_EQ(t.format_constraint(t.parse_constraint("te - ts >= 20s", 2, "x"), 2), "te - ts >= 20s");
  EXPECT_EQ(t.format_constraint(t.parse_constraint("N2.te <= N2.ts + 30min", kNoNode, "x")),
            "N2.te - N2.ts <= 30min");
  // Unqualified names refer to the context node.
  const TemporalConstraint local = t.parse_constraint("te - ts <= 30min", 2, "x");
  EXPECT_EQ(local.plus, TimeRef::te(2));
  EXPECT_EQ(local.minus, TimeRef::ts(2));
  EXPECT_EQ(t.format_constraint(local, 2), "te - ts <= 30min");
  EXPECT_EQ(t.format_constraint(local), "N2.te - N2.ts <= 30min");
}

TEST(Tst, ConstraintTextErrors) {
  const Tst t = fig1();
  auto err = [&](const char* text) {
    return expect_input_error([&] { (void)t.parse_constraint(text, kNoNode, "f#/constraints/0"); });
  };
  InputError e = err("N9.te <= N4.ts");
  EXPECT_EQ(e.where(), "f#/constraints/0");
  EXPECT_NE(e.detail().find("unknown node 'N9'"), std::string::npos);
  EXPECT_NE(err("N2.te < N4.ts").detail().find("missing relation"), std::string::npos);
  EXPECT_NE(err("N2.te + N4.ts <= 5s").detail().find("not a difference"), std::string::npos);
  EXPECT_NE(err("N2.tx <= 5s").detail().find("bad time point"), std::string::npos);
  EXPECT_NE(err("ts <= 5s").detail().find("needs a node name"), std::string::npos);
  EXPECT_NE(err("N2.ts <= 5 parsecs").detail().find("trailing"), std::string::npos);
  EXPECT_NE(err("N2.ts <= 5q").detail().find("bad duration"), std::string::npos);
}

TEST(Tst, RemoveSubtreeDropsItsConstraints) {
  Tst t = fig1();
  t.add_tree_constraint(TemporalConstraint::same_time(TimeRef::ts(2), TimeRef::ts(3)));
  const TreeConstraintId keep = t.add_deadline(1800 * kS);
  t.remove_subtree(1);
  EXPECT_EQ(t.size(), 2u);
  EXPECT_FALSE(t.contains(2));
  EXPECT_FALSE(t.find("N2"));
  EXPECT_EQ(t.node(0).children, (std::vector<NodeId>{4}));
  ASSERT_EQ(t.tree_constraints().size(), 1u);
  EXPECT_EQ(t.tree_constraints().begin()->first, keep);
  EXPECT_EQ(t.format_constraint(t.tree_constraints().at(keep)), "N0.te <= 30min");
  EXPECT_NO_THROW(t.validate());
  // Ids are not reused.
  EXPECT_EQ(t.add_action(0, "fly-to"), 5);
  EXPECT_TRUE(t.remove_tree_constraint(keep));
  EXPECT_FALSE(t.remove_tree_constraint(keep));
}

TEST(Tst, ReplaceBranchAndInsertPosition) {
  Tst t = fig1();
  Tst branch;
  const NodeId s = branch.add_root(NodeKind::kSequence, {}, "Repair");
  const NodeId a = branch.add_action(s, "fly-to", "N2");  // name clash with t's N2
  const NodeId b = branch.add_action(s, "scan-area", "RescanB");
  branch.add_tree_constraint(TemporalConstraint::max_gap(TimeRef::te(a), TimeRef::ts(b), 30 * kS));
  const NodeId r = t.replace_branch(3, branch);
  EXPECT_EQ(t.node(r).name, "Repair");
  EXPECT_EQ(t.node(1).children, (std::vector<NodeId>{2, r}));
  const Node& copy_a = t.node(t.node(r).children[0]);
  EXPECT_EQ(copy_a.action, "fly-to");
  EXPECT_NE(copy_a.name, "N2");  // renamed: N2 is taken
  ASSERT_EQ(t.tree_constraints().size(), 1u);
  EXPECT_EQ(t.format_constraint(t.tree_constraints().begin()->second),
            "RescanB.ts - " + copy_a.name + ".te <= 30s");
  EXPECT_NO_THROW(t.validate());
  // Insert at a position.
  const NodeId first = t.add_node(0, NodeKind::kAction, "fly-to", "Takeoff", 0);
  EXPECT_EQ(t.node(0).children.front(), first);
  // Replacing the root replaces the whole tree.
  const NodeId nr = t.replace_branch(t.root(), branch);
  EXPECT_EQ(t.root(), nr);
  EXPECT_EQ(t.size(), 3u);
}

}  // namespace
}  // namespace tstsim::tst
