// Tests of delegation/allocator.h: soundness and completeness against an independent brute
// force, the distributed consistency check against the oracle, backjumping vs chronological
// backtracking, the operator script, determinism.
#include "delegation/allocator.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <set>

#include "delegation/protocol.h"
#include "delegation/verify/verifier.h"
#include "des/random.h"
#include "tests/delegation/check_oracle.h"
#include "tests/delegation/test_scenarios.h"
#include "tests/test_scale.h"
#include "tst/stn_oracle.h"

namespace tstsim::delegation {
namespace {

using testing::Scenario;

AllocationConfig config(Strategy s, Backtracking b, std::uint64_t seed = 7) {
  return testing::test_config(s, b, seed);
}

// OP1's script of the case study: add a deadline, borrow `platform` from OP2 (none: skip),
// reject, approve; OP2 has no script.
std::vector<OperatorSpec> deadline_borrow_reject(std::int64_t deadline_ns,
                                                 const std::string& platform) {
  OperatorSpec op1{"OP1", {}};
  OperatorScriptStep dl;
  dl.kind = OperatorScriptStep::Kind::kAddDeadline;
  dl.deadline_ns = deadline_ns;
  op1.script.push_back(dl);
  if (!platform.empty()) {
    OperatorScriptStep borrow;
    borrow.kind = OperatorScriptStep::Kind::kBorrow;
    borrow.platform = platform;
    borrow.from = "OP2";
    op1.script.push_back(borrow);
  }
  OperatorScriptStep reject;
  reject.kind = OperatorScriptStep::Kind::kReject;
  op1.script.push_back(reject);
  OperatorScriptStep approve;
  approve.kind = OperatorScriptStep::Kind::kApprove;
  op1.script.push_back(approve);
  return {op1, OperatorSpec{"OP2", {}}};
}

// The returned allocation passes the independent verifier (delegation/verify/): every node on a
// capable platform, every constraint rebuilt from the problem alone holds at the reported times,
// which are the earliest solution (tst::oracle_check), completions and makespan as rebuilt.
void expect_valid(const Scenario& sc, const AllocationResult& r, const testing::InForce& f = {}) {
  const verify::Verdict v = testing::verify_answer(sc, r, f);
  EXPECT_TRUE(v.ok()) << "verifier: " << v.text;
}
void expect_valid(const Scenario& sc, const AllocationResult& r, std::int64_t deadline_ns) {
  testing::InForce f;
  f.deadline_ns = deadline_ns;
  expect_valid(sc, r, f);
}

TEST(AllocatorTest, SmallMissionIsAllocated) {
  Scenario sc = testing::random_scenario(11, 5);
  // Make it surely feasible: drop deadlines and precedences.
  Scenario easy;
  easy.team = sc.team;
  easy.cost = sc.cost;
  easy.tst.add_root(tst::NodeKind::kSequence);
  for (int i = 0; i < 3; ++i) {
    auto id = easy.tst.add_action(easy.tst.root(), "deliver-box");
    easy.tst.set_param(id, "from", tst::Param::of_text("L0"));
    easy.tst.set_param(id, "to", tst::Param::of_text("L" + std::to_string(i + 1)));
  }
  auto r = allocate_mission(easy.tst, easy.team, testing::one_operator(), easy.cost,
                            config(Strategy::kAuction, Backtracking::kBackjump));
  ASSERT_EQ(r.status, AllocationStatus::kAllocated);
  expect_valid(easy, r);
  EXPECT_GT(r.delegation.messages + r.auction.messages + r.constraint.messages, 0u);
  ASSERT_EQ(r.proposals.size(), 1u);
  EXPECT_TRUE(r.proposals[0].approved);
}

// Soundness and completeness on random small scenarios; also the distributed check against the
// oracle on every check made, and backjumping vs chronological verdicts.
TEST(AllocatorTest, AgreesWithBruteForceOnRandomScenarios) {
  int feasible = 0, infeasible = 0, confirmed = 0;
  std::uint64_t checks_seen = 0;
  const char* only = std::getenv("TSTSIM_TEST_SEED");
  constexpr std::uint64_t kFull = 300;
  const std::uint64_t n = test::scaled_count(kFull);
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    if (only && std::to_string(seed) != only) continue;
    if (std::getenv("TSTSIM_TEST_VERBOSE"))
      std::fprintf(stderr, "seed %d\n", static_cast<int>(seed));
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scenario sc = testing::random_scenario(seed);
    const testing::BruteForce bf = testing::brute_force(sc);
    (bf.feasible ? feasible : infeasible) += 1;
    for (Strategy s : {Strategy::kAuction, Strategy::kRandom, Strategy::kExhaustive}) {
      for (Backtracking b : {Backtracking::kBackjump, Backtracking::kChronological}) {
        if (s == Strategy::kExhaustive && b == Backtracking::kChronological && seed % 3 != 0)
          continue;
        AllocationConfig cfg = config(s, b, seed);
        cfg.on_check = testing::oracle_observer(checks_seen);
        const AllocationResult r =
            allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.cost, cfg);
        SCOPED_TRACE(std::string(to_string(s)) + "/" + std::string(to_string(b)));
        if (r.status == AllocationStatus::kAllocated) expect_valid(sc, r);
        ASSERT_EQ(r.status == AllocationStatus::kAllocated, bf.feasible);
        confirmed += bf.feasible ? 0 : 1;
        if (bf.feasible) {
          if (s == Strategy::kExhaustive) {
            EXPECT_EQ(r.makespan_ns, bf.best);
          } else {
            EXPECT_GE(r.makespan_ns, bf.best);
          }
        }
      }
    }
  }
  std::printf(
      "random: %d instances (%d feasible, %d infeasible), %d \"no allocation\" answers "
      "confirmed by brute force\n",
      feasible + infeasible, feasible, infeasible, confirmed);
  EXPECT_GT(feasible, test::scaled_threshold(60, n, kFull));
  EXPECT_GT(infeasible, test::scaled_threshold(60, n, kFull));
  EXPECT_GT(checks_seen, test::scaled_threshold(std::uint64_t{1000}, n, kFull));
}

