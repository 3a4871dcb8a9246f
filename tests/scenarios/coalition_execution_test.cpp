// Coalition nodes in execution (scenarios/execution/coalition.cpp): one node in several members'
// timelines. Every member flies to the node on its own, the node starts once the last member is
// there and ends when every member's part is done (a joint scan paced so that all parts end
// together); a member lost during the node fails it for
// all and the repair re-allocates it. The allocation here is a one-platform allocation turned
// into a coalition by putting the node into the other member's timeline too, which is what an
// allocation with members hands the executor (allocator.h: the node in every member's timeline,
// the leader in `allocation`).
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "des/random.h"
#include "scenarios/execution/execute.h"
#include "scenarios/execution/mission.h"
#include "scenarios/report/mission_log_writer.h"
#include "scenarios/runner.h"
#include "scenarios/verification.h"
#include "tests/scenarios/case_study_team.h"

namespace tstsim::scenarios::coalition_execution_test {
namespace {
using nlohmann::json;

const std::string kData = std::string(TSTSIM_SOURCE_DIR) + "/scenarios/data";

/// A TST of one scan of A2 under a concurrent root; with `coalition` the scan needs P1's
/// fly-carrier and P2's relay together.
json scan_tst(bool coalition) {
  json t = {{"format", "tstsim-tst/1"},
            {"nodes",
             {{{"id", 0}, {"name", "N0"}, {"kind", "concurrent"}, {"children", {"N1"}}},
              {{"id", 1},
               {"name", "N1"},
               {"kind", "action"},
               {"action", "scan-area"},
               {"params", {{"area", "A2"}}}}}},
            {"constraints", json::array()}};
  if (coalition) t["nodes"][1]["coalition"] = {{"covers", {"fly-carrier", "relay"}}};
  return t;
}

// The case-study world with P1 and P2 (different start places) and one scan of area A2;
// `coalition`: the scan declares a coalition that needs P1's fly-carrier and P2's relay.
std::unique_ptr<Scenario> scan_scenario(bool coalition = false) {
  json j = testing::case_study_team({"P1", "P2"}, "coalition-scan");
  if (coalition)
    for (auto& p : j["fleet"])
      if (p["name"] == "P2") p["capabilities"].push_back("relay");
  j["tst"] = scan_tst(coalition);
  return scenario_from_json(j, "test.json#", kData);
}

struct Flown {
  ExecutionResult result;
  std::vector<json> lines;  // the mission log, in time order
};

// Allocates the scan, makes it a coalition of P1 and P2 (P1 leads), and flies it.
Flown fly_as_coalition(const Scenario& s, std::optional<std::vector<FaultSpec>> faults = {}) {
  const delegation::AllocationConfig config = make_config(s, {});
  delegation::AllocationResult a = run_allocation(s, config);
  EXPECT_EQ(a.status, delegation::AllocationStatus::kAllocated);
  const tst::NodeId n1 = *s.tst.find("N1");
  a.allocation[n1] = "P1";
  a.timelines["P1"] = {n1};
  a.timelines["P2"] = {n1};
  des::Simulator sim;
  des::Network net(sim, des::RandomStream::derive(config.seed, "network"), config.link);
  MissionLogWriter log(LogLevel::kFull);
  ExecutionOptions eo;
  eo.seed = config.seed;
  eo.config = config;
  eo.faults = std::move(faults);
  Flown out;
  out.result = execute_mission(s, a, sim, net, &log, eo);
  std::istringstream in(log.text());
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.lines.push_back(json::parse(line));
  return out;
}

std::vector<json> of_type(const Flown& f, const std::string& type, const std::string& node) {
  std::vector<json> out;
  for (const auto& l : f.lines)
    if (l.value("type", "") == type && l.value("node", "") == node) out.push_back(l);
  return out;
}

// The first time `platform`'s pose samples come within 25 m (horizontally) of (x, y).
std::optional<std::int64_t> arrival(const Flown& f, const std::string& platform, double x,
                                    double y) {
  for (const auto& l : f.lines)
    if (l.value("type", "") == "pose" && l.value("platform", "") == platform &&
        std::hypot(l["pos"][0].get<double>() - x, l["pos"][1].get<double>() - y) < 25.0)
      return l["t_ns"].get<std::int64_t>();
  return std::nullopt;
}

TEST(CoalitionExecution, StartsWhenTheLastMemberIsThereAndEndsTogether) {
  const auto s = scan_scenario();
  // P2 flies at half speed all mission: it gets there later and scans slower than P1.
  FaultSpec slowed;
  slowed.kind = FaultKind::kSlowed;
  slowed.target = "P2";
  slowed.factor = 0.5;
  const Flown f = fly_as_coalition(*s, std::vector<FaultSpec>{slowed});
  const auto& e = f.result;
  ASSERT_EQ(e.nodes.size(), 1u);
  EXPECT_EQ(e.nodes[0].status, tst::NodeStatus::kSucceeded);
  EXPECT_EQ(e.nodes[0].platform, "P1");
  EXPECT_EQ(e.nodes[0].members, (std::vector<std::string>{"P1", "P2"}));
  // One start and one end for the node, naming both members.
  const auto starts = of_type(f, "node_start", "N1"), ends = of_type(f, "node_end", "N1");
  ASSERT_EQ(starts.size(), 1u);
  ASSERT_EQ(ends.size(), 1u);
  EXPECT_EQ(starts[0]["members"], json({"P1", "P2"}));
  EXPECT_EQ(ends[0]["members"], json({"P1", "P2"}));
  EXPECT_EQ(ends[0]["status"], "succeeded");
  const std::int64_t ts = starts[0]["t_ns"], te = ends[0]["t_ns"];
  // Each member flew to the scan's first point on its own (a planned path per member for N1
  // before the start); they got there at different times, and the node started only once the
  // later one had.
  std::map<std::string, json> reposition, scan;
  for (const auto& p : of_type(f, "path", "N1"))
    (p["t_ns"].get<std::int64_t>() < ts ? reposition : scan)[p["platform"]] = p;
  ASSERT_EQ(reposition.size(), 2u);
  ASSERT_EQ(scan.size(), 2u);
  const auto& goal = reposition["P1"]["points"].back();
  const auto a1 = arrival(f, "P1", goal[0], goal[1]), a2 = arrival(f, "P2", goal[0], goal[1]);
  ASSERT_TRUE(a1 && a2);
  EXPECT_GT(*a2 - *a1, 20'000'000'000LL) << "P2 should arrive well after P1";
  EXPECT_GE(ts, *a2);
  EXPECT_LE(ts, *a2 + 30'000'000'000LL);
  // Both scanned the whole area: each reached the last point of its scan before the node's end
  // (together: P1 is paced to the slower P2), and both swept A2 (x 2800..3700,
  // y 500..900) between start and end.
  std::map<std::string, std::int64_t> finished;
  for (const std::string p : {"P1", "P2"}) {
    const auto& last = scan[p]["points"].back();
    int inside = 0;
    for (const auto& l : f.lines) {
      if (l.value("type", "") != "pose" || l["platform"] != p) continue;
      const std::int64_t t = l["t_ns"];
      if (t < ts || t > te) continue;
      const double x = l["pos"][0], y = l["pos"][1];
      inside += x > 2790 && x < 3710 && y > 490 && y < 910;
      if (!finished.count(p) &&
          std::hypot(x - last[0].get<double>(), y - last[1].get<double>()) < 15.0)
        finished[p] = t;
    }
    EXPECT_GT(inside, 100) << p;
    EXPECT_TRUE(finished.count(p)) << p << " did not finish its scan before the node ended";
  }
  // The joint scan is paced to the slower P2 (pace_joint_scan): P1 gets to its last point with
  // it, not a minute before.
  EXPECT_LT(std::llabs(finished["P2"] - finished["P1"]), 5'000'000'000LL)
      << "P1 " << finished["P1"] << " P2 " << finished["P2"];
}

TEST(CoalitionExecution, AMemberLostDuringTheNodeFailsItForAllAndTheRepairReallocatesIt) {
  const auto s = scan_scenario();
  const Flown plain = fly_as_coalition(*s);
  const auto starts = of_type(plain, "node_start", "N1");
  ASSERT_EQ(starts.size(), 1u);
  // P2 crashes 60 s into the joint scan.
  FaultSpec crash;
  crash.kind = FaultKind::kCrash;
  crash.target = "P2";
  crash.time_ns = starts[0]["t_ns"].get<std::int64_t>() - plain.result.start_ns + 60'000'000'000LL;
  const Flown f = fly_as_coalition(*s, std::vector<FaultSpec>{crash});
  const auto ends = of_type(f, "node_end", "N1");
  ASSERT_EQ(ends.size(), 2u);
  // The joint node failed once, for both, naming both; the repair gave it to P1 alone, which
  // did it.
  EXPECT_EQ(ends[0]["status"], "failed");
  EXPECT_EQ(ends[0]["members"], json({"P1", "P2"}));
  EXPECT_EQ(ends[1]["status"], "succeeded");
  EXPECT_EQ(ends[1]["platform"], "P1");
  EXPECT_FALSE(ends[1].contains("members"));
  ASSERT_EQ(f.result.repairs.size(), 1u);
  EXPECT_EQ(f.result.repairs[0].failed_node, "N1");
  ASSERT_EQ(f.result.nodes.size(), 1u);
  EXPECT_TRUE(f.result.nodes[0].members.empty());
  EXPECT_EQ(f.result.nodes[0].platform, "P1");
}

// The paced-scan scenario below: P2 scans at half P1's scan speed with a narrower sensor (more
// lines), and a coalition needs both.
std::unique_ptr<Scenario> paced_scan_scenario() {
  json j = testing::case_study_team({"P1", "P2"}, "coalition-paced-scan", [](json& p) {
    if (p["name"] != "P2") return;
    p["capabilities"].push_back("relay");
    p["scan_speed_mps"] = 3.0;
    p["sensor_footprint_m"] = 45.0;
  });
  j["tst"] = scan_tst(true);
  return scenario_from_json(j, "test.json#", kData);
}

// A joint scan is paced to its slowest member (coalition.cpp, pace_joint_scan): every member
// flies its own pattern, the others slowed so that all parts end together. Alone P2 would end
// minutes after P1. Every member's part ends within a physics step (the executor's tick) of
// the others', and the node lasts what the cost model planned for it (the slowest member's
// duration) within the executor's lateness rule (monitor.cpp: a tenth of the planned
// duration).
TEST(CoalitionExecution, AJointScanIsPacedSoEveryMemberEndsTogether) {
  const auto s = paced_scan_scenario();
  const RunOutput r = run_mission(*s, {});
  ASSERT_EQ(r.allocation.status, delegation::AllocationStatus::kAllocated);
  const tst::NodeId n1 = *s->tst.find("N1");
  ASSERT_EQ(r.allocation.members.at(n1), (std::vector<std::string>{"P1", "P2"}));
  ASSERT_TRUE(r.execution.all_succeeded) << r.printed;
  const NodeOutcome& o = r.execution.nodes.at(0);
  ASSERT_EQ(o.part_end_ns.size(), 2u);
  ASSERT_TRUE(o.actual_ts_ns && o.actual_te_ns && o.planned_ts_ns && o.planned_te_ns);
  const auto tick = static_cast<std::int64_t>(std::llround(s->execution.physics_step_s * 1e9));
  EXPECT_LE(std::abs(o.part_end_ns.at("P1") - o.part_end_ns.at("P2")), tick)
      << "P1 " << o.part_end_ns.at("P1") << " P2 " << o.part_end_ns.at("P2");
  EXPECT_EQ(*o.actual_te_ns, std::max(o.part_end_ns.at("P1"), o.part_end_ns.at("P2")));
  // The cost model's duration of the node: its slowest member's (the plan's te - ts).
  const std::int64_t planned = *o.planned_te_ns - *o.planned_ts_ns;
  const std::int64_t flown = *o.actual_te_ns - *o.actual_ts_ns;
  std::printf("joint scan: planned %.3f s, flown %.3f s, part ends P1 %.3f s P2 %.3f s\n",
              planned / 1e9, flown / 1e9, o.part_end_ns.at("P1") / 1e9,
              o.part_end_ns.at("P2") / 1e9);
  EXPECT_LE(std::abs(flown - planned), planned / 10);
  // Both swept the area at their own spacing: P2's pattern has more lines than P1's.
  std::map<std::string, std::size_t> points;
  std::istringstream in(r.mission_log);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const json l = json::parse(line);
    if (l.value("type", "") == "path" && l.value("node", "") == "N1" &&
        l["t_ns"].get<std::int64_t>() >= r.execution.start_ns + *o.actual_ts_ns)
      points[l["platform"]] = l["points"].size();
  }
  ASSERT_EQ(points.size(), 2u);
  EXPECT_GT(points["P2"], points["P1"]);
}

// A member slowed mid-scan (a `slowed` fault during the joint scan): its rest of the pattern is
// re-issued at the reduced speed and the others are re-paced from where they are
// (coalition.cpp, repace_joint_scan), so the members still end together, within a physics
// step. P2, the slowest, slowed to half its speed a third into the scan: the node lasts about
// t + 2 (D - t), D the cost model's duration of the node (P2's part) and t the fault's time
// into it (the flight is cruise-dominated: half the speed doubles the rest). P1, paced down to
// P2, slowed to 0.7: it can still end with P2 at its own scan speed, so the node's end is the
// cost model's D. Both within the lateness rule (a tenth of D). (Mutation caught: no re-pacing;
// P1 then ends minutes before P2, or P2 before P1.)
TEST(CoalitionExecution, AMemberSlowedMidScanIsRepacedWithTheOthersSoAllEndTogether) {
  const auto s = paced_scan_scenario();
  // The plan: the node's start and the cost model's duration D (the slowest member's part).
  const delegation::AllocationResult a = run_allocation(*s, make_config(*s, {}));
  ASSERT_EQ(a.status, delegation::AllocationStatus::kAllocated);
  const tst::NodeId n1 = *s->tst.find("N1");
  std::int64_t planned_ts = -1, planned = 0;
  for (const auto& sn : a.schedule)
    if (sn.node == n1) {
      planned_ts = sn.start_ns;
      planned = sn.end_ns - sn.start_ns;
    }
  ASSERT_GE(planned_ts, 0);
  const auto tick = static_cast<std::int64_t>(std::llround(s->execution.physics_step_s * 1e9));
  for (const auto& [who, factor] : {std::pair<std::string, double>{"P2", 0.5}, {"P1", 0.7}}) {
    SCOPED_TRACE(who + " slowed to " + std::to_string(factor));
    auto faulty = paced_scan_scenario();
    FaultSpec slowed;
    slowed.kind = FaultKind::kSlowed;
    slowed.target = who;
    slowed.factor = factor;
    slowed.time_ns = planned_ts + planned / 3;  // a third into the scan (it starts on time)
    faulty->faults = {slowed};
    const RunOutput r = run_mission(*faulty, {});
    ASSERT_TRUE(r.execution.all_succeeded) << r.printed;
    ASSERT_EQ(r.execution.faults.size(), 1u);
    const NodeOutcome& o = r.execution.nodes.at(0);
    ASSERT_EQ(o.part_end_ns.size(), 2u);
    ASSERT_TRUE(o.actual_ts_ns && o.actual_te_ns);
    const std::int64_t into = slowed.time_ns - *o.actual_ts_ns;
    ASSERT_GT(into, planned / 4) << "the fault comes well into the scan";
    EXPECT_LE(std::abs(o.part_end_ns.at("P1") - o.part_end_ns.at("P2")), tick)
        << "P1 " << o.part_end_ns.at("P1") << " P2 " << o.part_end_ns.at("P2");
    EXPECT_EQ(*o.actual_te_ns, std::max(o.part_end_ns.at("P1"), o.part_end_ns.at("P2")));
    const std::int64_t flown = *o.actual_te_ns - *o.actual_ts_ns;
    const std::int64_t expected =
        who == "P2" ? into + static_cast<std::int64_t>((planned - into) / factor) : planned;
    std::printf(
        "%s slowed to %.1f at %.3f s into the scan: planned %.3f s, expected %.3f s, "
        "flown %.3f s\n",
        who.c_str(), factor, into / 1e9, planned / 1e9, expected / 1e9, flown / 1e9);
    EXPECT_LE(std::abs(flown - expected), planned / 10);
  }
}

// The whole `tstsim run` of a TST with a coalition node: the allocator makes the coalition
// (P1 and P2 together cover fly-carrier and relay), the verifier passes it, the executor flies
// it as one node on both, and the printed timeline names both members.
TEST(CoalitionExecution, RunAllocatesAndFliesACoalitionNodeEndToEnd) {
  const auto s = scan_scenario(true);
  const RunOutput r = run_mission(*s, {});
  ASSERT_EQ(r.allocation.status, delegation::AllocationStatus::kAllocated);
  const tst::NodeId n1 = *s->tst.find("N1");
  ASSERT_EQ(r.allocation.members.count(n1), 1u);
  EXPECT_EQ(r.allocation.members.at(n1), (std::vector<std::string>{"P1", "P2"}));
  const Verification v = check_allocation(*s, r.allocation);
  EXPECT_TRUE(v.ran && v.verdict.ok()) << v.verdict.text;
  EXPECT_EQ(r.report["members"], json({{"N1", {"P1", "P2"}}}));
  EXPECT_TRUE(r.execution.all_succeeded) << r.printed;
  ASSERT_EQ(r.execution.nodes.size(), 1u);
  EXPECT_EQ(r.execution.nodes[0].members, (std::vector<std::string>{"P1", "P2"}));
  EXPECT_NE(r.printed.find("P1+P2 starts N1 scan-area"), std::string::npos) << r.printed;
  EXPECT_NE(r.printed.find("P1+P2 succeeded N1"), std::string::npos) << r.printed;
}

// A coalition carrier action flown end to end: P1 loads B1 into C1, then flies the carrier to
// carrier-dest with P2 as its escort (a coalition covering fly-carrier and relay), and both
// deliver B1 to S4 (the same coalition). The leader P1 does every cargo operation; P2 flies its
// flights beside it: each of P2's flights of a coalition node ends at that node's place.
TEST(CoalitionExecution, ACoalitionCarrierActionDeliversTheBoxWithTheEscortAlongside) {
  json j = testing::case_study_team({"P1", "P2"}, "coalition-cargo", [](json& p) {
    if (p["name"] == "P2") p["capabilities"].push_back("relay");
  });
  const json escorted = {{"covers", {"fly-carrier", "relay"}}};
  j["tst"] = {
      {"format", "tstsim-tst/1"},
      {"nodes",
       {{{"id", 0}, {"name", "N0"}, {"kind", "sequence"}, {"children", {"N1", "N2", "N3"}}},
        {{"id", 1},
         {"name", "N1"},
         {"kind", "action"},
         {"action", "load-box"},
         {"params",
          {{"from", "depot"}, {"to", "carrier-start"}, {"box", "B1"}, {"carrier", "C1"}}}},
        {{"id", 2},
         {"name", "N2"},
         {"kind", "action"},
         {"action", "fly-carrier"},
         {"capabilities", {"fly"}},
         {"params", {{"from", "carrier-start"}, {"to", "carrier-dest"}, {"carrier", "C1"}}},
         {"coalition", escorted}},
        {{"id", 3},
         {"name", "N3"},
         {"kind", "action"},
         {"action", "unload-deliver"},
         {"params", {{"from", "carrier-dest"}, {"to", "S4"}, {"box", "B1"}, {"carrier", "C1"}}},
         {"coalition", escorted}}}},
      {"constraints", json::array()}};
  const auto s = scenario_from_json(j, "test.json#", kData);
  const RunOutput r = run_mission(*s, {});
  ASSERT_EQ(r.allocation.status, delegation::AllocationStatus::kAllocated);
  const tst::NodeId n2 = *s->tst.find("N2"), n3 = *s->tst.find("N3");
  EXPECT_EQ(r.allocation.members.at(n2), (std::vector<std::string>{"P1", "P2"}));
  EXPECT_EQ(r.allocation.members.at(n3), (std::vector<std::string>{"P1", "P2"}));
  const Verification v = check_allocation(*s, r.allocation);
  EXPECT_TRUE(v.ran && v.verdict.ok()) << v.verdict.text;
  const auto& e = r.execution;
  EXPECT_TRUE(e.all_succeeded) << r.printed;
  EXPECT_EQ(e.custody_violation, "");
  EXPECT_EQ(e.boxes_delivered, (std::vector<std::string>{"B1"}));
  ASSERT_EQ(e.box_final.count("B1"), 1u);
  EXPECT_EQ(e.box_final.at("B1"), "place:S4");
  Flown f;
  std::istringstream lines(r.mission_log);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty()) f.lines.push_back(json::parse(line));
  const std::map<std::string, std::pair<double, double>> place_of = {{"N2", {2250.0, 1750.0}},
                                                                     {"N3", {1850.0, 1050.0}}};
  for (const auto& [node, at] : place_of) {
    const auto starts = of_type(f, "node_start", node), ends = of_type(f, "node_end", node);
    ASSERT_EQ(starts.size(), 1u) << node;
    ASSERT_EQ(ends.size(), 1u) << node;
    EXPECT_EQ(ends[0]["members"], json({"P1", "P2"})) << node;
    EXPECT_EQ(ends[0]["status"], "succeeded") << node;
    const std::int64_t ts = starts[0]["t_ns"], te = ends[0]["t_ns"];
    // The escort flies beside the leader: both get to the node's place at about the same time
    // (P2 on its own would be there minutes before the carrier, in N2).
    std::map<std::string, std::int64_t> arrived;
    for (const auto& l : f.lines) {
      if (l.value("type", "") != "pose" || l["t_ns"].get<std::int64_t>() < ts) continue;
      const std::string p = l["platform"];
      if (!arrived.count(p) && std::hypot(l["pos"][0].get<double>() - at.first,
                                          l["pos"][1].get<double>() - at.second) < 25.0)
        arrived[p] = l["t_ns"];
    }
    ASSERT_EQ(arrived.size(), 2u) << node;
    EXPECT_LT(std::abs(arrived["P2"] - arrived["P1"]), 20'000'000'000LL) << node;
    EXPECT_LE(arrived["P1"], te) << node;
    // During the node each member flew, and its last flight of the node ended at its place.
    for (const std::string p : {"P1", "P2"}) {
      std::optional<json> last;
      for (const auto& l : of_type(f, "path", node)) {
        const std::int64_t t = l["t_ns"];
        if (l["platform"] == p && t >= ts && t <= te) last = l;
      }
      ASSERT_TRUE(last.has_value()) << p << " flew no path during " << node;
      const auto& end = (*last)["points"].back();
      EXPECT_LT(std::hypot(end[0].get<double>() - at.first, end[1].get<double>() - at.second), 30.0)
          << p << "'s flight of " << node << " ends at " << end;
    }
  }
  // The cargo operations of N3 are the leader's: during it, B1 is in P1's hands only (N1, a
  // load-box of one platform, is whoever won it).
  const auto n3_start = of_type(f, "node_start", "N3"), n3_end = of_type(f, "node_end", "N3");
  const std::int64_t ts3 = n3_start.at(0)["t_ns"], te3 = n3_end.at(0)["t_ns"];
  int held = 0;
  for (const auto& l : f.lines) {
    if (l.value("type", "") != "custody" || l.value("box", "") != "B1") continue;
    const std::int64_t t = l["t_ns"];
    if (t < ts3 || t > te3 || l["kind"] != "platform") continue;
    EXPECT_EQ(l["where"], "P1") << l;
    ++held;
  }
  EXPECT_EQ(held, 1);
}

}  // namespace
}  // namespace tstsim::scenarios::coalition_execution_test
