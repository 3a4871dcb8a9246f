// Soundness regressions of the delegation protocol (issue 16): small instances where the agents
// once answered "allocated" with an allocation that breaks a constraint in force, each checked
// against the independent brute force of tests/delegation/test_scenarios.h.
#include <gtest/gtest.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "delegation/allocator.h"
#include "des/random.h"
#include "tests/delegation/test_scenarios.h"

namespace tstsim::delegation {
namespace {

using testing::Scenario;

constexpr std::int64_t kS = 1'000'000'000;

AllocationConfig config(Strategy s, Backtracking b, std::uint64_t seed = 3) {
  return testing::test_config(s, b, seed);
}

TeamMember platform(const std::string& name) {
  TeamMember m;
  m.model.name = name;
  m.model.operator_name = "OP1";
  m.model.capabilities = {"fly", "carry-box"};
  m.model.start_place = "S";
  m.start.place = "S";
  m.start.airborne = true;
  m.operator_name = "OP1";
  return m;
}

// A deliver-box action that stays at `place`; its duration per platform comes from the table.
tst::NodeId action_at(tst::Tst& t, tst::NodeId parent, const std::string& place) {
  const tst::NodeId id = t.add_action(parent, "deliver-box");
  t.set_param(id, "from", tst::Param::of_text(place));
  t.set_param(id, "to", tst::Param::of_text(place));
  return id;
}

// Zero travel between every pair of `places` for every platform.
void zero_travel(Scenario& sc, const std::vector<std::string>& places) {
  for (const auto& a : places)
    for (const auto& b : places) sc.cost.set_travel("*", a, b, 0);
}

OperatorScriptStep deadline_step(std::int64_t ns) {
  OperatorScriptStep s;
  s.kind = OperatorScriptStep::Kind::kAddDeadline;
  s.deadline_ns = ns;
  return s;
}
OperatorScriptStep constraint_step(const tst::TemporalConstraint& c, const std::string& text) {
  OperatorScriptStep s;
  s.kind = OperatorScriptStep::Kind::kAddConstraint;
  s.constraint = c;
  s.text = text;
  return s;
}
OperatorScriptStep step(OperatorScriptStep::Kind k) {
  OperatorScriptStep s;
  s.kind = k;
  return s;
}

// The answer is valid for `final_sc` (the TST with the operator's constraints as tree
// constraints) under `deadline`: consistent by the oracle, the reported makespan and times are
// the earliest ones.
void expect_valid(const Scenario& final_sc, const AllocationResult& r,
                  std::optional<std::int64_t> deadline) {
  // The independent verifier: every constraint in force holds, the reported times are the
  // earliest ones and the makespan is max(completions, te(root)).
  testing::InForce f;
  f.deadline_ns = deadline;
  const verify::Verdict v = testing::verify_answer(final_sc, r, f);
  ASSERT_TRUE(v.ok()) << "the answer breaks a constraint in force: " << v.text;
}

// Counterexample 1 of issue 16. A concurrent root over a, b, d on P1, P2 (zero travel); the
// first proposal is P1[a], P2[b, d] (70 s). The operator adds a 60 s deadline and a.te <= b.ts,
// then rejects (under the paper's bid; the default bid's first proposal is P1[a, d], P2[b],
// 55 s, and the same script must end the same way). The in-place post of the new constraint used to
// wait in the poster's pending posts and be dropped when the first repair check failed: the agents
// then answered "allocated, 55 s" with b at [0, 50] and a at [0, 30].
struct LostConstraintCase {
  Scenario sc;
  tst::NodeId a = tst::kNoNode, b = tst::kNoNode, d = tst::kNoNode;
  tst::TemporalConstraint prec;
};

LostConstraintCase lost_constraint_case() {
  LostConstraintCase c;
  c.sc.team = {platform("P1"), platform("P2")};
  zero_travel(c.sc, {"S", "A", "B", "D"});
  c.sc.cost.set_duration("P1", "deliver-box@A>A", 30);
  c.sc.cost.set_duration("P2", "deliver-box@A>A", 200);
  c.sc.cost.set_duration("P1", "deliver-box@B>B", 200);
  c.sc.cost.set_duration("P2", "deliver-box@B>B", 50);
  c.sc.cost.set_duration("P1", "deliver-box@D>D", 25);
  c.sc.cost.set_duration("P2", "deliver-box@D>D", 20);
  c.sc.tst.add_root(tst::NodeKind::kConcurrent);
  c.a = action_at(c.sc.tst, c.sc.tst.root(), "A");
  c.b = action_at(c.sc.tst, c.sc.tst.root(), "B");
  c.d = action_at(c.sc.tst, c.sc.tst.root(), "D");
  c.prec = tst::TemporalConstraint::precedence(tst::TimeRef::te(c.a), tst::TimeRef::ts(c.b));
  return c;
}

std::vector<OperatorSpec> add_and_reject(const LostConstraintCase& c, std::int64_t deadline) {
  OperatorSpec op{"OP1", {}};
  op.script = {deadline_step(deadline), constraint_step(c.prec, "a.te <= b.ts"),
               step(OperatorScriptStep::Kind::kReject), step(OperatorScriptStep::Kind::kApprove)};
  return {op};
}

// Calls f(cfg, strategy, bid) under every bid rule, strategy and backtracking mode (traced).
template <typename F>
void for_every_config(const F& f) {
  for (BidRule bid : {BidRule::kMarginal, BidRule::kOrdered})
    for (Strategy s : {Strategy::kAuction, Strategy::kRandom, Strategy::kExhaustive})
      for (Backtracking b : {Backtracking::kBackjump, Backtracking::kChronological}) {
        SCOPED_TRACE(std::string(to_string(bid)) + "/" + std::string(to_string(s)) + "/" +
                     std::string(to_string(b)));
        AllocationConfig cfg = config(s, b);
        cfg.bid = bid;
        f(cfg, s, bid);
      }
}

TEST(SoundnessTest, OperatorConstraintAddedDuringInPlaceRepairIsNeverLost) {
  const LostConstraintCase c = lost_constraint_case();
  Scenario final_sc = c.sc;
  final_sc.tst.add_tree_constraint(c.prec);
  ASSERT_FALSE(testing::brute_force(final_sc, 60 * kS).feasible);
  // The counterexample's first proposal is the paper's bid's (kMarginal); the default bid
  // (kOrdered, trial-priced) proposes P1[a, d], P2[b] (55 s) first, and its repair must not
  // lose the constraint either.
  for_every_config([&](const AllocationConfig& cfg, Strategy s, BidRule bid) {
    const AllocationResult r =
        allocate_mission(c.sc.tst, c.sc.team, add_and_reject(c, 60 * kS), c.sc.cost, cfg);
    ASSERT_GE(r.proposals.size(), 2u);
    if (s == Strategy::kAuction) {
      EXPECT_EQ(r.proposals[0].makespan_ns, (bid == BidRule::kMarginal ? 70 : 55) * kS);
    }
    EXPECT_EQ(r.status, AllocationStatus::kNoAllocation)
        << "makespan " << r.makespan_ns / kS << " s";
  });
}

// The same repair with a looser deadline has an answer: the new constraint holds in it, and
// exhaustive finds brute force's optimum (80 s).
TEST(SoundnessTest, OperatorConstraintAddedDuringInPlaceRepairHoldsInTheAnswer) {
  const LostConstraintCase c = lost_constraint_case();
  Scenario final_sc = c.sc;
  final_sc.tst.add_tree_constraint(c.prec);
  const testing::BruteForce bf = testing::brute_force(final_sc, 90 * kS);
  ASSERT_TRUE(bf.feasible);
  EXPECT_EQ(bf.best, 80 * kS);
  for_every_config([&](const AllocationConfig& cfg, Strategy s, BidRule /*bid*/) {
    const AllocationResult r =
        allocate_mission(c.sc.tst, c.sc.team, add_and_reject(c, 90 * kS), c.sc.cost, cfg);
    ASSERT_EQ(r.status, AllocationStatus::kAllocated);
    expect_valid(final_sc, r, 90 * kS);
    if (s == Strategy::kExhaustive) {
      EXPECT_EQ(r.makespan_ns, bf.best);
    }
  });
}

// Counterexample 2 of issue 16: the root must end at 200 s or later (a tree constraint), its only
// action takes 10 s. The makespan is te(root) = 200 s, and a 100 s operator deadline (te(root) <=
// D) leaves no allocation; the agents used to answer "allocated, 10 s".
struct LateRootCase {
  Scenario sc;
  tst::NodeId x = tst::kNoNode;
};

LateRootCase late_root_case() {
  LateRootCase c;
  c.sc.team = {platform("P1")};
  zero_travel(c.sc, {"S", "X"});
  c.sc.cost.set_duration("*", "deliver-box@X>X", 10);
  c.sc.tst.add_root(tst::NodeKind::kSequence);
  c.x = action_at(c.sc.tst, c.sc.tst.root(), "X");
  tst::TemporalConstraint late;
  late.plus = tst::TimeRef::te(c.sc.tst.root());
  late.minus = tst::TimeRef::origin();
  late.rel = tst::Relation::kGreaterEq;
  late.bound_ns = 200 * kS;
  c.sc.tst.add_tree_constraint(late);
  return c;
}

TEST(SoundnessTest, MakespanIsTheLatestOfCompletionsAndRootEnd) {
  const LateRootCase c = late_root_case();
  const testing::BruteForce bf = testing::brute_force(c.sc);
  ASSERT_TRUE(bf.feasible);
  EXPECT_EQ(bf.best, 200 * kS);
  for (Strategy s : {Strategy::kAuction, Strategy::kExhaustive}) {
    SCOPED_TRACE(std::string(to_string(s)));
    const AllocationResult r = allocate_mission(c.sc.tst, c.sc.team, testing::one_operator(),
                                                c.sc.cost, config(s, Backtracking::kBackjump));
    ASSERT_EQ(r.status, AllocationStatus::kAllocated);
    EXPECT_EQ(r.makespan_ns, 200 * kS);
    EXPECT_EQ(r.platform_completion_ns.at("P1"), 10 * kS);
    expect_valid(c.sc, r, std::nullopt);
  }
}

TEST(SoundnessTest, OperatorDeadlineBoundsTheRootEnd) {
  const LateRootCase c = late_root_case();
  ASSERT_FALSE(testing::brute_force(c.sc, 100 * kS).feasible);
  OperatorSpec op{"OP1", {}};
  op.script = {deadline_step(100 * kS), step(OperatorScriptStep::Kind::kReject),
               step(OperatorScriptStep::Kind::kApprove)};
  for (Strategy s : {Strategy::kAuction, Strategy::kRandom, Strategy::kExhaustive})
    for (Backtracking b : {Backtracking::kBackjump, Backtracking::kChronological}) {
      SCOPED_TRACE(std::string(to_string(s)) + "/" + std::string(to_string(b)));
      const AllocationResult r =
          allocate_mission(c.sc.tst, c.sc.team, {op}, c.sc.cost, config(s, b));
      EXPECT_EQ(r.status, AllocationStatus::kNoAllocation)
          << "makespan " << r.makespan_ns / kS << " s";
    }
}

// Where the search proved "no allocation": a lone action that cannot meet its own deadline on
// any platform. Search Upwards reaches the root (level N0); chronological backtracking ends
// when the action, the first decision, is exhausted (level: the action).
TEST(FailureTest, NoAllocationNamesTheFailedNodeAndTheLevelOfTheProof) {
  Scenario sc;
  sc.team = {platform("P1"), platform("P2")};
  zero_travel(sc, {"S", "X", "Y"});
  sc.cost.set_duration("*", "deliver-box@X>X", 10);
  sc.cost.set_duration("*", "deliver-box@Y>Y", 50);
  sc.tst.add_root(tst::NodeKind::kSequence);
  const tst::NodeId x = action_at(sc.tst, sc.tst.root(), "X");
  const tst::NodeId y = action_at(sc.tst, sc.tst.root(), "Y");
  sc.tst.set_time_bounds(y, tst::TimePoint::kEnd, {std::nullopt, 40 * kS});
  ASSERT_FALSE(testing::brute_force(sc).feasible);
  for (Backtracking b : {Backtracking::kBackjump, Backtracking::kChronological}) {
    SCOPED_TRACE(std::string(to_string(b)));
    const AllocationResult r = allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.cost,
                                                config(Strategy::kAuction, b));
    ASSERT_EQ(r.status, AllocationStatus::kNoAllocation);
    EXPECT_EQ(r.failed_node, y);
    EXPECT_EQ(r.failure_level, b == Backtracking::kBackjump ? sc.tst.root() : x);
    const auto j = to_json(r, sc.tst);
    EXPECT_EQ(j.at("failed_node"), sc.tst.node(y).name);
    EXPECT_EQ(j.at("failure_level"), sc.tst.node(r.failure_level).name);
  }
  // An answer names none.
  Scenario easy = sc;
  easy.tst.set_time_bounds(y, tst::TimePoint::kEnd, {});
  const AllocationResult ok =
      allocate_mission(easy.tst, easy.team, testing::one_operator(), easy.cost,
                       config(Strategy::kAuction, Backtracking::kBackjump));
  ASSERT_EQ(ok.status, AllocationStatus::kAllocated);
  EXPECT_EQ(ok.failed_node, tst::kNoNode);
  EXPECT_TRUE(to_json(ok, easy.tst).at("failed_node").is_null());
}

// The search limit travels in the token (no agent reads the runtime's counters): the run stops
// after max_checks checks with search_limit, exhaustive keeping the best answer found so far.
TEST(SearchLimitTest, TheLimitIsCountedByTheTokenAndStopsTheSearch) {
  int limited = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scenario sc = testing::random_scenario(seed);
    for (Strategy s : {Strategy::kAuction, Strategy::kExhaustive}) {
      AllocationConfig cfg = config(s, Backtracking::kBackjump, seed);
      const AllocationResult free_run =
          allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.cost, cfg);
      cfg.max_checks = 6;
      const AllocationResult r =
          allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.cost, cfg);
      // (plus the re-check of the proposal that opens each in-place repair, which the limit
      // does not gate)
      EXPECT_LE(r.consistency_checks, 6u + r.proposals.size());
      if (free_run.consistency_checks <= 6) {
        EXPECT_EQ(r.status, free_run.status);
        continue;
      }
      ++limited;
      EXPECT_EQ(r.status, AllocationStatus::kSearchLimit);
      if (!r.allocation.empty()) {  // exhaustive: the best so far, valid
        const verify::Verdict v = testing::verify_answer(sc, r);
        ASSERT_TRUE(v.ok()) << v.text;
      }
    }
  }
  EXPECT_GT(limited, 10);
}

// A script that borrows from its own operator gets a refusal (issue 18), not an abort.
TEST(OperatorScriptTest, BorrowingFromItselfIsRefused) {
  const LateRootCase c = late_root_case();
  OperatorSpec op{"OP1", {}};
  OperatorScriptStep borrow = step(OperatorScriptStep::Kind::kBorrow);
  borrow.platform = "P1";
  borrow.from = "OP1";
  op.script = {borrow, step(OperatorScriptStep::Kind::kReject),
               step(OperatorScriptStep::Kind::kApprove)};
  const AllocationResult r = allocate_mission(c.sc.tst, c.sc.team, {op}, c.sc.cost,
                                              config(Strategy::kAuction, Backtracking::kBackjump));
  ASSERT_EQ(r.status, AllocationStatus::kAllocated);
  ASSERT_GE(r.proposals.size(), 1u);
  EXPECT_NE(r.proposals[0].reason.find("cannot borrow P1 from itself"), std::string::npos)
      << r.proposals[0].reason;
}

}  // namespace
}  // namespace tstsim::delegation
