#include "tst/stn.h"

#include <gtest/gtest.h>

#include "tst/stn_oracle.h"

namespace tstsim::tst {
namespace {

constexpr std::int64_t kS = 1'000'000'000;

TEST(Stn, OriginAndBounds) {
  Stn stn;
  EXPECT_EQ(stn.num_variables(), 1u);
  const VarId a = stn.add_variable("a");
  const VarId b = stn.add_variable("b");
  stn.add_interval(kOrigin, a, 10 * kS, 20 * kS);  // 10 <= a <= 20
  stn.add_interval(a, b, 5 * kS, 7 * kS);          // 5 <= b - a <= 7
  const StnResult r = stn.check();
  ASSERT_TRUE(r.consistent);
  EXPECT_EQ(r.earliest[kOrigin], 0);
  EXPECT_EQ(r.latest[kOrigin], 0);
  EXPECT_EQ(r.earliest[a], 10 * kS);
  EXPECT_EQ(r.latest[a], 20 * kS);
  EXPECT_EQ(r.earliest[b], 15 * kS);
  EXPECT_EQ(r.latest[b], 27 * kS);
}

TEST(Stn, UnboundedVariables) {
  Stn stn;
  const VarId a = stn.add_variable("a");
  const VarId b = stn.add_variable("b");
  stn.add_constraint(a, kOrigin, 0);  // a >= 0
  const StnResult r = stn.check();
  ASSERT_TRUE(r.consistent);
  EXPECT_EQ(r.earliest[a], 0);
  EXPECT_EQ(r.latest[a], kUnbounded);
  EXPECT_EQ(r.earliest[b], -kUnbounded);
  EXPECT_EQ(r.latest[b], kUnbounded);
}

TEST(Stn, NegativeCycleWitness) {
  Stn stn;
  const VarId a = stn.add_variable("a");
  const VarId b = stn.add_variable("b");
  stn.add_constraint(a, b, 10 * kS, Owner::tst(2), "b - a <= 10s");
  const ConstraintId c2 =
      stn.add_constraint(b, a, -11 * kS, Owner::platform("P1", 3), "a - b <= -11s");
  const StnResult r = stn.check();
  EXPECT_FALSE(r.consistent);
  EXPECT_TRUE(is_negative_cycle(stn, r.witness));
  EXPECT_EQ(r.witness.size(), 2u);
  const std::string text = stn.describe_witness(r.witness);
  EXPECT_NE(text.find("platform P1 node 3"), std::string::npos) << text;
  EXPECT_NE(text.find("cycle total: -1s"), std::string::npos) << text;
  // Removing the platform's constraint restores consistency.
  EXPECT_TRUE(stn.remove_constraint(c2));
  EXPECT_FALSE(stn.remove_constraint(c2));
  EXPECT_TRUE(stn.check().consistent);
  EXPECT_TRUE(stn.is_consistent());
}

TEST(Stn, CycleInComponentNotReachingOrigin) {
  Stn stn;
  const VarId a = stn.add_variable("a");
  const VarId b = stn.add_variable("b");
  const VarId c = stn.add_variable("c");
  stn.add_constraint(a, b, 1);
  stn.add_constraint(b, c, 1);
  stn.add_constraint(c, a, -3);
  const StnResult r = stn.check();
  EXPECT_FALSE(r.consistent);
  EXPECT_TRUE(is_negative_cycle(stn, r.witness));
  EXPECT_EQ(r.witness.size(), 3u);
}

TEST(Stn, SelfLoop) {
  Stn stn;
  const VarId a = stn.add_variable("a");
  stn.add_constraint(a, a, 0);
  EXPECT_TRUE(stn.check().consistent);
  const AddResult r = stn.add_and_check(a, a, -1);
  EXPECT_FALSE(r.consistent);
  EXPECT_EQ(r.witness, r.ids);
  EXPECT_TRUE(is_negative_cycle(stn, r.witness));
}

TEST(Stn, IncrementalRejectsAndRollsBack) {
  Stn stn;
  const VarId a = stn.add_variable("a");
  const VarId b = stn.add_variable("b");
  ASSERT_TRUE(stn.add_and_check(kOrigin, a, 10).consistent);  // a <= 10
  ASSERT_TRUE(stn.add_and_check(a, b, 5).consistent);         // b - a <= 5
  const AddResult bad = stn.add_and_check(b, kOrigin, -20);   // b >= 20: impossible
  EXPECT_FALSE(bad.consistent);
  ASSERT_EQ(bad.ids.size(), 1u);
  EXPECT_FALSE(stn.is_active(bad.ids[0]));
  EXPECT_TRUE(is_negative_cycle(stn, bad.witness));
  EXPECT_EQ(stn.num_constraints(), 2u);
  // The network is unchanged and still consistent.
  const StnResult r = stn.solve();
  ASSERT_TRUE(r.consistent);
  EXPECT_EQ(r.latest[b], 15);
  ASSERT_TRUE(stn.add_and_check(b, kOrigin, -12).consistent);  // b >= 12
  EXPECT_EQ(stn.solve().earliest[a], 7);
}

TEST(Stn, BatchIsAllOrNothing) {
  Stn stn;
  const VarId a = stn.add_variable("a");
  std::vector<ConstraintSpec> batch = {{kOrigin, a, 10, Owner::platform("P2", 1), "a <= 10"},
                                       {a, kOrigin, -11, Owner::platform("P2", 1), "a >= 11"}};
  const AddResult r = stn.add_and_check(batch);
  EXPECT_FALSE(r.consistent);
  EXPECT_EQ(stn.num_constraints(), 0u);
  EXPECT_TRUE(is_negative_cycle(stn, r.witness));
  batch[1].weight = -9;
  EXPECT_TRUE(stn.add_and_check(batch).consistent);
  EXPECT_EQ(stn.num_constraints(), 2u);
}

TEST(Stn, RemoveByOwnerAndLazyRecheck) {
  Stn stn;
  const VarId a = stn.add_variable("a");
  stn.add_constraint(kOrigin, a, 10, Owner::tst(1));
  stn.add_constraint(a, kOrigin, -20, Owner::platform("P1", 1));  // plain add: inconsistent
  stn.add_constraint(a, kOrigin, -30, Owner::platform("P1", 1));
  EXPECT_FALSE(stn.is_consistent());
  EXPECT_FALSE(stn.add_and_check(a, kOrigin, -1).consistent);  // already inconsistent
  EXPECT_EQ(stn.remove_owner(Owner::platform("P1", 1)), 2u);
  EXPECT_TRUE(stn.is_consistent());
  EXPECT_EQ(stn.remove_if([](const Constraint& c) { return c.owner.kind == Owner::Kind::kTst; }),
            1u);
  EXPECT_EQ(stn.num_constraints(), 0u);
  EXPECT_EQ(stn.active_constraints().size(), 0u);
}

TEST(Stn, DescribeConstraint) {
  Stn stn;
  const VarId a = stn.add_variable("N2.ts");
  const VarId b = stn.add_variable("N2.te");
  const ConstraintId c = stn.add_constraint(a, b, 1'800 * kS, Owner::platform("P1", 2), "scan");
  EXPECT_EQ(stn.describe_constraint(c), "N2.te - N2.ts <= 30min  [platform P1 node 2: scan]");
  const ConstraintId d = stn.add_constraint(a, kOrigin, -10 * kS, Owner::op("OP1"));
  EXPECT_EQ(stn.describe_constraint(d), "N2.ts >= 10s  [operator OP1]");
}

}  // namespace
}  // namespace tstsim::tst