// Checks after timeline insertions: a check after additions only goes on from the labels
// (incremental); one after an insertion undone right after its own check restores the labels
// that check began with (restored); other removals restart from scratch (docs/delegation.md,
// consistency check). Counts whether each replaced timeline constraint is implied by the new
// path; the non-metric table family was meant to give non-implied ones but gives none. Every
// check, whichever way it started, must give the centralized oracle's verdict and earliest
// times on the network the platforms hold, and every answer must pass the verifier.
// TSTSIM_TEST_SEED runs one seed (both families). 600 seeds passed once (session 7).
TEST(AllocatorTest, ChecksAfterTimelineInsertionsAgreeWithTheOracle) {
  for (const testing::Family family : {testing::Family::kMetric, testing::Family::kNonMetric}) {
    SCOPED_TRACE(testing::to_string(family));
    std::uint64_t implied = 0, not_implied = 0, restored = 0, incremental = 0, checks = 0;
    const char* only = std::getenv("TSTSIM_TEST_SEED");
    const std::uint64_t n = test::scaled_count(240);
    for (std::uint64_t seed = 1; seed <= n; ++seed) {
      if (only && std::to_string(seed) != only) continue;
      SCOPED_TRACE("seed " + std::to_string(seed));
      const Scenario sc = testing::rich_scenario(seed, family, 10, 2, seed % 2 == 0);
      for (Strategy s : {Strategy::kAuction, Strategy::kExhaustive}) {
        AllocationConfig cfg = config(s, Backtracking::kBackjump, seed);
        if (s == Strategy::kExhaustive) cfg.max_checks = 3000;
        cfg.on_check = testing::oracle_observer(checks);
        const AllocationResult r =
            allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), cfg);
        if (!r.schedule.empty()) {
          const verify::Verdict v = testing::verify_answer(sc, r);
          EXPECT_TRUE(v.ok()) << "verifier: " << v.text;
        }
        implied += r.replaced_implied;
        not_implied += r.replaced_not_implied;
        restored += r.restored_checks;
        incremental += r.consistency_checks - r.full_checks - r.restored_checks;
      }
    }
    std::printf(
        "%s: %llu checks (%llu incremental, %llu restored), insertions implied %llu, "
        "not implied %llu\n",
        std::string(testing::to_string(family)).c_str(), static_cast<unsigned long long>(checks),
        static_cast<unsigned long long>(incremental), static_cast<unsigned long long>(restored),
        static_cast<unsigned long long>(implied), static_cast<unsigned long long>(not_implied));
    EXPECT_GT(implied, 20u);
    EXPECT_GT(restored, 20u);
    EXPECT_GT(incremental, 100u);
  }
}

