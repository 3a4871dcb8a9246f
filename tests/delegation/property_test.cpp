// Property tests of the distributed allocator against the exhaustive search (verify::brute_force)
// on rich random instances (tests/delegation/test_scenarios.h, rich_scenario): up to 10 actions
// and 4 platforms, several action types and capabilities, nested sequence/concurrent nodes,
// synchronization and precedence between branches, TST and operator deadlines, operator
// constraints added before a reject (in-place repair). Every instance: the verdict of every
// strategy equals brute force's (every "no allocation" is confirmed by it), exhaustive finds the
// optimum, the others no better than it, and every answer passes the independent verifier.
//
// One test per family, so that what each family shows stays apart: metric travel (the
// documented assumptions of completeness hold), non-metric tables (the brute force uses its own
// metric closure: travel is the shortest route through known places), load-dependent travel
// (a state-dependent cost model), and operator repairs on metric instances.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "delegation/allocator.h"
#include "delegation/guarantee.h"
#include "delegation/verify/verifier.h"
#include "des/random.h"
#include "tests/delegation/test_scenarios.h"
#include "tests/test_scale.h"

namespace tstsim::delegation {
namespace {

using testing::Family;
using testing::InForce;
using testing::Scenario;

// Brute force appends tried per instance before it is left out, and consistency checks per
// allocator run before it stops (both counted and printed, never silent).
constexpr std::uint64_t kMaxBruteForceSteps = 50'000;
constexpr std::uint64_t kMaxChecks = 60'000;

struct Tally {
  int instances = 0;          // compared with brute force
  int feasible = 0;           // brute force found an allocation
  int confirmed = 0;          // "no allocation" answers confirmed by brute force (runs)
  int no_allocation = 0;      // instances brute force proved infeasible
  int skipped = 0;            // left out: brute force over its step bound
  int capped = 0;             // allocator runs stopped at kMaxChecks (verdict not compared)
  int runs = 0;               // allocator runs
  int verified = 0;           // answers passed by the verifier
  int sound_only = 0;         // instances the guarantee analysis calls sound only (not complete)
  int sound_only_misses = 0;  // of those, runs where the search missed what brute force found
  std::vector<std::string> disagreements;

