#include "tst/tst_network.h"

#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "tst/stn_oracle.h"
#include "tst/tst_json.h"

namespace tstsim::tst {
namespace {

constexpr std::int64_t kMin = 60'000'000'000;

std::string data_path(const std::string& name) {
  return std::string(TSTSIM_SOURCE_DIR) + "/tests/tst/data/" + name;
}

// Constraint (from, to, weight) as "to - from <= w" with variable names, for set comparison.
std::set<std::string> edges(const Stn& stn) {
  std::set<std::string> out;
  for (ConstraintId id : stn.active_constraints()) {
    const Constraint& c = stn.constraint(id);
    out.insert(stn.variable_name(c.to) + " - " + stn.variable_name(c.from) +
               " <= " + std::to_string(c.weight));
  }
  return out;
}

// The paper's Fig. 2: the network the Fig. 1 TST defines.
TEST(TstNetwork, Fig2ConstraintsOfFig1) {
  const Tst t = load_tst_file(data_path("fig1.tst.json"));
  Stn stn;
  const TstNetwork net = build_tst_network(t, stn);
  EXPECT_EQ(stn.num_variables(), 11u);  // origin + 5 x (ts, te)
  EXPECT_EQ(stn.variable_name(net.of(2).ts), "N2.ts");
  EXPECT_EQ(stn.variable_name(net.of(4).te), "N4.te");
  const std::set<std::string> want = {
      // every node starts at or after mission start, and ends after it starts
      "origin - N0.ts <= 0", "origin - N1.ts <= 0", "origin - N2.ts <= 0", "origin - N3.ts <= 0",
      "origin - N4.ts <= 0", "N0.ts - N0.te <= 0", "N1.ts - N1.te <= 0", "N2.ts - N2.te <= 0",
      "N3.ts - N3.te <= 0", "N4.ts - N4.te <= 0",
      // containment: N0 ⊇ N1, N4; N1 ⊇ N2, N3
      "N0.ts - N1.ts <= 0", "N1.te - N0.te <= 0", "N0.ts - N4.ts <= 0", "N4.te - N0.te <= 0",
      "N1.ts - N2.ts <= 0", "N2.te - N1.te <= 0", "N1.ts - N3.ts <= 0", "N3.te - N1.te <= 0",
      // sequence N0: N1 before N4
      "N1.te - N4.ts <= 0"};
  EXPECT_EQ(edges(stn), want);
  EXPECT_EQ(net.constraints.size(), want.size());
  for (ConstraintId id : net.constraints) {
    EXPECT_EQ(stn.constraint(id).owner.kind, Owner::Kind::kTst);
  }
  const StnResult r = stn.check();
  ASSERT_TRUE(r.consistent);
  EXPECT_EQ(r.earliest[net.of(4).ts], 0);
}

// Platforms add their action models: N2 takes 10 min, N3 15 min, N4 5 min.
TEST(TstNetwork, Fig1ScheduleWithPlatformDurations) {
  const Tst t = load_tst_file(data_path("fig1.tst.json"));
  Stn stn;
  const TstNetwork net = build_tst_network(t, stn);
  auto duration = [&](NodeId n, const char* platform, std::int64_t d) {
    return stn.add_and_check(net.of(n).ts, net.of(n).te, d, Owner::platform(platform, n),
                             "duration upper")
               .consistent &&
           stn.add_and_check(net.of(n).te, net.of(n).ts, -d, Owner::platform(platform, n),
                             "duration lower")
               .consistent;
  };
  ASSERT_TRUE(duration(2, "P1", 10 * kMin));
  ASSERT_TRUE(duration(3, "P2", 15 * kMin));
  ASSERT_TRUE(duration(4, "P1", 5 * kMin));
  const StnResult r = stn.solve();
  ASSERT_TRUE(r.consistent);
  EXPECT_EQ(r.earliest[net.of(1).te], 15 * kMin);  // concurrent: the longer scan
  EXPECT_EQ(r.earliest[net.of(4).ts], 15 * kMin);  // sequence: fly after both scans
  EXPECT_EQ(r.earliest[net.of(0).te], 20 * kMin);
  EXPECT_EQ(r.latest[net.of(0).te], kUnbounded);
  EXPECT_EQ(r.latest[net.of(2).ts], kUnbounded);
  // The operator's 18-minute deadline is inconsistent; the witness names the nodes/platforms.
  const AddResult d =
      stn.add_and_check(kOrigin, net.of(0).te, 18 * kMin, Owner::op("OP1"), "mission deadline");
  EXPECT_FALSE(d.consistent);
  EXPECT_TRUE(is_negative_cycle(stn, d.witness));
  const std::string text = stn.describe_witness(d.witness);
  EXPECT_NE(text.find("operator OP1: mission deadline"), std::string::npos) << text;
  EXPECT_NE(text.find("platform P2 node 3"), std::string::npos) << text;
  EXPECT_NE(text.find("N1 before N4"), std::string::npos) << text;
  // Backjumping: disconnect P2's sub-network for N3, re-allocate N3 to a faster P3.
  EXPECT_EQ(stn.remove_owner(Owner::platform("P2", 3)), 2u);
  ASSERT_TRUE(duration(3, "P3", 12 * kMin));
  EXPECT_TRUE(
      stn.add_and_check(kOrigin, net.of(0).te, 18 * kMin, Owner::op("OP1"), "deadline").consistent);
  const StnResult after = stn.solve();
  EXPECT_EQ(after.earliest[net.of(0).te], 17 * kMin);
  EXPECT_EQ(after.latest[net.of(4).ts], 13 * kMin);
  const StnResult oracle = oracle_check(stn);
  EXPECT_EQ(after.earliest, oracle.earliest);
  EXPECT_EQ(after.latest, oracle.latest);
}

TEST(TstNetwork, BoundsNodeAndTreeConstraints) {
  const Tst t = tst_from_json(nlohmann::json::parse(R"({"nodes": [
      {"id": 0, "kind": "C", "children": ["A", "B"]},
      {"id": 1, "name": "A", "kind": "action", "action": "fly-to", "ts": {"min": "10s"},
       "constraints": ["te - ts >= 1min", "te - ts <= 2min"]},
      {"id": 2, "name": "B", "kind": "action", "action": "fly-to", "te": {"max": "10min"}}],
      "constraints": ["A.te <= B.ts", "B.ts - A.te <= 30s"]})"),
                              "t#");
  Stn stn;
  const TstNetwork net = build_tst_network(t, stn);
  const StnResult r = stn.check();
  ASSERT_TRUE(r.consistent);
  EXPECT_EQ(r.earliest[net.of(1).ts], 10'000'000'000);
  EXPECT_EQ(r.earliest[net.of(2).ts], 70'000'000'000);
  EXPECT_EQ(r.latest[net.of(2).ts], 10 * kMin);
  EXPECT_EQ(r.latest[net.of(1).te], 10 * kMin);
  // Origins locate every generated constraint.
  int tree = 0, node = 0, bounds = 0;
  for (ConstraintId id : net.constraints) {
    const ConstraintOrigin* o = net.origin_of(id);
    ASSERT_NE(o, nullptr);
    tree += o->kind == ConstraintOrigin::Kind::kTreeConstraint;
    node += o->kind == ConstraintOrigin::Kind::kNodeConstraint;
    bounds += o->kind == ConstraintOrigin::Kind::kTimeBounds;
  }
  EXPECT_EQ(tree, 2);
  EXPECT_EQ(node, 2);
  EXPECT_EQ(bounds, 2);
  // Temporal inconsistency (window too tight) is a normal outcome, not an input error.
  Tst tight = t;
  tight.add_deadline(30'000'000'000);
  const TstSummary s = summarize(tight);
  EXPECT_FALSE(s.consistent);
  EXPECT_NE(s.witness.find("cycle total"), std::string::npos);
  EXPECT_TRUE(summarize(t).consistent);
}

TEST(TstNetwork, ReplaceBranchInTheNetwork) {
  Tst t = load_tst_file(data_path("fig1.tst.json"));
  Stn stn;
  TstNetwork net = build_tst_network(t, stn);
  stn.add_constraint(net.of(3).te, net.of(3).ts, -20 * kMin, Owner::platform("P2", 3), "scan B");
  // Repair: replace N3 by a sequence of two shorter scans.
  Tst branch;
  const NodeId s = branch.add_root(NodeKind::kSequence, {}, "RescanB");
  branch.add_action(s, "scan-area", "B1");
  branch.add_action(s, "scan-area", "B2");
  const std::vector<NodeId> old = t.subtree(3);
  EXPECT_GT(remove_branch_constraints(net, old, stn), 0u);
  stn.remove_if([](const Constraint& c) { return c.owner.node == 3; });
  const NodeId nr = t.replace_branch(3, branch);
  add_branch_constraints(t, nr, stn, net);
  // Same constraints as building the edited tree from scratch (compare by names).
  Stn fresh;
  build_tst_network(t, fresh);
  std::set<std::string> got = edges(stn);
  const std::set<std::string> want = edges(fresh);
  EXPECT_EQ(got, want);
}

TEST(TstNetwork, PrecedenceCycleDetection) {
  Tst t = load_tst_file(data_path("fig1.tst.json"));
  EXPECT_FALSE(find_precedence_cycle(t));
  t.add_tree_constraint(TemporalConstraint::precedence(TimeRef::te(4), TimeRef::ts(3)));
  const auto cycle = find_precedence_cycle(t);
  ASSERT_TRUE(cycle);
  EXPECT_TRUE(std::any_of(
      cycle->constraints.begin(), cycle->constraints.end(),
      [](const ConstraintOrigin& o) { return o.kind == ConstraintOrigin::Kind::kTreeConstraint; }));
  EXPECT_NE(cycle->text.find("N1 before N4"), std::string::npos) << cycle->text;
}

}  // namespace
}  // namespace tstsim::tst
