// Repairs with coalition nodes (issue 13): a coalition node done or running when another node
// fails stays with all its members at its fixed times (FixedNode::members); the allocator
// reports it with them, the independent verifier and brute force hold it to exactly them, and
// the flight goes on with the node done once by every member. A coalition node pinned to its
// platforms only (an in-place repair) stays one decision over the same cover. A member out of
// radio contact at a repair (the leader or another) flies on with its plan: the node keeps all
// its members, running (pinned in time) or not started (pinned to its members, times free).
#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "delegation/bid_rules.h"
#include "delegation/verify/brute_force.h"
#include "des/random.h"
#include "scenarios/execution/mission.h"
#include "scenarios/execution/repair_plan.h"
#include "scenarios/runner.h"
#include "scenarios/verification.h"
#include "tests/scenarios/case_study_team.h"

namespace tstsim::scenarios::coalition_repair_test {
namespace {
using nlohmann::json;

const std::string kData = std::string(TSTSIM_SOURCE_DIR) + "/scenarios/data";
constexpr std::int64_t kS = 1'000'000'000;

// The case-study world with P1, P2 (which gains "relay") and P3, all of OP1. N1 scans A2 as a
// coalition that needs P1's fly-carrier and P2's relay; N2 scans A1, next to P3's start.
// `p3_relay`: P3 has a relay too ({P1, P3} is another cover of N1, farther from A2). `root`:
// the kind of N0 ("concurrent" over N1, N2, or "sequence": N2, then N1).
std::unique_ptr<Scenario> two_scans(bool p3_relay = false, const std::string& root = "concurrent") {
  const json children = root == "sequence" ? json{"N2", "N1"} : json{"N1", "N2"};
  json j = testing::case_study_team({"P1", "P2", "P3"}, "coalition-repair", [&](json& p) {
    if (p["name"] == "P2" || (p3_relay && p["name"] == "P3")) p["capabilities"].push_back("relay");
  });
  j["tst"] = {{"format", "tstsim-tst/1"},
              {"nodes",
               {{{"id", 0}, {"name", "N0"}, {"kind", root}, {"children", children}},
                {{"id", 1},
                 {"name", "N1"},
                 {"kind", "action"},
                 {"action", "scan-area"},
                 {"params", {{"area", "A2"}}},
                 {"coalition", {{"covers", {"fly-carrier", "relay"}}}}},
                {{"id", 2},
                 {"name", "N2"},
                 {"kind", "action"},
                 {"action", "scan-area"},
                 {"params", {{"area", "A1"}}}}}},
              {"constraints", json::array()}};
  return scenario_from_json(j, "test.json#", kData);
}

std::vector<json> log_lines(const RunOutput& r, const std::string& type, const std::string& node) {
  std::vector<json> out;
  std::istringstream in(r.mission_log);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    json l = json::parse(line);
    if (l.value("type", "") == type && l.value("node", "") == node) out.push_back(std::move(l));
  }
  return out;
}

// `node` started once and ended once, succeeded, flown by `members` (the mission log's lines).
void expect_flown_once(const RunOutput& r, const std::string& node, const json& members) {
  const auto starts = log_lines(r, "node_start", node), ends = log_lines(r, "node_end", node);
  ASSERT_EQ(starts.size(), 1u);
  ASSERT_EQ(ends.size(), 1u);
  EXPECT_EQ(ends[0]["status"], "succeeded");
  EXPECT_EQ(ends[0]["members"], members);
}

const NodeOutcome* outcome(const RunOutput& r, const std::string& name) {
  for (const auto& n : r.execution.nodes)
    if (n.name == name) return &n;
  return nullptr;
}

// The end-to-end case: N1 runs on P1+P2 when P3 crashes during N2. The repair keeps N1 on both
// (verified against the repair's problem), N2 goes to a survivor, and N1 is flown once.
TEST(CoalitionRepair, ARunningCoalitionNodeKeepsAllItsMembersThroughAnotherNodesRepair) {
  const auto s = two_scans();
  const RunOutput plain = run_mission(*s, {});
  ASSERT_EQ(plain.allocation.status, delegation::AllocationStatus::kAllocated);
  const tst::NodeId n1 = *s->tst.find("N1"), n2 = *s->tst.find("N2");
  ASSERT_EQ(plain.allocation.members.at(n1), (std::vector<std::string>{"P1", "P2"}));
  ASSERT_EQ(plain.allocation.allocation.at(n2), "P3");
  ASSERT_TRUE(plain.execution.all_succeeded) << plain.printed;
  const NodeOutcome* a1 = outcome(plain, "N1");
  const NodeOutcome* a2 = outcome(plain, "N2");
  ASSERT_TRUE(a1 && a2 && a1->actual_ts_ns && a1->actual_te_ns && a2->actual_ts_ns &&
              a2->actual_te_ns);
  // P3 crashes while both scans run.
  const std::int64_t crash_at = std::max(*a1->actual_ts_ns, *a2->actual_ts_ns) + 30 * kS;
  ASSERT_LT(crash_at, std::min(*a1->actual_te_ns, *a2->actual_te_ns));
  FaultSpec crash;
  crash.kind = FaultKind::kCrash;
  crash.target = "P3";
  crash.time_ns = crash_at;
  RunOptions o;
  o.faults = std::vector<FaultSpec>{crash};
  const RunOutput r = run_mission(*s, o);
  const auto& e = r.execution;
  ASSERT_EQ(e.repairs.size(), 1u) << r.printed;
  const RepairOutcome& rep = e.repairs[0];
  EXPECT_EQ(rep.failed_node, "N2");
  EXPECT_EQ(rep.status, RepairStatus::kAllocated);
  // The independent verifier passed the repair: N1 kept by exactly P1 and P2.
  ASSERT_TRUE(rep.verified.has_value());
  EXPECT_TRUE(*rep.verified) << rep.verification;
  EXPECT_EQ(e.verification_failure, "");
  ASSERT_EQ(rep.reallocated.size(), 1u);
  EXPECT_EQ(rep.reallocated[0].first, "N2");
  EXPECT_NE(rep.reallocated[0].second, "P3");
  // N1 was flown once, by both, and succeeded; N2 was re-done by the survivor.
  expect_flown_once(r, "N1", json({"P1", "P2"}));
  const NodeOutcome* b1 = outcome(r, "N1");
  const NodeOutcome* b2 = outcome(r, "N2");
  ASSERT_TRUE(b1 && b2);
  EXPECT_EQ(b1->status, tst::NodeStatus::kSucceeded);
  EXPECT_EQ(b1->members, (std::vector<std::string>{"P1", "P2"}));
  EXPECT_EQ(b1->actual_ts_ns, a1->actual_ts_ns);  // the repair did not move it
  EXPECT_EQ(b2->status, tst::NodeStatus::kSucceeded);
  EXPECT_EQ(b2->platform, rep.reallocated[0].second);
}

// A radio fault (`kind` on `target`, `dur_s` long, 0 = to the end) 20 s into the plain run's N1
// and P3's crash 30 s into both scans: the repair runs with a member of N1 out of contact.
RunOutput cut_off_during_n1(const Scenario& s, FaultKind kind, const std::string& target,
                            std::int64_t dur_s, const RunOutput& plain) {
  const NodeOutcome* a1 = outcome(plain, "N1");
  const NodeOutcome* a2 = outcome(plain, "N2");
  FaultSpec radio;
  radio.kind = kind;
  radio.target = target;
  radio.time_ns = *a1->actual_ts_ns + 20 * kS;
  radio.duration_ns = dur_s * kS;
  FaultSpec crash;
  crash.kind = FaultKind::kCrash;
  crash.target = "P3";
  crash.time_ns = std::max(*a1->actual_ts_ns, *a2->actual_ts_ns) + 30 * kS;
  RunOptions o;
  o.faults = std::vector<FaultSpec>{radio, crash};
  return run_mission(s, o);
}

// Radio contact in repairs: N1 runs on P1+P2 when a member of it (the leader P1, or P2) loses
// its radio, or the two are partitioned, and then P3 crashes during N2. The member cut off
// cannot hear of the repair and flies on; the repair pins N1 with both members (they are flying
// it), the independent verifier passes it, N1 is flown once by both, N2 goes to the member in
// contact.
TEST(CoalitionRepair, ARunningCoalitionNodeWithAMemberOutOfContactKeepsAllItsMembers) {
  const auto s = two_scans();
  const RunOutput plain = run_mission(*s, {});
  ASSERT_TRUE(plain.execution.all_succeeded) << plain.printed;
  const NodeOutcome* a1 = outcome(plain, "N1");
  ASSERT_TRUE(a1 && a1->actual_ts_ns && outcome(plain, "N2")->actual_ts_ns);
  struct Case {
    FaultKind kind;
    std::string target, cut, in_contact;
  };
  for (const Case& c : {Case{FaultKind::kRadioLoss, "P1", "P1", "P2"},
                        Case{FaultKind::kRadioLoss, "P2", "P2", "P1"},
                        Case{FaultKind::kPartition, "P1-P2", "P2", "P1"}}) {
    SCOPED_TRACE(std::string(to_string(c.kind)) + " " + c.target);
    const RunOutput r = cut_off_during_n1(*s, c.kind, c.target, 0, plain);
    const auto& e = r.execution;
    ASSERT_EQ(e.repairs.size(), 1u) << r.printed;
    const RepairOutcome& rep = e.repairs[0];
    EXPECT_EQ(rep.failed_node, "N2");
    ASSERT_EQ(rep.status, RepairStatus::kAllocated) << rep.text;
    EXPECT_NE(rep.text.find(c.cut + " out of radio contact"), std::string::npos) << rep.text;
    ASSERT_TRUE(rep.verified.has_value());
    EXPECT_TRUE(*rep.verified) << rep.verification;
    EXPECT_EQ(e.verification_failure, "");
    ASSERT_EQ(rep.reallocated.size(), 1u);
    EXPECT_EQ(rep.reallocated[0], (std::pair<std::string, std::string>{"N2", c.in_contact}));
    expect_flown_once(r, "N1", json({"P1", "P2"}));
    const NodeOutcome* b1 = outcome(r, "N1");
    const NodeOutcome* b2 = outcome(r, "N2");
    ASSERT_TRUE(b1 && b2);
    EXPECT_EQ(b1->members, (std::vector<std::string>{"P1", "P2"}));
    EXPECT_EQ(b1->actual_ts_ns, a1->actual_ts_ns);
    EXPECT_EQ(b2->status, tst::NodeStatus::kSucceeded);
    EXPECT_EQ(b2->platform, c.in_contact);
  }
}

// The same with N1 not started: N0 is the sequence N2, N1 (P3 scans A1 first). P3 crashes
// during N2 while the leader P1 (or P2) has no radio for 10 minutes: the member cut off carries
// on with its plan, which holds N1 with both, so the repair pins N1 to both members, times
// free (one decision over that cover, on both timelines), N2 goes to the member in contact, and
// N1 is flown by both once the one cut off hears N2 is done.
TEST(CoalitionRepair, APendingCoalitionNodeWithAMemberOutOfContactStaysWithAllItsMembers) {
  const auto s = two_scans(false, "sequence");
  const RunOutput plain = run_mission(*s, {});
  ASSERT_TRUE(plain.execution.all_succeeded) << plain.printed;
  const tst::NodeId n1 = *s->tst.find("N1"), n2 = *s->tst.find("N2");
  ASSERT_EQ(plain.allocation.members.at(n1), (std::vector<std::string>{"P1", "P2"}));
  ASSERT_EQ(plain.allocation.allocation.at(n2), "P3");
  const NodeOutcome* a2 = outcome(plain, "N2");
  ASSERT_TRUE(a2 && a2->actual_ts_ns);
  for (const std::string cut : {"P1", "P2"}) {
    SCOPED_TRACE(cut + " out of contact");
    const std::string other = cut == "P1" ? "P2" : "P1";
    FaultSpec radio;
    radio.kind = FaultKind::kRadioLoss;
    radio.target = cut;
    radio.time_ns = *a2->actual_ts_ns + 10 * kS;
    radio.duration_ns = 600 * kS;
    FaultSpec crash;
    crash.kind = FaultKind::kCrash;
    crash.target = "P3";
    crash.time_ns = *a2->actual_ts_ns + 30 * kS;
    RunOptions o;
    o.faults = std::vector<FaultSpec>{radio, crash};
    const RunOutput r = run_mission(*s, o);
    const auto& e = r.execution;
    ASSERT_EQ(e.repairs.size(), 1u) << r.printed;
    const RepairOutcome& rep = e.repairs[0];
    EXPECT_EQ(rep.failed_node, "N2");
    ASSERT_EQ(rep.status, RepairStatus::kAllocated) << rep.text;
    EXPECT_NE(rep.text.find(cut + " out of radio contact, keeps N1"), std::string::npos)
        << rep.text;
    ASSERT_TRUE(rep.verified.has_value());
    EXPECT_TRUE(*rep.verified) << rep.verification;
    EXPECT_EQ(e.verification_failure, "");
    EXPECT_EQ(rep.reallocated, (std::vector<std::pair<std::string, std::string>>{{"N2", other}}));
    EXPECT_TRUE(e.all_succeeded) << r.printed;
    const auto ends = log_lines(r, "node_end", "N1");
    ASSERT_EQ(ends.size(), 1u) << r.printed;
    EXPECT_EQ(ends[0]["status"], "succeeded");
    EXPECT_EQ(ends[0]["members"], json({"P1", "P2"}));
    const NodeOutcome* b1 = outcome(r, "N1");
    const NodeOutcome* b2 = outcome(r, "N2");
    ASSERT_TRUE(b1 && b2 && b1->actual_ts_ns && b2->actual_te_ns);
    EXPECT_GE(*b1->actual_ts_ns, *b2->actual_te_ns);
    EXPECT_EQ(b2->platform, other);
  }
}

// The allocator's side of the pin, on the repair problem of the case above (built by hand):
// every strategy reports the pinned members; the answer verifies; exhaustive equals the brute
// force; and the verifier refuses the answer with the leader alone or another member set.
// The auction under the default bid and under trial (its coalition-first order, coalition.h
// allocation_order), and the exhaustive search.
const std::vector<std::pair<delegation::Strategy, delegation::BidRule>> kPinnedRuns{
    {delegation::Strategy::kAuction, delegation::BidRule::kMarginal},
    {delegation::Strategy::kAuction, delegation::BidRule::kTrial},
    {delegation::Strategy::kExhaustive, delegation::BidRule::kMarginal}};

struct PinnedCase {
  std::unique_ptr<Scenario> s = two_scans(true);
  tst::NodeId n1 = *s->tst.find("N1"), n2 = *s->tst.find("N2");
  std::vector<delegation::TeamMember> team = make_team(*s);
  std::map<tst::NodeId, delegation::FixedNode> fixed;
  std::int64_t now_ns = 600 * kS;