// A timeline position refused without a check (a TST predecessor of the node would come after
// it, PlatformAgent::refused_by_precedence) is one the check refuses too: with
// audit_prerefusals every such position is checked anyway, and the centralized oracle (not the
// distributed check) must find that network inconsistent. Without the audit the answer is the
// same allocation, schedule and makespan (the refused positions are the ones the check would
// have refused), with fewer checks. (The number of refusals may differ a little between the
// two runs: a failed check leaves raised labels behind until the next check, which the
// completion estimates of another candidate read, so the positions tried can differ.)
TEST(AllocatorTest, PositionsRefusedByPrecedenceAreOnesTheOracleRejects) {
  std::uint64_t prerefused = 0, checks = 0, saved = 0;
  const char* only = std::getenv("TSTSIM_TEST_SEED");
  const std::uint64_t n = test::scaled_count(120);
  for (const testing::Family family : {testing::Family::kMetric, testing::Family::kNonMetric}) {
    for (std::uint64_t seed = 1; seed <= n; ++seed) {
      if (only && std::to_string(seed) != only) continue;
      SCOPED_TRACE(std::string(testing::to_string(family)) + " seed " + std::to_string(seed));
      Scenario sc = testing::rich_scenario(seed, family, 10, 3, seed % 2 == 0);
      // Actions of no duration: a zero-weight cycle must not be refused.
      if (seed % 3 == 0) testing::zero_durations(sc);
      for (Strategy s : {Strategy::kAuction, Strategy::kExhaustive}) {
        AllocationConfig cfg = config(s, Backtracking::kBackjump, seed);
        cfg.audit_prerefusals = true;
        cfg.on_check = [&](const CheckObservation& obs) {
          ++checks;
          if (!obs.prerefused) return;
          ++prerefused;
          EXPECT_FALSE(tst::oracle_check(*obs.network).consistent)
              << "a position refused by precedence is consistent";
        };
        const AllocationResult audited =
            allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), cfg);
        AllocationConfig plain = config(s, Backtracking::kBackjump, seed);
        const AllocationResult r =
            allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.model(), plain);
        EXPECT_EQ(audited.allocation, r.allocation);
        EXPECT_EQ(audited.timelines, r.timelines);
        EXPECT_EQ(audited.makespan_ns, r.makespan_ns);
        saved += r.prerefused_positions;
        if (!r.schedule.empty()) expect_valid(sc, r);
      }
    }
  }
  std::printf(
      "%llu checks audited, %llu of them of positions refused by precedence; %llu checks "
      "saved without the audit\n",
      static_cast<unsigned long long>(checks), static_cast<unsigned long long>(prerefused),
      static_cast<unsigned long long>(saved));
  EXPECT_GT(prerefused, 20u);
  EXPECT_GT(saved, 20u);
}

// The operator's repair (add a deadline, maybe borrow a platform, reject) on random scenarios:
// the final verdict is brute force's on the final problem (deadline, grown team), whether the
// search resumed in place or started a new round; exhaustive still finds the optimum.
TEST(AllocatorTest, OperatorRepairAgreesWithBruteForce) {
  int feasible = 0, infeasible = 0, borrowed = 0, backjumped = 0, confirmed = 0;
  constexpr std::uint64_t kFull = 200;
  const std::uint64_t n = test::scaled_count(kFull);
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Scenario sc = testing::random_scenario(seed);
    const bool borrow = sc.team.size() >= 2 && seed % 2 == 0;
    if (borrow) {
      sc.team.back().operator_name = "OP2";
      sc.team.back().model.operator_name = "OP2";
    }
    const testing::BruteForce free_bf = testing::brute_force(sc);
    if (!free_bf.feasible) continue;
    // Deadlines around the optimum: some feasible, some not.
    const std::int64_t deadline = free_bf.best + (static_cast<std::int64_t>(seed % 4) - 2) *
                                                     (free_bf.best / 8 + 1'000'000'000);
    if (deadline <= 0) continue;
    const testing::BruteForce bf = testing::brute_force(sc, deadline);
    (bf.feasible ? feasible : infeasible) += 1;
    borrowed += borrow ? 1 : 0;
    const std::vector<OperatorSpec> ops =
        deadline_borrow_reject(deadline, borrow ? sc.team.back().model.name : "");
    for (Strategy s : {Strategy::kAuction, Strategy::kRandom, Strategy::kExhaustive}) {
      for (Backtracking b : {Backtracking::kBackjump, Backtracking::kChronological}) {
        SCOPED_TRACE(std::string(to_string(s)) + "/" + std::string(to_string(b)));
        AllocationConfig cfg = config(s, b, seed);
        cfg.mission_operator = "OP1";
        const AllocationResult r = allocate_mission(sc.tst, sc.team, ops, sc.cost, cfg);
        if (r.status == AllocationStatus::kAllocated) expect_valid(sc, r, deadline);
        ASSERT_EQ(r.status == AllocationStatus::kAllocated, bf.feasible);
        backjumped += r.backjumps > 0 ? 1 : 0;
        confirmed += bf.feasible ? 0 : 1;
        if (!bf.feasible) continue;
        EXPECT_LE(r.makespan_ns, deadline);
        if (s == Strategy::kExhaustive) {
          EXPECT_EQ(r.makespan_ns, bf.best);
        }
      }
    }
  }
  std::printf(
      "repair: %d feasible, %d infeasible, %d with a borrowed platform, %d runs backjumped, %d "
      "\"no allocation\" answers confirmed by brute force\n",
      feasible, infeasible, borrowed, backjumped, confirmed);
  EXPECT_GT(feasible, test::scaled_threshold(30, n, kFull));
  EXPECT_GT(infeasible, test::scaled_threshold(30, n, kFull));
  EXPECT_GT(borrowed, test::scaled_threshold(20, n, kFull));
  EXPECT_GT(backjumped, test::scaled_threshold(10, n, kFull));
}