  void print(const char* name) const {
    std::printf(
        "property %s: %d instances compared with brute force (%d feasible, %d without "
        "allocation), %d allocator runs, %d answers verified, %d \"no allocation\" answers "
        "confirmed by brute force, %d instances over the brute-force bound, %d runs stopped at "
        "the check bound, %d instances sound only by the guarantee analysis (%d runs there missed "
        "the optimum or an allocation), %zu disagreements\n",
        name, instances, feasible, no_allocation, runs, verified, confirmed, skipped, capped,
        sound_only, sound_only_misses, disagreements.size());
    for (const auto& d : disagreements) std::printf("  %s\n", d.c_str());
  }
};

AllocationConfig config(Strategy s, Backtracking b, std::uint64_t seed) {
  AllocationConfig c = testing::test_config(s, b, seed);
  c.max_checks = kMaxChecks;
  return c;
}

std::string seconds(std::int64_t ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", static_cast<double>(ns) * 1e-9);
  return buf;
}

// Runs three strategies on one instance and compares each with the brute force's answer.
void check_instance(const std::string& label, const Scenario& sc, const InForce& in_force,
                    const std::vector<OperatorSpec>& ops, std::uint64_t seed, Tally& t) {
  const testing::BruteForce bf = testing::brute_force(sc, in_force, kMaxBruteForceSteps);
  if (bf.budget_hit) {
    ++t.skipped;
    return;
  }
  ++t.instances;
  (bf.feasible ? t.feasible : t.no_allocation) += 1;
  // Where the guarantee analysis says the search is sound only, completeness is not claimed:
  // answers must still verify, and allocations found must not beat the optimum, but a missed
  // allocation or optimum is counted instead of being a disagreement.
  const bool complete =
      analyze_guarantee(sc.tst, sc.team, sc.model()).level == Guarantee::Level::kComplete;
  if (!complete) ++t.sound_only;
  const struct {
    Strategy s;
    Backtracking b;
  } runs[] = {{Strategy::kAuction, Backtracking::kBackjump},
              {Strategy::kRandom, Backtracking::kChronological},
              {Strategy::kExhaustive, Backtracking::kBackjump}};
  for (const auto& run : runs) {
    const std::string what =
        label + " " + std::string(to_string(run.s)) + "/" + std::string(to_string(run.b)) + ": ";
    const AllocationResult r =
        allocate_mission(sc.tst, sc.team, ops, sc.model(), config(run.s, run.b, seed));
    ++t.runs;
    const bool allocated = r.status == AllocationStatus::kAllocated;
    if (!r.schedule.empty()) {  // also the best found when stopped at the check bound
      const verify::Verdict v = testing::verify_answer(sc, r, in_force);
      if (v.ok())
        ++t.verified;
      else
        t.disagreements.push_back(what + "verifier: " + v.text);
    }
    if (r.status == AllocationStatus::kSearchLimit) {
      ++t.capped;
      continue;
    }
    if (!complete && !allocated && bf.feasible) {
      ++t.sound_only_misses;
      continue;
    }
    if (allocated != bf.feasible) {
      t.disagreements.push_back(
          what + (allocated ? "allocated (makespan " + seconds(r.makespan_ns) +
                                  " s), brute force: no allocation"
                            : "no allocation, brute force: " + seconds(bf.best) + " s"));
      continue;
    }
    if (!allocated) {
      ++t.confirmed;
      continue;
    }
    if (!complete && run.s == Strategy::kExhaustive && r.makespan_ns > bf.best) {
      ++t.sound_only_misses;
      continue;
    }
    if (run.s == Strategy::kExhaustive ? r.makespan_ns != bf.best : r.makespan_ns < bf.best)
      t.disagreements.push_back(what + "makespan " + seconds(r.makespan_ns) +
                                " s, brute-force optimum " + seconds(bf.best) + " s");
  }
}

// Instances of a family, each on its own seed; TSTSIM_TEST_SEED runs one. `count` is the number
// of seeds run (tests pass a scaled_count of their full count).
Tally run_family(Family family, std::uint64_t first, std::uint64_t count) {
  Tally t;
  const char* only = std::getenv("TSTSIM_TEST_SEED");
  for (std::uint64_t seed = first; seed < first + count; ++seed) {
    if (only && std::to_string(seed) != only) continue;
    const Scenario sc = testing::rich_scenario(seed, family);
    check_instance(std::string(testing::to_string(family)) + " seed " + std::to_string(seed), sc,
                   {}, testing::one_operator(), seed, t);
  }
  return t;
}

TEST(PropertyTest, MetricTravelAgreesWithBruteForce) {
  constexpr std::uint64_t kFull = 450;
  const std::uint64_t n = test::scaled_count(kFull);
  const Tally t = run_family(Family::kMetric, 1, n);
  t.print("metric");
  EXPECT_TRUE(t.disagreements.empty());
  EXPECT_GT(t.instances, test::scaled_threshold(380, n, kFull));
  EXPECT_GT(t.feasible, test::scaled_threshold(150, n, kFull));
  EXPECT_GT(t.no_allocation, test::scaled_threshold(100, n, kFull));
}

// Until travel is closed under shortest routes in the cost model (issue 16, counterexample 3),
// the agents see the raw table and the brute force its closure: expected to disagree.
TEST(PropertyTest, NonMetricTravelAgreesWithBruteForceOnTheMetricClosure) {
  constexpr std::uint64_t kFull = 250;
  const std::uint64_t n = test::scaled_count(kFull);
  const Tally t = run_family(Family::kNonMetric, 1001, n);
  t.print("non-metric");
  EXPECT_TRUE(t.disagreements.empty());
  EXPECT_GT(t.instances, test::scaled_threshold(190, n, kFull));
}

// A platform carrying a box flies slower: inserting a node changes a later leg, so the search's
// pruning may lose allocations. The guarantee analysis (delegation/guarantee.h) must say so on
// every instance where that happens: a miss on an instance it calls complete is a disagreement.
TEST(PropertyTest, LoadDependentTravelAgreesWithBruteForce) {
  constexpr std::uint64_t kFull = 250;
  const std::uint64_t n = test::scaled_count(kFull);
  const Tally t = run_family(Family::kLoaded, 2001, n);
  t.print("loaded");
  EXPECT_TRUE(t.disagreements.empty());
  EXPECT_GT(t.instances, test::scaled_threshold(180, n, kFull));
  EXPECT_GT(t.sound_only, 0);  // the family does exercise non-monotone instances
}

// The operator adds a deadline around the free optimum and a constraint between two actions
// (a precedence or a synchronization), then rejects: the allocation is repaired in place. The
// verdict and optimum are brute force's on the problem with both in force.
TEST(PropertyTest, OperatorRepairAgreesWithBruteForce) {
  Tally t;
  int free_infeasible = 0;
  const char* only = std::getenv("TSTSIM_TEST_SEED");
  constexpr std::uint64_t kFull = 300;
  const std::uint64_t n = test::scaled_count(kFull);
  for (std::uint64_t seed = 3001; seed < 3001 + n; ++seed) {
    if (only && std::to_string(seed) != only) continue;
    const Scenario sc = testing::rich_scenario(seed, Family::kMetric, 8, 4, seed % 2 == 0);
    std::vector<tst::NodeId> prims;
    for (auto id : sc.tst.preorder())
      if (sc.tst.node(id).kind == tst::NodeKind::kAction) prims.push_back(id);
    const testing::BruteForce free_bf = testing::brute_force(sc, InForce{}, kMaxBruteForceSteps);
    if (free_bf.budget_hit) {
      ++t.skipped;
      continue;
    }
    if (!free_bf.feasible || prims.size() < 2) {
      ++free_infeasible;
      continue;
    }
    des::RandomStream rng = des::RandomStream::derive(seed, "operator");
    const auto pick = [&] {
      return prims[rng.uniform_int(0, static_cast<std::int64_t>(prims.size()) - 1)];
    };
    const tst::NodeId a = pick();
    tst::NodeId b = a;
    while (b == a) b = pick();
    OperatorSpec op{"OP1", {}};
    InForce in_force;
    if (rng.bernoulli(0.7)) {
      // Deadlines around the optimum: some feasible, some not.
      const std::int64_t d =
          free_bf.best + (rng.uniform_int(0, 4) - 2) * (free_bf.best / 10 + 1'000'000'000);
      OperatorScriptStep dl;
      dl.kind = OperatorScriptStep::Kind::kAddDeadline;
      dl.deadline_ns = d;
      op.script.push_back(dl);
      in_force.deadline_ns = d;
    }
    const int kind = static_cast<int>(rng.uniform_int(0, 2));
    const tst::TemporalConstraint c =
        kind == 0   ? tst::TemporalConstraint::precedence(tst::TimeRef::te(a), tst::TimeRef::ts(b))
        : kind == 1 ? tst::TemporalConstraint::same_time(tst::TimeRef::ts(a), tst::TimeRef::ts(b))
                    : tst::TemporalConstraint::same_time(tst::TimeRef::te(a), tst::TimeRef::te(b));
    OperatorScriptStep add;
    add.kind = OperatorScriptStep::Kind::kAddConstraint;
    add.constraint = c;
    add.text = sc.tst.format_constraint(c);
    op.script.push_back(add);
    in_force.added.push_back(c);
    OperatorScriptStep reject, approve;
    reject.kind = OperatorScriptStep::Kind::kReject;
    approve.kind = OperatorScriptStep::Kind::kApprove;
    op.script.push_back(reject);
    op.script.push_back(approve);
    check_instance("repair seed " + std::to_string(seed) + " (" + add.text +
                       (in_force.deadline_ns ? ", deadline " + seconds(*in_force.deadline_ns) + " s"
                                             : std::string()) +
                       ")",
                   sc, in_force, {op}, seed, t);
  }
  t.print("operator repair");
  std::printf("  (%d instances without a first allocation left out)\n", free_infeasible);
  EXPECT_TRUE(t.disagreements.empty());
  EXPECT_GT(t.instances, test::scaled_threshold(160, n, kFull));
  EXPECT_GT(t.no_allocation, test::scaled_threshold(40, n, kFull));
}

// The three counterexamples of issue 16, each checked the same way: every strategy and
// backtracking mode, the verdict against brute force, every answer through the verifier.
struct Counterexample {
  Scenario sc;
  InForce in_force;
  std::vector<OperatorSpec> ops = testing::one_operator();
};

std::vector<std::string> check_counterexample(const Counterexample& c) {
  std::vector<std::string> out;
  const testing::BruteForce bf = testing::brute_force(c.sc, c.in_force);
  for (Strategy s : {Strategy::kAuction, Strategy::kRandom, Strategy::kExhaustive})
    for (Backtracking b : {Backtracking::kBackjump, Backtracking::kChronological}) {
      const std::string what = std::string(to_string(s)) + "/" + std::string(to_string(b)) + ": ";
      AllocationConfig cfg = config(s, b, 1);
      cfg.max_checks = 0;
      const AllocationResult r = allocate_mission(c.sc.tst, c.sc.team, c.ops, c.sc.model(), cfg);
      const bool allocated = r.status == AllocationStatus::kAllocated;
      if (allocated) {
        const verify::Verdict v = testing::verify_answer(c.sc, r, c.in_force);
        if (!v.ok()) out.push_back(what + "verifier: " + v.text);
      }
      if (allocated != bf.feasible)
        out.push_back(what + (allocated
                                  ? "allocated, makespan " + seconds(r.makespan_ns) +
                                        " s; brute force: no allocation"
                                  : "no allocation; brute force: " + seconds(bf.best) + " s"));
      else if (allocated && s == Strategy::kExhaustive && r.makespan_ns != bf.best)
        out.push_back(what + "makespan " + seconds(r.makespan_ns) + " s; optimum " +
                      seconds(bf.best) + " s");
    }
  for (const auto& d : out) std::printf("  %s\n", d.c_str());
  return out;
}

TeamMember member(const std::string& name, const std::string& start) {
  TeamMember m;
  m.model.name = name;
  m.model.operator_name = "OP1";
  m.model.capabilities = {"fly", "carry-box"};
  m.model.start_place = start;
  m.start.place = start;
  m.start.airborne = true;
  m.operator_name = "OP1";
  return m;
}

tst::NodeId deliver(tst::Tst& t, const std::string& from, const std::string& to) {
  const tst::NodeId id = t.add_action(t.root(), "deliver-box");
  t.set_param(id, "from", tst::Param::of_text(from));
  t.set_param(id, "to", tst::Param::of_text(to));
  return id;
}

// 1. An operator constraint added during an in-place repair must not be lost: zero travel,
// a (P1 30 s, P2 200 s), b (P1 200 s, P2 50 s), d (P1 25 s, P2 20 s); the first proposal is
// P1 [a], P2 [b, d] (70 s); the operator adds a 60 s deadline and a.te <= b.ts and rejects. No
// allocation satisfies both.
TEST(CounterexampleTest, OperatorConstraintAddedDuringRepairIsKept) {
  Counterexample c;
  c.sc.team = {member("P1", "D"), member("P2", "D")};
  c.sc.tst.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId a = deliver(c.sc.tst, "D", "A");
  const tst::NodeId b = deliver(c.sc.tst, "D", "B");
  (void)deliver(c.sc.tst, "D", "C");
  for (const char* x : {"D", "A", "B", "C"})
    for (const char* y : {"D", "A", "B", "C"}) c.sc.cost.set_travel("*", x, y, 0);
  c.sc.cost.set_duration("P1", "deliver-box@D>A", 30);
  c.sc.cost.set_duration("P2", "deliver-box@D>A", 200);
  c.sc.cost.set_duration("P1", "deliver-box@D>B", 200);
  c.sc.cost.set_duration("P2", "deliver-box@D>B", 50);
  c.sc.cost.set_duration("P1", "deliver-box@D>C", 25);
  c.sc.cost.set_duration("P2", "deliver-box@D>C", 20);
  const auto prec = tst::TemporalConstraint::precedence(tst::TimeRef::te(a), tst::TimeRef::ts(b));
  c.in_force.deadline_ns = 60'000'000'000;
  c.in_force.added = {prec};
  OperatorSpec op{"OP1", {}};
  OperatorScriptStep dl, add, reject, approve;
  dl.kind = OperatorScriptStep::Kind::kAddDeadline;
  dl.deadline_ns = *c.in_force.deadline_ns;
  add.kind = OperatorScriptStep::Kind::kAddConstraint;
  add.constraint = prec;
  add.text = "N1.te <= N2.ts";
  reject.kind = OperatorScriptStep::Kind::kReject;
  approve.kind = OperatorScriptStep::Kind::kApprove;
  op.script = {dl, add, reject, approve};
  c.ops = {op};
  ASSERT_FALSE(testing::brute_force(c.sc, c.in_force).feasible);
  EXPECT_TRUE(check_counterexample(c).empty());
}

// 2. The deadline bounds te(root) too: a tree constraint forces the root to end at 200 s or
// later, one 10 s action, a 100 s operator deadline: no allocation exists.
TEST(CounterexampleTest, DeadlineBoundsTheRootsEnd) {
  Counterexample c;
  c.sc.team = {member("P1", "D")};
  c.sc.tst.add_root(tst::NodeKind::kConcurrent);
  (void)deliver(c.sc.tst, "D", "D");
  (void)c.sc.tst.add_tree_constraint(
      c.sc.tst.parse_constraint("N0.te >= 200s", tst::kNoNode, "test"));
  c.sc.cost.set_duration("*", "deliver-box@D>D", 10);
  c.in_force.deadline_ns = 100'000'000'000;
  OperatorSpec op{"OP1", {}};
  OperatorScriptStep dl, reject, approve;
  dl.kind = OperatorScriptStep::Kind::kAddDeadline;
  dl.deadline_ns = *c.in_force.deadline_ns;
  reject.kind = OperatorScriptStep::Kind::kReject;
  approve.kind = OperatorScriptStep::Kind::kApprove;
  op.script = {dl, reject, approve};
  c.ops = {op};
  ASSERT_FALSE(testing::brute_force(c.sc, c.in_force).feasible);
  EXPECT_TRUE(check_counterexample(c).empty());
}

// 3. Travel that breaks the triangle inequality: B->C is 1000 s but B->D->C is 3 s. P1 at B
// must do x at B, y at C and z at D within 30 s. The brute force reads its own metric closure
// of the table (travel = the shortest route through known places).
TEST(CounterexampleTest, NonMetricTravelIsTheShortestRoute) {
  Counterexample c;
  c.sc.team = {member("P1", "B")};
  c.sc.tst.add_root(tst::NodeKind::kConcurrent);
  (void)deliver(c.sc.tst, "B", "B");
  (void)deliver(c.sc.tst, "C", "C");
  (void)deliver(c.sc.tst, "D", "D");
  const std::vector<std::string> places = {"B", "C", "D"};
  std::vector<std::vector<double>> raw = {{0, 1000, 1}, {1000, 0, 2}, {1, 2, 0}};
  const auto closed = testing::metric_closure(raw);
  vehicles::TableCostModel shortest;
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j) {
      c.sc.cost.set_travel("*", places[i], places[j], raw[i][j]);
      shortest.set_travel("*", places[i], places[j], closed[i][j]);
    }
  for (const auto& p : places) {
    c.sc.cost.set_duration("*", "deliver-box@" + p + ">" + p, 5);
    shortest.set_duration("*", "deliver-box@" + p + ">" + p, 5);
  }
  c.sc.brute_force_model = std::make_shared<vehicles::TableCostModel>(shortest);
  (void)c.sc.tst.add_deadline(30'000'000'000);
  const testing::BruteForce bf = testing::brute_force(c.sc, c.in_force);
  ASSERT_TRUE(bf.feasible);
  EXPECT_EQ(bf.best, 18'000'000'000);  // x 0-5, 1 s to D, z 6-11, 2 s to C, y 13-18
  EXPECT_TRUE(check_counterexample(c).empty());
}

}  // namespace
}  // namespace tstsim::delegation
