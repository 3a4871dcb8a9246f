// Tests of scenarios/verification.h: the operator constraints in force derived from the script
// alone, the verdict on a scenario's allocation (passed, and a doctored answer caught), the
// report keys, and the reason of a "no allocation".
#include "scenarios/verification.h"
#include "tests/scenarios/case_study_team.h"

#include <gtest/gtest.h>

#include <fstream>

#include "des/random.h"
#include "scenarios/execution/mission.h"
#include "scenarios/logistics.h"
#include "scenarios/report/mission_log_writer.h"
#include "scenarios/runner.h"

namespace tstsim::scenarios {
namespace {

using Kind = delegation::OperatorScriptStep::Kind;
constexpr std::int64_t kS = 1'000'000'000;

delegation::TeamMember member(const std::string& name, const std::string& op, bool available) {
  delegation::TeamMember m;
  m.model.name = name;
  m.operator_name = op;
  m.available = available;
  return m;
}

delegation::OperatorScriptStep step(Kind k, std::int64_t deadline_ns = 0, std::string platform = {},
                                    std::string from = {}) {
  delegation::OperatorScriptStep s;
  s.kind = k;
  s.deadline_ns = deadline_ns;
  s.platform = std::move(platform);
  s.from = std::move(from);
  return s;
}

const std::vector<delegation::TeamMember> kTeam = {
    member("P1", "OP1", true), member("P2", "OP1", true), member("P3", "OP2", true),
    member("P4", "OP2", false)};

OperatorInForce in_force(std::vector<delegation::OperatorScriptStep> script) {
  return operator_in_force(kTeam, {{"OP1", std::move(script)}, {"OP2", {}}}, "OP1");
}

TEST(OperatorInForceTest, WhatTheStepsBeforeTheLastRejectAdded) {
  // The case study: deadline, borrow, reject, approve.
  OperatorInForce f =
      in_force({step(Kind::kAddDeadline, 1800 * kS), step(Kind::kBorrow, 0, "P3", "OP2"),
                step(Kind::kReject), step(Kind::kApprove)});
  EXPECT_EQ(f.deadline_ns, 1800 * kS);
  EXPECT_EQ(f.team, (std::set<std::string>{"P1", "P2", "P3"}));
  // No reject before the approve: the first proposal is approved, nothing was in force.
  f = in_force({step(Kind::kAddDeadline, 60 * kS), step(Kind::kApprove)});
  EXPECT_FALSE(f.deadline_ns);
  EXPECT_EQ(f.team, (std::set<std::string>{"P1", "P2"}));
  // A later deadline replaces an earlier one; steps after the last reject were not in force.
  f = in_force({step(Kind::kAddDeadline, 60 * kS), step(Kind::kReject),
                step(Kind::kAddDeadline, 50 * kS), step(Kind::kReject),
                step(Kind::kAddDeadline, 40 * kS), step(Kind::kApprove)});
  EXPECT_EQ(f.deadline_ns, 50 * kS);
  // The script runs out: the last reject counts; steps after the first approve never run.
  f = in_force({step(Kind::kWithdraw, 0, "P2"), step(Kind::kReject)});
  EXPECT_EQ(f.team, (std::set<std::string>{"P1"}));
  f = in_force({step(Kind::kApprove), step(Kind::kAddDeadline, 5 * kS), step(Kind::kReject)});
  EXPECT_FALSE(f.deadline_ns);
  // A busy platform cannot be lent; nor one the lender does not control.
  f = in_force({step(Kind::kBorrow, 0, "P4", "OP2"), step(Kind::kBorrow, 0, "P1", "OP2"),
                step(Kind::kReject)});
  EXPECT_EQ(f.team, (std::set<std::string>{"P1", "P2"}));
  // Added constraints keep their text.
  delegation::OperatorScriptStep add = step(Kind::kAddConstraint);
  add.text = "N1.te <= N2.ts";
  f = in_force({add, step(Kind::kReject)});
  ASSERT_EQ(f.added.size(), 1u);
  EXPECT_EQ(f.added[0].text, "N1.te <= N2.ts");
}

// The adapter reads the allocator's failure fields whatever their type, once they exist.
TEST(FailureHintTest, ReadsFailedNodeAndLevelWhenTheResultHasThem) {
  tst::Tst t;
  const tst::NodeId root = t.add_root(tst::NodeKind::kSequence);
  const tst::NodeId c = t.add_node(root, tst::NodeKind::kConcurrent);
  const tst::NodeId x = t.add_action(c, "fly-to");
  const tst::NodeId y = t.add_action(root, "fly-to");
  struct Ids {
    tst::NodeId failed_node, failure_level;
  };
  struct Optionals {
    std::optional<tst::NodeId> failed_node, failure_level;
  };
  struct Names {
    std::string failed_node, failure_level;
  };
  struct Neither {};
  verify::FailureHint h = failure_hint_of(Ids{x, root}, t);
  EXPECT_EQ(h.node, x);
  EXPECT_EQ(h.level, root);
  h = failure_hint_of(Optionals{x, std::nullopt}, t);
  EXPECT_EQ(h.node, x);
  EXPECT_EQ(h.level, tst::kNoNode);
  h = failure_hint_of(Names{t.node(x).name, t.node(c).name}, t);
  EXPECT_EQ(h.node, x);
  EXPECT_EQ(h.level, c);
  h = failure_hint_of(Ids{x, y}, t);  // y is not an ancestor of x: not a level
  EXPECT_EQ(h.level, tst::kNoNode);
  h = failure_hint_of(Neither{}, t);
  EXPECT_EQ(h.node, tst::kNoNode);
  EXPECT_EQ(h.level, tst::kNoNode);
}

std::unique_ptr<Scenario> log5() {
  LogisticsSpec spec;
  spec.boxes = 5;
  spec.platforms = 2;
  return scenario_from_json(make_logistics_scenario(spec), "log5#", "");
}

TEST(CheckAllocationTest, TheAllocationOfAScenarioIsVerifiedAndADoctoredOneIsCaught) {
  const auto s = log5();
  const delegation::AllocationResult r = run_allocation(*s, make_config(*s, {}));
  ASSERT_EQ(r.status, delegation::AllocationStatus::kAllocated);
  const Verification v = check_allocation(*s, r);
  EXPECT_TRUE(v.ran);
  EXPECT_TRUE(v.verdict.ok()) << v.verdict.text;
  EXPECT_FALSE(v.reason);
  nlohmann::json report = allocation_report(*s, r);
  add_to_report(report, v, s->tst);
  EXPECT_EQ(report["verified"], true);
  EXPECT_FALSE(report.contains("verification"));

  // One action ends a second early: the verifier names the duration it breaks.
  delegation::AllocationResult bad = r;
  for (auto& n : bad.schedule)
    if (n.primitive) {
      n.end_ns -= kS;
      break;
    }
  const Verification w = check_allocation(*s, bad);
  EXPECT_TRUE(w.failed());
  EXPECT_EQ(w.verdict.kind, verify::Verdict::Kind::kViolated) << w.verdict.text;
  EXPECT_NE(w.verdict.text.find("takes"), std::string::npos) << w.verdict.text;
  nlohmann::json bad_report = allocation_report(*s, bad);
  add_to_report(bad_report, w, s->tst);
  EXPECT_EQ(bad_report["verified"], false);
  EXPECT_EQ(bad_report["verification"], w.verdict.text);

  // --no-verify: nothing checked, the report says so.
  const Verification off = check_allocation(*s, bad, false);
  EXPECT_FALSE(off.ran);
  EXPECT_FALSE(off.failed());
  nlohmann::json off_report = allocation_report(*s, bad);
  add_to_report(off_report, off, s->tst);
  EXPECT_EQ(off_report["verified"], false);
}

TEST(CheckAllocationTest, NoAllocationComesWithItsReason) {
  auto s = log5();
  // The operator demands everything within 10 s, then rejects.
  s->operators.front().script = {step(Kind::kAddDeadline, 10 * kS), step(Kind::kReject),
                                 step(Kind::kApprove)};
  const delegation::AllocationResult r = run_allocation(*s, make_config(*s, {}));
  ASSERT_EQ(r.status, delegation::AllocationStatus::kNoAllocation);
  const Verification v = check_allocation(*s, r);
  ASSERT_TRUE(v.reason);
  EXPECT_TRUE(v.reason->proven);
  EXPECT_NE(v.reason->text.find("cannot meet the mission deadline 10.0 s on any of P1, P2"),
            std::string::npos)
      << v.reason->text;
  nlohmann::json report = allocation_report(*s, r);
  add_to_report(report, v, s->tst);
  EXPECT_EQ(report["reason"]["text"], v.reason->text);
  EXPECT_TRUE(report["reason"]["node"].is_string());
  EXPECT_TRUE(report["reason"]["platforms"].contains("P1"));
  EXPECT_NE(allocation_summary(*s, r, &*v.reason).find("reason     " + v.reason->text),
            std::string::npos);
}

// The case-study world with two deliver-box nodes for P1 and P2 (no operator steps); P2 crashes
// while taking off, so its node is re-allocated. The re-allocation is wrapped to return what a
// defective allocator might.
std::unique_ptr<Scenario> two_box() {
  nlohmann::json j = testing::case_study_team({"P1", "P2"});
  j["tst"] = {{"format", "tstsim-tst/1"},
              {"nodes",
               {{{"id", 0}, {"name", "N0"}, {"kind", "concurrent"}, {"children", {"N1", "N2"}}},
                {{"id", 1},
                 {"name", "N1"},
                 {"kind", "action"},
                 {"action", "deliver-box"},
                 {"params", {{"from", "depot"}, {"to", "S4"}, {"box", "B1"}}}},
                {{"id", 2},
                 {"name", "N2"},
                 {"kind", "action"},
                 {"action", "deliver-box"},
                 {"params", {{"from", "depot"}, {"to", "S1"}, {"box", "B2"}}}}}},
              {"constraints", nlohmann::json::array()}};
  return scenario_from_json(j, "two-box#", std::string(TSTSIM_SOURCE_DIR) + "/scenarios/data");
}

struct RepairRun {
  ExecutionResult execution;
  std::string log;
};

RepairRun run_with(const Scenario& s, ReallocateFn reallocate) {
  const delegation::AllocationConfig config = make_config(s, {});
  des::Simulator sim;
  des::Network net(sim, des::RandomStream::derive(config.seed, "network"), config.link);
  const delegation::AllocationResult r = delegation::allocate_mission(
      sim, net, s.tst, make_team(s), make_operators(s), *s.cost_model, config);
  EXPECT_EQ(r.status, delegation::AllocationStatus::kAllocated);
  ExecutionOptions eo;
  eo.config = config;
  FaultSpec crash;
  crash.kind = FaultKind::kCrash;
  crash.target = "P2";
  crash.time_ns = 10 * kS;
  eo.faults = std::vector<FaultSpec>{crash};
  eo.reallocate = std::move(reallocate);
  MissionLogWriter log;
  RepairRun out;
  out.execution = execute_mission(s, r, sim, net, &log, eo);
  out.log = log.text();
  return out;
}

TEST(RepairVerificationTest, EveryRepairIsVerifiedAndANoAllocationIsExplained) {
  const auto s = two_box();
  // A repair whose allocation starts a node a second later than its earliest time.
  const RepairRun late = run_with(*s, [](auto&&... args) {
    delegation::AllocationResult r = delegation::reallocate(args...);
    for (auto& n : r.schedule)
      if (n.primitive && n.platform == "P1") {
        n.start_ns += kS;
        n.end_ns += kS;
        break;
      }
    return r;
  });
  ASSERT_FALSE(late.execution.repairs.empty());
  const RepairOutcome& bad = late.execution.repairs.front();
  ASSERT_TRUE(bad.verified);
  EXPECT_FALSE(*bad.verified);
  // P1 now does both nodes: the second one starts too soon after the shifted first.
  EXPECT_NE(bad.verification.find(" violated: "), std::string::npos) << bad.verification;
  EXPECT_EQ(late.execution.verification_failure,
            "repair after " + bad.failed_node + ": " + bad.verification);
  EXPECT_NE(late.log.find("\"type\":\"repair\""), std::string::npos);
  EXPECT_NE(late.log.find("\"verified\":false"), std::string::npos);

  // A repair that finds no allocation says why.
  const RepairRun none = run_with(*s, [](auto&&... args) {
    delegation::AllocationResult r = delegation::reallocate(args...);
    r.status = delegation::AllocationStatus::kNoAllocation;
    r.schedule.clear();
    r.allocation.clear();
    r.timelines.clear();
    return r;
  });
  ASSERT_FALSE(none.execution.repairs.empty());
  const RepairOutcome& rep = none.execution.repairs.front();
  EXPECT_FALSE(rep.verified);  // nothing to check
  ASSERT_TRUE(rep.reason.is_object());
  EXPECT_NE(rep.text.find("no allocation: "), std::string::npos) << rep.text;
  // The repair's problem has an allocation (the wrapper threw it away): the explainer finds no
  // conflict and says so rather than inventing one.
  EXPECT_NE(rep.reason["text"].get<std::string>().find("no conflict found"), std::string::npos)
      << rep.reason.dump();
  EXPECT_TRUE(none.execution.verification_failure.empty());
  nlohmann::json report = {{"execution", none.execution.to_json(false)}};
  add_repair_verdicts(report, none.execution);
  EXPECT_TRUE(report["execution"]["repairs"][0]["verified"].is_null());
  EXPECT_EQ(report["execution"]["repairs"][0]["reason"], rep.reason);
}

}  // namespace
}  // namespace tstsim::scenarios