// The operator adds a precedence between two actions (sometimes a deadline too) and rejects:
// the allocation is repaired in place with the new constraint posted on the allocated nodes.
// The verdict is brute force's on the TST with that constraint; exhaustive finds its optimum.
TEST(AllocatorTest, AddedConstraintRepairAgreesWithBruteForce) {
  int feasible = 0, infeasible = 0, runs = 0, confirmed = 0;
  constexpr std::uint64_t kFull = 200;
  const std::uint64_t n = test::scaled_count(kFull);
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scenario sc = testing::random_scenario(seed);
    std::vector<tst::NodeId> prims;
    for (auto id : sc.tst.preorder())
      if (sc.tst.node(id).kind == tst::NodeKind::kAction) prims.push_back(id);
    if (prims.size() < 2) continue;
    const testing::BruteForce free_bf = testing::brute_force(sc);
    if (!free_bf.feasible) continue;
    des::RandomStream rng(seed * 7 + 1);
    const auto a = prims[rng.uniform_int(0, static_cast<std::int64_t>(prims.size()) - 1)];
    auto b = a;
    while (b == a) b = prims[rng.uniform_int(0, static_cast<std::int64_t>(prims.size()) - 1)];
    const auto prec = tst::TemporalConstraint::precedence(tst::TimeRef::te(a), tst::TimeRef::ts(b));
    const bool with_deadline = seed % 3 == 0;
    const std::int64_t deadline = free_bf.best + free_bf.best / 4;
    testing::InForce in_force;  // the oracle's problem: the operator's constraint (and deadline)
    in_force.added = {prec};
    if (with_deadline) in_force.deadline_ns = deadline;
    const testing::BruteForce bf = testing::brute_force(sc, in_force);
    (bf.feasible ? feasible : infeasible) += 1;
    OperatorSpec op1{"OP1", {}};
    if (with_deadline) {
      OperatorScriptStep dl;
      dl.kind = OperatorScriptStep::Kind::kAddDeadline;
      dl.deadline_ns = deadline;
      op1.script.push_back(dl);
    }
    OperatorScriptStep add;
    add.kind = OperatorScriptStep::Kind::kAddConstraint;
    add.constraint = prec;
    add.text = sc.tst.node(a).name + ".te <= " + sc.tst.node(b).name + ".ts";
    OperatorScriptStep reject;
    reject.kind = OperatorScriptStep::Kind::kReject;
    OperatorScriptStep approve;
    approve.kind = OperatorScriptStep::Kind::kApprove;
    op1.script.insert(op1.script.end(), {add, reject, approve});
    for (Strategy s : {Strategy::kAuction, Strategy::kRandom, Strategy::kExhaustive}) {
      for (Backtracking bt : {Backtracking::kBackjump, Backtracking::kChronological}) {
        SCOPED_TRACE(std::string(to_string(s)) + "/" + std::string(to_string(bt)));
        AllocationConfig cfg = config(s, bt, seed);
        cfg.on_check = [&](const CheckObservation& obs) {
          const tst::StnResult o = tst::oracle_check(*obs.network);
          ASSERT_EQ(o.consistent, obs.consistent) << "distributed check disagrees with oracle";
        };
        const AllocationResult r = allocate_mission(sc.tst, sc.team, {op1}, sc.cost, cfg);
        ++runs;
        if (r.status == AllocationStatus::kAllocated) expect_valid(sc, r, in_force);
        ASSERT_EQ(r.status == AllocationStatus::kAllocated, bf.feasible);
        confirmed += bf.feasible ? 0 : 1;
        if (!bf.feasible) continue;
        if (s == Strategy::kExhaustive) {
          EXPECT_EQ(r.makespan_ns, bf.best);
        }
      }
    }
  }
  std::printf(
      "added constraint: %d feasible, %d infeasible, %d runs, %d \"no allocation\" answers "
      "confirmed by brute force\n",
      feasible, infeasible, runs, confirmed);
  EXPECT_GT(feasible, test::scaled_threshold(30, n, kFull));
  EXPECT_GT(infeasible, test::scaled_threshold(10, n, kFull));
}