  delegation::AllocationResult allocate(delegation::Strategy strategy,
                                        delegation::BidRule bid) const {
    delegation::AllocationConfig c = make_config(*s, {});
    c.strategy = strategy;
    c.bid = bid;
    des::Simulator sim;
    des::Network net(sim, des::RandomStream::derive(c.seed, "net"), c.link);
    return delegation::reallocate(sim, net, s->tst, fixed, des::Time::ns(now_ns), team,
                                  make_operators(*s), *s->cost_model, c);
  }
  verify::Problem problem() const {
    return repair_problem(s->tst, fixed, now_ns, team, *s->cost_model);
  }
};

TEST(CoalitionRepair, ANodePinnedInTimeIsReportedWithItsMembersAndVerified) {
  PinnedCase c;
  delegation::FixedNode f;
  f.platform = "P1";
  f.start_ns = 500 * kS;
  f.end_ns = 900 * kS;
  f.members = {"P1", "P2"};
  c.fixed[c.n1] = f;
  const verify::BruteForceResult best = verify::brute_force(c.problem());
  ASSERT_TRUE(best.feasible());
  EXPECT_EQ(best.best_members_of.at(c.n1), (std::vector<std::string>{"P1", "P2"}));
  for (const auto& [strategy, bid] : kPinnedRuns) {
    SCOPED_TRACE(std::string(delegation::to_string(bid)));
    const delegation::AllocationResult r = c.allocate(strategy, bid);
    ASSERT_EQ(r.status, delegation::AllocationStatus::kAllocated);
    EXPECT_EQ(r.allocation.at(c.n1), "P1");
    EXPECT_EQ(r.members.at(c.n1), (std::vector<std::string>{"P1", "P2"}));
    for (const auto& [p, line] : r.timelines)  // pinned in time: on no timeline
      EXPECT_EQ(std::count(line.begin(), line.end(), c.n1), 0) << p;
    const verify::Verdict v = verify::verify(c.problem(), answer_of(r));
    EXPECT_TRUE(v.ok()) << v.text;
    if (strategy == delegation::Strategy::kExhaustive) {
      EXPECT_EQ(r.makespan_ns, best.best_makespan_ns);
    }
    // The verifier's rule: exactly the pinned members.
    verify::Answer leader_alone = answer_of(r);
    leader_alone.members_of.erase(c.n1);
    EXPECT_EQ(verify::verify(c.problem(), leader_alone).kind, verify::Verdict::Kind::kBadCoalition);
    verify::Answer other = answer_of(r);
    other.members_of[c.n1] = {"P1", "P3"};
    const verify::Verdict w = verify::verify(c.problem(), other);
    EXPECT_EQ(w.kind, verify::Verdict::Kind::kBadCoalition);
    EXPECT_NE(w.text.find("pinned to its members P1, P2"), std::string::npos) << w.text;
  }
}

// In place: N1 not started, pinned to its platforms only, P1 and P3 (the cover farther from A2:
// free, the optimum takes {P1, P2}). It stays one decision over the cover {P1, P3}: on both
// timelines, at times the search chooses.
TEST(CoalitionRepair, ANodePinnedToItsMembersOnlyStaysOnEveryMembersTimeline) {
  PinnedCase c;
  const verify::BruteForceResult free = verify::brute_force(c.problem());
  ASSERT_TRUE(free.feasible());
  ASSERT_EQ(free.best_members_of.at(c.n1), (std::vector<std::string>{"P1", "P2"}));
  delegation::FixedNode f;
  f.platform = "P1";
  f.times = false;
  f.members = {"P1", "P3"};
  c.fixed[c.n1] = f;
  const verify::BruteForceResult best = verify::brute_force(c.problem());
  ASSERT_TRUE(best.feasible());
  EXPECT_EQ(best.best_members_of.at(c.n1), (std::vector<std::string>{"P1", "P3"}));
  EXPECT_GT(best.best_makespan_ns, free.best_makespan_ns);
  for (const auto& [strategy, bid] : kPinnedRuns) {
    SCOPED_TRACE(std::string(delegation::to_string(bid)));
    const delegation::AllocationResult r = c.allocate(strategy, bid);
    ASSERT_EQ(r.status, delegation::AllocationStatus::kAllocated);
    EXPECT_EQ(r.members.at(c.n1), (std::vector<std::string>{"P1", "P3"}));
    for (const std::string p : {"P1", "P3"}) {
      ASSERT_TRUE(r.timelines.count(p)) << p;
      EXPECT_EQ(std::count(r.timelines.at(p).begin(), r.timelines.at(p).end(), c.n1), 1) << p;
    }
    EXPECT_GE(r.schedule.at(1).start_ns, c.now_ns);
    const verify::Verdict v = verify::verify(c.problem(), answer_of(r));
    EXPECT_TRUE(v.ok()) << v.text;
    if (strategy == delegation::Strategy::kExhaustive) {
      EXPECT_EQ(r.makespan_ns, best.best_makespan_ns);
    }
  }
}

// repair_plan's side: done and running coalition nodes carry their members; an in-place repair
// keeps a coalition node's members when all are in contact and auctions it otherwise.
TEST(CoalitionRepair, PinsCarryTheMembersOfCoalitionNodes) {
  const auto s = two_scans();
  const tst::NodeId n1 = *s->tst.find("N1"), n2 = *s->tst.find("N2");
  const NodeMembers members = {{n1, {"P1", "P2"}}};
  const std::map<tst::NodeId, std::string> owner = {{n1, "P1"}, {n2, "P3"}};
  NodeStatuses st = {{n1, tst::NodeStatus::kRunning}, {n2, tst::NodeStatus::kFailed}};
  std::map<tst::NodeId, ActualTimes> actual = {{n1, {100 * kS, std::nullopt}},
                                               {n2, {50 * kS, std::nullopt}}};
  RepairPins pins =
      pin_nodes(s->tst, st, actual, owner, {{n1, 400 * kS}}, 200 * kS, {}, {}, members);
  ASSERT_EQ(pins.fixed.count(n1), 1u);
  EXPECT_EQ(pins.fixed.at(n1).members, (std::vector<std::string>{"P1", "P2"}));
  EXPECT_EQ(pins.fixed.at(n1).end_ns, 500 * kS);
  EXPECT_EQ(pins.todo, (std::vector<tst::NodeId>{n2}));
  st[n1] = tst::NodeStatus::kSucceeded;
  actual[n1].end_ns = 450 * kS;
  pins = pin_nodes(s->tst, st, actual, owner, {}, 500 * kS, {}, {}, members);
  EXPECT_EQ(pins.fixed.at(n1).members, (std::vector<std::string>{"P1", "P2"}));
  // In place, N1 pending: kept with both members when both are in contact, else auctioned.
  const std::vector<tst::NodeId> todo = {n1, n2};
  auto kept = in_place_pins({}, todo, owner, {"P1", "P2"}, n2, members);
  ASSERT_EQ(kept.count(n1), 1u);
  EXPECT_FALSE(kept.at(n1).times);
  EXPECT_EQ(kept.at(n1).members, (std::vector<std::string>{"P1", "P2"}));
  kept = in_place_pins({}, todo, owner, {"P1", "P3"}, n2, members);
  EXPECT_EQ(kept.count(n1), 0u);
}

}  // namespace
}  // namespace tstsim::scenarios::coalition_repair_test