TEST(AllocatorTest, DeterministicResultAndTrace) {
  const Scenario sc = testing::random_scenario(42);
  for (Strategy s : {Strategy::kAuction, Strategy::kRandom}) {
    AllocationConfig cfg = config(s, Backtracking::kBackjump, 5);
    cfg.record_trace = true;
    cfg.link.jitter = des::Time::ms(3);
    auto a = allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.cost, cfg);
    auto b = allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.cost, cfg);
    if (a.status == AllocationStatus::kAllocated) expect_valid(sc, a);
    auto ja = to_json(a, sc.tst), jb = to_json(b, sc.tst);
    ja.erase("cpu_time_s");
    jb.erase("cpu_time_s");
    EXPECT_EQ(ja.dump(), jb.dump());
    EXPECT_EQ(a.trace, b.trace);
    EXPECT_FALSE(a.trace.empty());
  }
}

TEST(ProtocolTest, RoundTrip) {
  wire::Msg m;
  m.perf = wire::Perf::kValues;
  m.sub = 3;
  m.conv = 123456;
  m.node = 17;
  m.a = -4;
  m.b = 9;
  m.value = -987654321012LL;
  m.ints = {1, -2, 300000000000LL};
  m.blob = "N1:S;";
  m.has_token = true;
  m.token.next_check = 77;
  m.token.dirty = true;
  m.token.owner = {-1, 2, 0, -1};
  m.token.disc = {0, 1, 0, 0};
  m.token.team = {0, 2};
  m.token.hint_pid = {1, -1, -1, 0};
  m.token.hint_pos = {3, -1, -1, 0};
  const auto bytes = wire::encode(m);
  const wire::Msg d = wire::decode(bytes);
  EXPECT_EQ(d.perf, m.perf);
  EXPECT_EQ(d.sub, m.sub);
  EXPECT_EQ(d.conv, m.conv);
  EXPECT_EQ(d.node, m.node);
  EXPECT_EQ(d.a, m.a);
  EXPECT_EQ(d.b, m.b);
  EXPECT_EQ(d.value, m.value);
  EXPECT_EQ(d.ints, m.ints);
  EXPECT_EQ(d.blob, m.blob);
  EXPECT_EQ(d.token.owner, m.token.owner);
  EXPECT_EQ(d.token.disc, m.token.disc);
  EXPECT_EQ(d.token.team, m.token.team);
  EXPECT_EQ(d.token.hint_pid, m.token.hint_pid);
  EXPECT_EQ(d.token.hint_pos, m.token.hint_pos);
  EXPECT_EQ(d.token.next_check, 77u);
  EXPECT_TRUE(d.token.dirty);
}

}  // namespace
}  // namespace tstsim::delegation

namespace tstsim::delegation {
namespace {

TeamMember member(const std::string& name, const std::string& op, std::set<std::string> caps,
                  const std::string& start) {
  TeamMember m;
  m.model.name = name;
  m.model.operator_name = op;
  m.model.capabilities = {caps.begin(), caps.end()};
  m.model.capabilities.insert("fly");
  m.model.capabilities.insert("carry-box");
  m.model.start_place = start;
  m.start.place = start;
  m.start.airborne = true;
  m.operator_name = op;
  return m;
}

tst::NodeId deliver(tst::Tst& t, tst::NodeId parent, const std::string& from, const std::string& to,
                    std::vector<std::string> caps) {
  const tst::NodeId id = t.add_action(parent, "deliver-box");
  t.set_param(id, "from", tst::Param::of_text(from));
  t.set_param(id, "to", tst::Param::of_text(to));
  caps.push_back("fly");
  caps.push_back("carry-box");
  t.node(id).capabilities = caps;
  return id;
}

// The culprit of the dead end (A, on the platform that must later reach Z) sits two composite
// branches before the failure point Z: chronological backtracking retries every allocation of
// the branches in between, backjumping finds A with a few activations.
Scenario culprit_far_back() {
  Scenario sc;
  sc.team = {member("P1", "OP1", {"a", "z"}, "D"), member("P2", "OP1", {"a"}, "D"),
             member("P3", "OP1", {"c"}, "W"), member("P4", "OP1", {"c"}, "W")};
  for (const auto& p : sc.team)
    for (const char* a : {"D", "F", "W", "Z"})
      for (const char* b : {"D", "F", "W", "Z"})
        sc.cost.set_travel(p.model.name, a, b, std::string(a) == b ? 0 : 50);
  // Every way out of F is slow for P1, so the travel closure keeps F -> Z at 1000 s.
  for (const char* b : {"D", "W", "Z"}) sc.cost.set_travel("P1", "F", b, 1000);
  sc.cost.set_duration("P1", "deliver-box@D>F", 10);
  sc.cost.set_duration("P2", "deliver-box@D>F", 20);
  sc.cost.set_duration("*", "deliver-box@W>W", 5);
  sc.cost.set_duration("*", "deliver-box@Z>Z", 5);
  sc.tst.add_root(tst::NodeKind::kSequence);
  deliver(sc.tst, sc.tst.root(), "D", "F", {"a"});
  for (int c = 0; c < 2; ++c) {
    const tst::NodeId comp = sc.tst.add_node(sc.tst.root(), tst::NodeKind::kConcurrent);
    for (int k = 0; k < 2; ++k) deliver(sc.tst, comp, "W", "W", {"c"});
  }
  const tst::NodeId z = deliver(sc.tst, sc.tst.root(), "Z", "Z", {"z"});
  sc.tst.set_time_bounds(z, tst::TimePoint::kEnd, {std::nullopt, 200'000'000'000});
  return sc;
}

TEST(BackjumpTest, FewerChecksThanChronologicalSameVerdict) {
  const Scenario sc = culprit_far_back();
  ASSERT_TRUE(testing::brute_force(sc).feasible);
  const auto bj = allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.cost,
                                   config(Strategy::kAuction, Backtracking::kBackjump));
  const auto ch = allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.cost,
                                   config(Strategy::kAuction, Backtracking::kChronological));
  ASSERT_EQ(bj.status, AllocationStatus::kAllocated);
  ASSERT_EQ(ch.status, AllocationStatus::kAllocated);
  expect_valid(sc, bj);
  expect_valid(sc, ch);
  EXPECT_GE(bj.backjumps, 1u);
  EXPECT_GE(bj.nodes_skipped, 2u);
  EXPECT_LT(bj.consistency_checks, ch.consistency_checks);
  std::printf(
      "backjump: %llu checks, %llu backjumps; chronological: %llu checks, %llu backtracks\n",
      static_cast<unsigned long long>(bj.consistency_checks),
      static_cast<unsigned long long>(bj.backjumps),
      static_cast<unsigned long long>(ch.consistency_checks),
      static_cast<unsigned long long>(ch.backtracks));
  EXPECT_EQ(bj.allocation.at(sc.tst.preorder()[1]), "P2");  // A moved off P1
}

TEST(OperatorTest, DeadlineAndBorrowedPlatformRepairTheAllocation) {
  Scenario sc;
  sc.team = {member("P1", "OP1", {}, "D"), member("P3", "OP2", {}, "D"),
             member("P4", "OP2", {}, "D")};
  sc.team[2].available = false;  // busy elsewhere
  for (const auto& p : sc.team)
    for (const char* a : {"D", "S1", "S2"})
      for (const char* b : {"D", "S1", "S2"})
        sc.cost.set_travel(p.model.name, a, b, std::string(a) == b ? 0 : 100);
  sc.tst.add_root(tst::NodeKind::kConcurrent);
  deliver(sc.tst, sc.tst.root(), "D", "S1", {});
  deliver(sc.tst, sc.tst.root(), "D", "S2", {});
  const std::vector<OperatorSpec> ops = deadline_borrow_reject(250'000'000'000, "P3");
  AllocationConfig cfg = config(Strategy::kAuction, Backtracking::kBackjump);
  cfg.mission_operator = "OP1";
  cfg.record_trace = true;
  const auto r = allocate_mission(sc.tst, sc.team, ops, sc.cost, cfg);
  ASSERT_EQ(r.status, AllocationStatus::kAllocated);
  ASSERT_EQ(r.proposals.size(), 2u);
  EXPECT_FALSE(r.proposals[0].approved);
  EXPECT_GT(r.proposals[0].makespan_ns, 250'000'000'000);
  EXPECT_TRUE(r.proposals[1].approved);
  EXPECT_LE(r.makespan_ns, 250'000'000'000);
  EXPECT_EQ(r.timelines.size(), 2u);
  EXPECT_EQ(r.team, (std::vector<std::string>{"P1", "P3"}));
  expect_valid(sc, r, 250'000'000'000);
  bool saw_borrow = false;
  for (const auto& line : r.trace)
    saw_borrow |= line.find("OP1 -> OP2 request-borrow") != std::string::npos;
  EXPECT_TRUE(saw_borrow);
}

}  // namespace
}  // namespace tstsim::delegation

namespace tstsim::delegation {
namespace {

// A platform out of radio contact during a repair keeps its nodes (pinned to it, times free)
// and takes no new one; the others plan around it. The oracle checks the result.
TEST(ReallocateTest, NodesPinnedToAPlatformOnlyKeepItAndGetConsistentTimes) {
  Scenario sc;
  sc.team = {member("P1", "OP1", {}, "D"), member("P2", "OP1", {}, "D")};
  sc.team[1].available = false;  // out of contact: holds its pinned nodes only
  for (const auto& p : sc.team)
    for (const char* a : {"D", "S1", "S2", "S3"})
      for (const char* b : {"D", "S1", "S2", "S3"}) {
        sc.cost.set_travel(p.model.name, a, b, std::string(a) == b ? 0 : 100);
        sc.cost.set_duration(p.model.name, std::string("deliver-box@") + a + ">" + b,
                             std::string(a) == b ? 10 : 100);
      }
  sc.tst.add_root(tst::NodeKind::kConcurrent);
  const auto a = deliver(sc.tst, sc.tst.root(), "D", "S1", {});
  const auto b = deliver(sc.tst, sc.tst.root(), "D", "S2", {});
  const auto c = deliver(sc.tst, sc.tst.root(), "D", "S3", {});
  FixedNode pin;
  pin.platform = "P2";
  pin.times = false;
  const std::map<tst::NodeId, FixedNode> fixed = {{a, pin}, {b, pin}};
  des::Simulator sim;
  AllocationConfig cfg = config(Strategy::kAuction, Backtracking::kBackjump);
  des::Network net(sim, des::RandomStream(3), cfg.link);
  const des::Time now = des::Time::s(50);
  const auto r =
      reallocate(sim, net, sc.tst, fixed, now, sc.team, testing::one_operator(), sc.cost, cfg);
  ASSERT_EQ(r.status, AllocationStatus::kAllocated);
  testing::InForce repair;
  repair.fixed = fixed;
  repair.now_ns = now.count_ns();
  expect_valid(sc, r, repair);
  EXPECT_EQ(r.allocation.at(a), "P2");
  EXPECT_EQ(r.allocation.at(b), "P2");
  EXPECT_EQ(r.allocation.at(c), "P1");  // the only one taking new work
  for (const auto& s : r.schedule)
    if (s.primitive) {
      EXPECT_GE(s.start_ns, now.count_ns()) << s.name;
      EXPECT_GE(s.end_ns - s.start_ns, 100'000'000'000) << s.name;
    }
  // P2 does both of its nodes one after the other.
  ASSERT_EQ(r.timelines.at("P2").size(), 2u);
  std::map<tst::NodeId, std::pair<std::int64_t, std::int64_t>> at;
  for (const auto& s : r.schedule) at[s.node] = {s.start_ns, s.end_ns};
  const auto first = r.timelines.at("P2")[0], second = r.timelines.at("P2")[1];
  EXPECT_GE(at[second].first, at[first].second + 100'000'000'000);  // travel back to D
}

}  // namespace
}  // namespace tstsim::delegation

namespace tstsim::delegation {
namespace {

// Why a repair after a team change cannot always resume in place. With P1 alone, the search
// meets a dead end (Z fits nowhere after P1 takes X then Y) and backjumps to Y's other order.
// The operator then adds a deadline that only "P1: X then Y, P2: Z" meets, and borrows P2: that
// allocation lies in the sub-tree the first search proved empty for P1 alone, so resuming in
// place would report no allocation; the operator starts a new round instead and finds it.
TEST(OperatorTest, TeamGrowthAfterADeadEndStartsANewRound) {
  Scenario sc;
  sc.team = {member("P1", "OP1", {"x"}, "D"), member("P2", "OP2", {}, "C")};
  sc.team[0].model.home_place = "B";
  sc.team[0].model.landing_s = 0;
  sc.team[1].model.landing_s = 0;
  const std::map<std::pair<std::string, std::string>, double> travel = {
      {{"D", "A"}, 100}, {{"D", "B"}, 100}, {{"D", "C"}, 50},
      {{"A", "B"}, 200}, {{"A", "C"}, 300}, {{"B", "C"}, 10}};
  for (const auto& p : sc.team)
    for (const char* a : {"A", "B", "C", "D"})
      for (const char* b : {"A", "B", "C", "D"}) {
        double t = 0;
        if (std::string(a) != b) {
          auto it = travel.find({a, b});
          if (it == travel.end()) it = travel.find({b, a});
          t = it->second;
        }
        sc.cost.set_travel(p.model.name, a, b, t);
      }
  for (const auto& p : sc.team) {
    sc.cost.set_duration(p.model.name, "deliver-box@D>A", 100);
    sc.cost.set_duration(p.model.name, "deliver-box@D>B", 100);
    sc.cost.set_duration(p.model.name, "deliver-box@C>C", 10);
  }
  const std::int64_t s = 1'000'000'000;
  sc.tst.add_root(tst::NodeKind::kConcurrent);
  const auto x = deliver(sc.tst, sc.tst.root(), "D", "A", {"x"});
  const auto y = deliver(sc.tst, sc.tst.root(), "D", "B", {"x"});
  const auto z = deliver(sc.tst, sc.tst.root(), "C", "C", {});
  sc.tst.set_time_bounds(y, tst::TimePoint::kEnd, {std::nullopt, 350 * s});
  sc.tst.set_time_bounds(z, tst::TimePoint::kEnd, {std::nullopt, 130 * s});
  const std::int64_t deadline = 350 * s;
  const testing::BruteForce bf = testing::brute_force(sc, deadline);
  ASSERT_TRUE(bf.feasible);

  const std::vector<OperatorSpec> ops = deadline_borrow_reject(deadline, "P2");
  for (Backtracking b : {Backtracking::kBackjump, Backtracking::kChronological}) {
    SCOPED_TRACE(std::string(to_string(b)));
    AllocationConfig cfg = config(Strategy::kAuction, b);
    cfg.mission_operator = "OP1";
    const auto r = allocate_mission(sc.tst, sc.team, ops, sc.cost, cfg);
    ASSERT_EQ(r.status, AllocationStatus::kAllocated);
    ASSERT_EQ(r.proposals.size(), 2u);
    EXPECT_GT(r.proposals[0].makespan_ns, deadline);  // P1 alone, after a dead end
    EXPECT_GT(r.backjumps + r.backtracks, 0u);
    EXPECT_EQ(r.allocation.at(z), "P2");
    EXPECT_EQ(r.timelines.at("P1"), (std::vector<tst::NodeId>{x, y}));
    EXPECT_LE(r.makespan_ns, deadline);
    EXPECT_EQ(r.makespan_ns, bf.best);
    expect_valid(sc, r, deadline);
  }
}

}  // namespace
}  // namespace tstsim::delegation

namespace tstsim::delegation {
namespace {

// Over links that lose, duplicate and reorder messages, the transport keeps the protocol's
// reliable-link assumption: the same allocation as on perfect links (verdict = brute force),
// at the price of retransmissions and acknowledgements.
TEST(LossyLinksTest, SameAllocationAsOnReliableLinks) {
  int allocated = 0, confirmed = 0;
  std::uint64_t extra_messages = 0;
  constexpr std::uint64_t kFull = 80;
  const std::uint64_t n = test::scaled_count(kFull);
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scenario sc = testing::random_scenario(seed);
    const testing::BruteForce bf = testing::brute_force(sc);
    for (Strategy s : {Strategy::kAuction, Strategy::kExhaustive}) {
      SCOPED_TRACE(std::string(to_string(s)));
      const AllocationConfig clean = config(s, Backtracking::kBackjump, seed);
      AllocationConfig lossy = clean;
      lossy.link.loss = 0.3;
      lossy.link.duplication = 0.2;
      lossy.link.reorder = 0.2;
      lossy.link.jitter = des::Time::ms(4);
      const auto a = allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.cost, clean);
      const auto b = allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.cost, lossy);
      if (a.status == AllocationStatus::kAllocated) expect_valid(sc, a);
      if (b.status == AllocationStatus::kAllocated) expect_valid(sc, b);
      ASSERT_EQ(b.status == AllocationStatus::kAllocated, bf.feasible);
      ASSERT_EQ(a.status, b.status);
      EXPECT_EQ(a.allocation, b.allocation);
      EXPECT_EQ(a.timelines, b.timelines);
      EXPECT_EQ(a.makespan_ns, b.makespan_ns);
      EXPECT_EQ(a.consistency_checks, b.consistency_checks);
      if (b.status == AllocationStatus::kAllocated) ++allocated;
      if (b.status != AllocationStatus::kAllocated) ++confirmed;
      const auto total = [](const AllocationResult& r) {
        return r.auction.messages + r.delegation.messages + r.constraint.messages;
      };
      EXPECT_GT(total(b), total(a));  // acknowledgements at least
      extra_messages += total(b) - total(a);
      EXPECT_GT(b.protocol_time, a.protocol_time);
    }
  }
  std::printf(
      "lossy links: %d instances x 2 strategies, %d allocations verified, %d \"no allocation\" "
      "answers confirmed by brute force\n",
      static_cast<int>(n), allocated, confirmed);
  EXPECT_GT(allocated, test::scaled_threshold(40, n, kFull));
  EXPECT_GT(extra_messages, test::scaled_threshold(std::uint64_t{1000}, n, kFull));
}

}  // namespace
}  // namespace tstsim::delegation
