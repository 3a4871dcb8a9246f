// Tests of scenarios/execution/ (execute.h, mission.h): executing allocated missions in the
// physics-backed DES. The two-box scenario (the case-study world, two deliver-box nodes) keeps the
// heavy parts short under ASan; the full case study runs once fault-free and once with a crash.
#include "scenarios/execution/mission.h"
#include "tests/scenarios/case_study_team.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>

#include <gtest/gtest.h>

#include "carrier/custody.h"
#include "common/error.h"
#include "common/mission_log_lines.h"
#include "scenarios/report/mission_log_writer.h"
#include "scenarios/report/mission_text.h"
#include "scenarios/runner.h"

namespace tstsim::scenarios {
namespace {
using nlohmann::json;

const std::string kData = std::string(TSTSIM_SOURCE_DIR) + "/scenarios/data";

json case_study_json() {
  std::ifstream f(kData + "/case-study.json");
  return json::parse(f);
}

// Two boxes delivered straight from the depot by P1 and P2 (no operator steps).
json two_box_json() {
  json j = testing::case_study_team({"P1", "P2"}, "two-box");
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
              {"constraints", json::array()}};
  return j;
}

std::unique_ptr<Scenario> load(const json& j) { return scenario_from_json(j, "test.json#", kData); }

FaultSpec fault(const std::string& kind, const std::string& target, std::int64_t time_ns,
                std::int64_t duration_ns = 0, double factor = 1.0) {
  FaultSpec f;
  const auto k = fault_kind_from_string(kind);
  if (!k) ADD_FAILURE() << "no fault kind " << kind;
  f.kind = k.value_or(FaultKind::kCrash);
  f.target = target;
  f.time_ns = time_ns;
  f.duration_ns = duration_ns;
  f.factor = factor;
  return f;
}

// An oracle independent of the ledger's own check: every box is physically where its custody
// says (near its place, on its platform's hook, in its carrier), counted once.
struct CustodyOracle {
  std::uint64_t steps = 0;
  std::string first_failure;
  void check(const carrier::CustodyLedger& l, std::int64_t t) {
    ++steps;
    if (!first_failure.empty()) return;
    std::set<std::string> seen;
    for (const auto& b : l.boxes()) {
      if (!seen.insert(b).second) first_failure = "box listed twice: " + b;
      const auto w = l.where(b);
      if (!w) {
        first_failure = "box nowhere: " + b + " at " + std::to_string(t);
        continue;
      }
      if (w->kind == carrier::Location::Kind::kSlot && !l.box_in_slot(w->holder, w->slot)) {
        first_failure = "slot table disagrees for " + b;
      }
      if (w->kind == carrier::Location::Kind::kPlatform) {
        const auto on = l.boxes_on(w->holder);
        if (std::find(on.begin(), on.end(), b) == on.end())
          first_failure = "hook disagrees for " + b;
      }
    }
  }
};

// A scenario loaded once for a whole suite (loading builds the terrain and the roadmap).
template <json (*Make)()>
class SharedScenario : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { scenario_ = load(Make()).release(); }
  static void TearDownTestSuite() {
    delete scenario_;
    scenario_ = nullptr;
  }
  static inline Scenario* scenario_ = nullptr;
};

// A run with the custody ledger checked every step and the independent oracle beside it.
RunOutput run_with_oracle(const Scenario& s, CustodyOracle& oracle) {
  RunOptions o;
  o.check_custody_every_step = true;
  o.on_step = [&](const carrier::CustodyLedger& l, std::int64_t t) { oracle.check(l, t); };
  return run_mission(s, o);
}

using TwoBox = SharedScenario<two_box_json>;

TEST_F(TwoBox, DeliversBothBoxesWithCustodyCheckedEveryStep) {
  CustodyOracle oracle;
  const RunOutput r = run_with_oracle(*scenario_, oracle);
  ASSERT_EQ(r.allocation.status, delegation::AllocationStatus::kAllocated);
  const auto& e = r.execution;
  EXPECT_TRUE(e.completed);
  EXPECT_TRUE(e.all_succeeded);
  EXPECT_EQ(e.boxes_delivered, (std::vector<std::string>{"B1", "B2"}));
  EXPECT_TRUE(e.boxes_lost.empty());
  EXPECT_EQ(e.box_final.at("B1"), "place:S4");
  EXPECT_EQ(e.box_final.at("B2"), "place:S1");
  // Every physics step was checked, by the ledger and by the oracle.
  EXPECT_GT(e.physics_steps, 50'000);
  EXPECT_EQ(e.custody_checks, static_cast<std::uint64_t>(e.physics_steps));
  EXPECT_EQ(oracle.steps, static_cast<std::uint64_t>(e.physics_steps));
  EXPECT_EQ(e.custody_violation, "");
  EXPECT_EQ(oracle.first_failure, "");
  // Each node starts no earlier than planned and ends after it starts.
  for (const auto& n : e.nodes) {
    ASSERT_TRUE(n.actual_ts_ns && n.actual_te_ns && n.planned_ts_ns) << n.name;
    EXPECT_GE(*n.actual_ts_ns, *n.planned_ts_ns) << n.name;
    EXPECT_GT(*n.actual_te_ns, *n.actual_ts_ns) << n.name;
  }
  // No terrain contact; the legs keep well clear of the ground.
  ASSERT_FALSE(e.legs.empty());
  for (const auto& l : e.legs) EXPECT_GT(l.min_clearance_m, 2.0) << l.platform << " " << l.node;
  // The log has the expected kinds of lines.
  const auto lines = parse_mission_log_lines(r.mission_log, "mission.jsonl");
  std::map<std::string, int> types;
  for (const auto& l : lines) ++types[l["type"].get<std::string>()];
  EXPECT_EQ(lines.front()["type"], "header");
  EXPECT_EQ(lines.back()["type"], "summary");
  EXPECT_EQ(types["node_start"], 2);
  EXPECT_EQ(types["node_end"], 2);
  EXPECT_GE(types["custody"], 4);  // added, picked, delivered (x2)
  EXPECT_GT(types["pose"], 100);
  EXPECT_GT(types["message"], 0);
  // Time order.
  for (std::size_t i = 1; i < lines.size(); ++i)
    ASSERT_LE(lines[i - 1]["t_ns"].get<std::int64_t>(), lines[i]["t_ns"].get<std::int64_t>()) << i;
}

TEST_F(TwoBox, SameSeedGivesByteIdenticalLogAndReplayPrintsTheSame) {
  const RunOutput a = run_mission(*scenario_, {});
  const RunOutput b = run_mission(*scenario_, {});
  EXPECT_EQ(a.mission_log, b.mission_log);
  EXPECT_EQ(a.printed, b.printed);
  EXPECT_EQ(mission_text(parse_mission_log_lines(a.mission_log, "m")), a.printed);
  // Through a file, as `tstsim replay` reads it.
  const auto dir = std::filesystem::temp_directory_path() / "tstsim_exec_test";
  std::filesystem::create_directories(dir);
  write_file_atomic((dir / "mission.jsonl").string(), a.mission_log);
  EXPECT_EQ(mission_text(read_mission_log_lines_file((dir / "mission.jsonl").string())), a.printed);
  EXPECT_NE(a.printed.find("execution: succeeded"), std::string::npos) << a.printed;
}

// execution.log_level (issue 15): "events" is the "full" log with exactly its pose and
// carrier_pose lines removed (same simulation, same bytes otherwise), "none" keeps no log, and
// all three print the same mission text (replay reads no samples).
TEST_F(TwoBox, LogLevelsEventsIsFullWithoutSamplesAndNoneKeepsNoLog) {
  RunOptions o;
  o.log_level = LogLevel::kFull;
  const RunOutput full = run_mission(*scenario_, o);
  o.log_level = LogLevel::kEvents;
  const RunOutput events = run_mission(*scenario_, o);
  o.log_level = LogLevel::kNone;
  const RunOutput none = run_mission(*scenario_, o);
  // The full log with its sample lines filtered out, line by line (an independent filter on the
  // parsed type, not the writer's flag).
  std::string filtered;
  std::size_t samples = 0, at = 0;
  while (at < full.mission_log.size()) {
    const std::size_t nl = full.mission_log.find('\n', at);
    ASSERT_NE(nl, std::string::npos);
    const std::string line = full.mission_log.substr(at, nl + 1 - at);
    const std::string type = json::parse(line)["type"].get<std::string>();
    if (type == "pose" || type == "carrier_pose") {
      ++samples;
    } else {
      filtered += line;
    }
    at = nl + 1;
  }
  EXPECT_GT(samples, 100u);
  EXPECT_EQ(events.mission_log, filtered);
  EXPECT_EQ(events.log_level, LogLevel::kEvents);
  EXPECT_TRUE(none.mission_log.empty());
  EXPECT_EQ(events.printed, full.printed);
  EXPECT_EQ(none.printed, full.printed);
  EXPECT_EQ(mission_text(parse_mission_log_lines(events.mission_log, "m")), full.printed);
  EXPECT_EQ(none.execution.physics_steps, full.execution.physics_steps);
  EXPECT_EQ(none.execution.makespan_ns, full.execution.makespan_ns);
  // The scenario's own setting is the default.
  json j = two_box_json();
  j["execution"]["log_level"] = "events";
  const RunOutput from_scenario = run_mission(*load(j), {});
  EXPECT_EQ(from_scenario.mission_log, events.mission_log);
}

TEST_F(TwoBox, CrashWithABoxOnBoardLosesItAndReportsTheNodeImpossible) {
  // Find when P1 has its box on the hook, then crash it then.
  const RunOutput plain = run_mission(*scenario_, {});
  std::string p1_node;
  std::int64_t start = 0;
  for (const auto& n : plain.execution.nodes)
    if (n.platform == "P1") {
      p1_node = n.name;
      start = *n.actual_ts_ns;
    }
  ASSERT_FALSE(p1_node.empty());
  const FaultSpec crash =
      fault("crash", "P1", start + 60'000'000'000);  // after the 30 s pick-up: box on board
  RunOptions o;
  o.faults = std::vector<FaultSpec>{crash};
  o.check_custody_every_step = true;
  const RunOutput r = run_mission(*scenario_, o);
  const auto& e = r.execution;
  EXPECT_TRUE(e.completed);
  EXPECT_FALSE(e.all_succeeded);
  ASSERT_EQ(e.boxes_lost.size(), 1u);
  EXPECT_EQ(e.boxes_delivered.size(), 1u);
  EXPECT_EQ(e.custody_violation, "");
  ASSERT_EQ(e.repairs.size(), 1u);
  const auto& rep = e.repairs[0];
  EXPECT_EQ(rep.failed_node, p1_node);
  EXPECT_EQ(rep.lost_boxes, e.boxes_lost);
  // The failed node is reported with its reason: the box went down with P1.
  bool reported = false;
  for (const auto& [node, why] : rep.impossible)
    if (node == p1_node && why.find("lost") != std::string::npos) reported = true;
  EXPECT_TRUE(reported);
  // The log says so too.
  EXPECT_NE(r.mission_log.find("\"type\":\"repair\""), std::string::npos);
  EXPECT_NE(r.mission_log.find("\"kind\":\"lost\""), std::string::npos);
}

TEST_F(TwoBox, CrashBeforePickupReallocatesTheNodeToTheSurvivor) {
  const FaultSpec crash =
      fault("crash", "P2", 10'000'000'000);  // spooling up / taking off: holds nothing
  RunOptions o;
  o.faults = std::vector<FaultSpec>{crash};
  o.check_custody_every_step = true;
  const RunOutput r = run_mission(*scenario_, o);
  const auto& e = r.execution;
  EXPECT_TRUE(e.completed);
  EXPECT_TRUE(e.boxes_lost.empty());
  EXPECT_EQ(e.boxes_delivered, (std::vector<std::string>{"B1", "B2"}));
  ASSERT_GE(e.repairs.size(), 1u);
  ASSERT_FALSE(e.repairs[0].reallocated.empty());
  for (const auto& [node, platform] : e.repairs[0].reallocated) EXPECT_EQ(platform, "P1");
  EXPECT_EQ(e.custody_violation, "");
}

TEST_F(TwoBox, RepairOverLossyLinksStillReallocates) {
  // Every link loses 30% of its messages from the start; P2 crashes before its pick-up. The
  // repair's protocol messages are lost too and re-sent by its transport.
  const FaultSpec loss = fault("message-loss", "*", 0, 0, 0.3);
  const FaultSpec crash = fault("crash", "P2", 10'000'000'000);
  RunOptions o;
  o.faults = std::vector<FaultSpec>{loss, crash};
  const RunOutput r = run_mission(*scenario_, o);
  const auto& e = r.execution;
  EXPECT_TRUE(e.completed) << r.printed;
  EXPECT_EQ(e.boxes_delivered, (std::vector<std::string>{"B1", "B2"})) << r.printed;
  ASSERT_GE(e.repairs.size(), 1u);
  ASSERT_FALSE(e.repairs[0].reallocated.empty());
  for (const auto& [node, platform] : e.repairs[0].reallocated) EXPECT_EQ(platform, "P1");
  int protocol_drops = 0;
  for (const auto& l : parse_mission_log_lines(r.mission_log, "m")) {
    if (l["type"] != "message" || l.value("event", "") != "drop") continue;
    const std::string c = l.value("category", "");
    if (c == "auction" || c == "delegation" || c == "constraint") ++protocol_drops;
  }
  EXPECT_GT(protocol_drops, 0);
}

TEST_F(TwoBox, SlowedPlatformIsLateAndMonitored) {
  const FaultSpec slow = fault("slowed", "P1", 0, 0, 0.4);
  RunOptions o;
  o.faults = std::vector<FaultSpec>{slow};
  const RunOutput r = run_mission(*scenario_, o);
  const auto& e = r.execution;
  EXPECT_TRUE(e.all_succeeded);
  EXPECT_FALSE(e.execution_errors.empty());
  bool late = false;
  for (const auto& x : e.execution_errors) late = late || x.find("late") != std::string::npos;
  EXPECT_TRUE(late);
}

TEST_F(TwoBox, PartitionDelaysNothingWithoutCrossPlatformPrecedence) {
  const FaultSpec part = fault("partition", "P1-P2", 0, 120'000'000'000);
  RunOptions o;
  o.faults = std::vector<FaultSpec>{part};
  const RunOutput r = run_mission(*scenario_, o);
  EXPECT_TRUE(r.execution.all_succeeded);
  EXPECT_EQ(r.execution.faults.size(), 1u);
  // Execution messages crossing the partition were dropped and re-sent.
  EXPECT_NE(r.mission_log.find("\"category\":\"execution\""), std::string::npos);
  EXPECT_NE(r.mission_log.find("\"event\":\"drop\""), std::string::npos);
}

TEST_F(TwoBox, GustPushesTheHelicoptersYetBothBoxesArrive) {
  const RunOutput calm = run_mission(*scenario_, {});
  const FaultSpec gust = fault("gust", "*", 30'000'000'000, 240'000'000'000, 9.0);  // m/s, along +x
  RunOptions o;
  o.faults = std::vector<FaultSpec>{gust};
  const RunOutput r = run_mission(*scenario_, o);
  const auto& e = r.execution;
  EXPECT_TRUE(e.all_succeeded) << r.printed;
  ASSERT_EQ(e.faults.size(), 1u);
  EXPECT_EQ(e.faults[0].kind, FaultKind::kGust);
  EXPECT_EQ(e.custody_violation, "");
  // The gust acted: during it the helicopters are pushed off the calm run's track (the
  // controller leans into the wind and pulls them back), yet every leg stays clear of the
  // ground and keeps to the model's time within 10%.
  std::map<std::pair<std::int64_t, std::string>, std::array<double, 3>> calm_pos;
  for (const auto& l : parse_mission_log_lines(calm.mission_log, "calm"))
    if (l["type"] == "pose")
      calm_pos[{l["t_ns"].get<std::int64_t>(), l["platform"].get<std::string>()}] = {
          l["pos"][0].get<double>(), l["pos"][1].get<double>(), l["pos"][2].get<double>()};
  double largest = 0, during = 0;
  for (const auto& l : parse_mission_log_lines(r.mission_log, "gust")) {
    if (l["type"] != "pose") continue;
    const auto t = l["t_ns"].get<std::int64_t>();
    auto it = calm_pos.find({t, l["platform"].get<std::string>()});
    if (it == calm_pos.end()) continue;
    const double d = std::hypot(l["pos"][0].get<double>() - it->second[0],
                                l["pos"][1].get<double>() - it->second[1]);
    largest = std::max(largest, d);
    const std::int64_t rel_t = t - e.start_ns;
    if (rel_t > gust.time_ns && rel_t < gust.time_ns + gust.duration_ns)
      during = std::max(during, d);
  }
  std::printf("gust: largest deviation from the calm run %.2f m (%.2f m during the gust)\n",
              largest, during);
  EXPECT_GT(during, 0.2) << "the gust moved nobody";
  EXPECT_LT(largest, 25.0) << "a helicopter was blown off its path";
  ASSERT_EQ(e.legs.size(), calm.execution.legs.size());
  for (const auto& l : e.legs) {
    EXPECT_GT(l.min_clearance_m, 2.0) << l.node;
    EXPECT_NEAR(l.flown_s, l.predicted_motion_s, 0.10 * l.predicted_motion_s) << l.node;
  }
  EXPECT_NE(r.mission_log, calm.mission_log);
}

TEST(Execution, ScanAreaIsFlownOverTheArea) {
  json j = two_box_json();
  j["name"] = "scan";
  j["tst"]["nodes"][1] = {{"id", 1},
                          {"name", "N1"},
                          {"kind", "action"},
                          {"action", "scan-area"},
                          {"params", {{"area", "A2"}}}};
  const auto sc = load(j);
  const RunOutput r = run_mission(*sc, {});
  const auto& e = r.execution;
  ASSERT_EQ(r.allocation.status, delegation::AllocationStatus::kAllocated);
  EXPECT_TRUE(e.all_succeeded) << r.printed;
  const NodeOutcome* scan = nullptr;
  for (const auto& n : e.nodes)
    if (n.name == "N1") scan = &n;
  ASSERT_NE(scan, nullptr);
  EXPECT_EQ(scan->action, "scan-area");
  ASSERT_TRUE(scan->actual_ts_ns && scan->actual_te_ns && scan->planned_ts_ns &&
              scan->planned_te_ns);
  // Flown scan time within 15% of the cost model's estimate.
  const double planned = static_cast<double>(*scan->planned_te_ns - *scan->planned_ts_ns);
  const double flown = static_cast<double>(*scan->actual_te_ns - *scan->actual_ts_ns);
  EXPECT_NEAR(flown, planned, 0.15 * planned);
  bool typed = false;
  for (const auto& a : e.action_errors) typed = typed || a.action == "scan-area";
  EXPECT_TRUE(typed);
  // While scanning, the platform's pose samples sweep the area A2 (x 2800..3700, y 500..900):
  // most are inside it, and they cover most of its width.
  const auto lines = parse_mission_log_lines(r.mission_log, "mission.jsonl");
  int inside = 0, total = 0;
  double xmin = 1e9, xmax = -1e9;
  const std::int64_t t0 = e.start_ns;
  for (const auto& l : lines) {
    if (l["type"] != "pose" || l["platform"] != scan->platform) continue;
    const std::int64_t t = l["t_ns"].get<std::int64_t>() - t0;
    if (t < *scan->actual_ts_ns || t > *scan->actual_te_ns) continue;
    const double x = l["pos"][0].get<double>(), y = l["pos"][1].get<double>();
    ++total;
    if (x > 2790 && x < 3710 && y > 490 && y < 910) {
      ++inside;
      xmin = std::min(xmin, x);
      xmax = std::max(xmax, x);
    }
  }
  ASSERT_GT(total, 100);
  EXPECT_GT(inside, total * 7 / 10);
  EXPECT_GT(xmax - xmin, 0.8 * 900.0);
}

// The full case study: the operator script (deadline 30 min, borrow P3, reject, approve), then
// the whole mission in physics. Slow under sanitizers (~900k steps x 3 helicopters).
using CaseStudy = SharedScenario<case_study_json>;

TEST_F(CaseStudy, FaultFreeDeliversAllFiveBoxesAndTheModelPredictsTheLegs) {
  CustodyOracle oracle;
  const RunOutput r = run_with_oracle(*scenario_, oracle);
  ASSERT_EQ(r.allocation.status, delegation::AllocationStatus::kAllocated);
  const auto& e = r.execution;
  EXPECT_TRUE(e.all_succeeded) << r.printed;
  EXPECT_EQ(e.boxes_delivered, (std::vector<std::string>{"B1", "B2", "B3", "B4", "B5"}));
  EXPECT_EQ(e.custody_violation, "");
  EXPECT_EQ(oracle.first_failure, "");
  EXPECT_EQ(oracle.steps, static_cast<std::uint64_t>(e.physics_steps));
  // Flown leg times within +-10% of the cost model's prediction, empty, with a box and with the
  // carrier; no terrain contact.
  std::set<std::string> loads;
  for (const auto& l : e.legs) {
    loads.insert(l.load);
    ASSERT_GT(l.predicted_motion_s, 0) << l.node;
    EXPECT_NEAR(l.flown_s, l.predicted_motion_s, 0.10 * l.predicted_motion_s)
        << l.platform << " " << l.node << " " << l.load;
    EXPECT_GT(l.min_clearance_m, 2.0) << l.platform << " " << l.node;
  }
  EXPECT_EQ(loads, (std::set<std::string>{"box", "carrier", "empty"}));
  EXPECT_TRUE(e.repairs.empty());
}

TEST_F(CaseStudy, CrashMidMissionIsRepaired) {
  // P2 crashes ten minutes in; whatever it held is lost, the rest is re-allocated.
  const FaultSpec crash = fault("crash", "P2", 600'000'000'000);
  RunOptions o;
  o.faults = std::vector<FaultSpec>{crash};
  o.check_custody_every_step = true;
  const RunOutput r = run_mission(*scenario_, o);
  const auto& e = r.execution;
  EXPECT_TRUE(e.completed) << r.printed;
  ASSERT_GE(e.repairs.size(), 1u) << r.printed;
  EXPECT_EQ(e.custody_violation, "");
  // Every box is accounted for: delivered, or lost with a reason in the repair.
  EXPECT_EQ(e.boxes_delivered.size() + e.boxes_lost.size(), 5u) << r.printed;
  for (const auto& b : e.boxes_lost) {
    bool explained = false;
    for (const auto& rep : e.repairs)
      explained = explained || std::find(rep.lost_boxes.begin(), rep.lost_boxes.end(), b) !=
                                   rep.lost_boxes.end();
    EXPECT_TRUE(explained) << b;
  }
  // Every node not succeeded says why.
  for (const auto& n : e.nodes) {
    if (n.status != tst::NodeStatus::kSucceeded) {
      EXPECT_FALSE(n.reason.empty()) << n.name;
    }
  }
  // The record keeps the repair on the node the crashed platform was doing or heading for.
  const auto failed = scenario_->tst.find(e.repairs[0].failed_node);
  ASSERT_TRUE(failed.has_value());
  const auto* entry = e.record.find(*failed);
  ASSERT_NE(entry, nullptr);
  bool has_repair = false;
  for (const auto& h : entry->history)
    has_repair = has_repair || h.kind == tst::ExecutionEvent::Kind::kRepair;
  EXPECT_TRUE(has_repair);
  // The crashed platform is out of every later node.
  for (const auto& n : e.nodes) {
    if (n.actual_ts_ns && *n.actual_ts_ns > crash.time_ns) {
      EXPECT_NE(n.platform, "P2") << n.name;
    }
  }
}

TEST_F(CaseStudy, RepairRunsAmongThePlatformsInRadioContact) {
  // P2 crashes ten minutes in while P1 (flying the carrier) has lost its radio: the repair can
  // only involve P3. P1 cannot hear of it and keeps its own plan (N9, N10 stay with it).
  const FaultSpec crash = fault("crash", "P2", 600'000'000'000);
  const FaultSpec radio =
      fault("radio-loss", "P1", 550'000'000'000, 560'000'000'000);  // back before the carrier lands
  RunOptions o;
  o.faults = std::vector<FaultSpec>{radio, crash};
  const RunOutput r = run_mission(*scenario_, o);
  const auto& e = r.execution;
  ASSERT_GE(e.repairs.size(), 1u) << r.printed;
  const auto& rep = e.repairs[0];
  EXPECT_NE(rep.text.find("P1 out of radio contact"), std::string::npos) << rep.text;
  ASSERT_FALSE(rep.reallocated.empty()) << r.printed;
  for (const auto& [node, platform] : rep.reallocated) EXPECT_EQ(platform, "P3") << node;
  // What P1 had planned, it did.
  std::set<std::string> p1_planned;
  for (const auto& [node, platform] : r.allocation.allocation)
    if (platform == "P1" && scenario_->tst.node(node).kind == tst::NodeKind::kAction)
      p1_planned.insert(scenario_->tst.node(node).name);
  for (const auto& n : e.nodes)
    if (p1_planned.count(n.name)) {
      EXPECT_EQ(n.platform, "P1") << n.name;
      EXPECT_EQ(n.status, tst::NodeStatus::kSucceeded) << n.name;
    }
  EXPECT_EQ(e.custody_violation, "");
  EXPECT_EQ(e.boxes_delivered.size() + e.boxes_lost.size(), 5u) << r.printed;
}

// One call of the repair's re-allocation, as the executor made it.
struct ReallocateCall {
  tst::Tst tst;
  std::map<tst::NodeId, delegation::FixedNode> fixed;
  des::Time now;
  std::vector<delegation::TeamMember> team;
  std::vector<delegation::OperatorSpec> operators;
  delegation::AllocationConfig config;
};

TEST_F(CaseStudy, RepairApproachesAreComparedOnTheSameProblem) {
  // P2 crashes 8 minutes in (doing N6). In place keeps what P1 and P3 hold and auctions P2's
  // nodes; from scratch auctions every node not started. Each records what the other would
  // have given (computed aside) and the brute-force optimum of the remaining problem.
  const FaultSpec crash = fault("crash", "P2", 480'000'000'000);
  std::map<RepairMode, RunOutput> runs;
  std::vector<ReallocateCall> calls;  // of the from-scratch run, in order
  for (const RepairMode m : {RepairMode::kFromScratch, RepairMode::kInPlace}) {
    RunOptions o;
    o.faults = std::vector<FaultSpec>{crash};
    o.check_custody_every_step = false;
    o.repair = m;
    if (m == RepairMode::kFromScratch)
      o.reallocate = [&calls](des::Simulator& sim, des::Network& net, const tst::Tst& t,
                              const std::map<tst::NodeId, delegation::FixedNode>& fixed,
                              des::Time now, const std::vector<delegation::TeamMember>& team,
                              const std::vector<delegation::OperatorSpec>& ops,
                              const vehicles::CostModel& cost,
                              const delegation::AllocationConfig& cfg) {
        calls.push_back({t, fixed, now, team, ops, cfg});
        return delegation::reallocate(sim, net, t, fixed, now, team, ops, cost, cfg);
      };
    runs.emplace(m, run_mission(*scenario_, o));
  }
  const RunOutput& fs = runs.at(RepairMode::kFromScratch);
  const RunOutput& ip = runs.at(RepairMode::kInPlace);
  ASSERT_EQ(fs.execution.repairs.size(), 1u) << fs.printed;
  ASSERT_EQ(ip.execution.repairs.size(), 1u) << ip.printed;
  const RepairOutcome& a = fs.execution.repairs[0];
  const RepairOutcome& b = ip.execution.repairs[0];
  EXPECT_EQ(a.mode, RepairMode::kFromScratch);
  EXPECT_EQ(b.mode, RepairMode::kInPlace);
  EXPECT_FALSE(b.fell_back);
  ASSERT_TRUE(a.makespan_s && a.other_makespan_s && a.optimum_s && a.regret_s);
  ASSERT_TRUE(b.makespan_s && b.other_makespan_s && b.optimum_s && b.regret_s);
  // The approaches differ here, and each one's counterfactual is what the other really gave.
  EXPECT_GT(std::abs(*a.makespan_s - *b.makespan_s), 1.0);
  EXPECT_NEAR(*a.other_makespan_s, *b.makespan_s, 1e-6);
  EXPECT_NEAR(*b.other_makespan_s, *a.makespan_s, 1e-6);
  // In place, every node not started that a live platform held stays with it.
  std::map<std::string, std::string> before;
  for (const auto& [n, p] : fs.allocation.allocation) before[scenario_->tst.node(n).name] = p;
  int kept = 0;
  for (const auto& [node, platform] : b.reallocated) {
    if (node == b.failed_node || before.at(node) == "P2") continue;
    EXPECT_EQ(platform, before.at(node)) << node;
    ++kept;
  }
  EXPECT_GT(kept, 0);
  // Both answer the same remaining problem: one optimum, no answer below it.
  EXPECT_NEAR(*a.optimum_s, *b.optimum_s, 1e-9);
  EXPECT_LE(*a.optimum_s, *a.makespan_s + 1e-9);
  EXPECT_LE(*b.optimum_s, *b.makespan_s + 1e-9);
  EXPECT_NEAR(*a.regret_s, *a.makespan_s - *a.optimum_s, 1e-9);
  // The optimum (verify's brute force) agrees with the allocator's exhaustive search on the
  // problem the executor posed: its first re-allocation keeps the operator's deadline; when no
  // allocation meets it (the text says so), the second one, without it, answered.
  const std::size_t k = a.text.find("deadline dropped") == std::string::npos ? 0 : 1;
  ASSERT_GT(calls.size(), k);
  ReallocateCall c = calls[k];
  c.config.strategy = delegation::Strategy::kExhaustive;
  des::Simulator sim;
  des::Network net(sim, des::RandomStream::derive(7, "oracle"), c.config.link);
  const delegation::AllocationResult best = delegation::reallocate(
      sim, net, c.tst, c.fixed, c.now, c.team, c.operators, *scenario_->cost_model, c.config);
  ASSERT_EQ(best.status, delegation::AllocationStatus::kAllocated);
  EXPECT_NEAR(static_cast<double>(best.makespan_ns) * 1e-9, *a.optimum_s, 1e-6);
}

TEST(ExecutionResult, AMissionThatDidNotCompleteHasNotMetItsDeadline) {
  // Issue 18: an incomplete run (stopped by the simulation cap) or one with failed nodes
  // reported met_deadline true next to a "deadline passed" error.
  ExecutionResult e;
  e.deadline_ns = 1800 * 1'000'000'000LL;
  e.makespan_ns = 600 * 1'000'000'000LL;  // early: only the outcome can miss the deadline
  e.completed = false;
  e.stop_reason = "stopped by the simulation cap (14400.0s of mission time) with nodes left undone";
  e.undone = {"N3 (pending)", "N4 (running)"};
  std::string why;
  ASSERT_TRUE(e.met_deadline(&why).has_value());
  EXPECT_FALSE(*e.met_deadline(&why));
  EXPECT_NE(why.find("did not complete"), std::string::npos) << why;
  const auto j = e.to_json(false);
  EXPECT_EQ(j["status"], "incomplete");
  EXPECT_EQ(j["met_deadline"], false);
  EXPECT_EQ(j["stopped"]["undone"].size(), 2u);
  EXPECT_NE(j["stopped"]["reason"].get<std::string>().find("simulation cap"), std::string::npos);

  e.completed = true;
  e.all_succeeded = false;
  NodeOutcome n;
  n.name = "N3";
  n.status = tst::NodeStatus::kFailed;
  e.nodes = {n};
  EXPECT_FALSE(*e.met_deadline(&why));
  EXPECT_NE(why.find("N3 failed"), std::string::npos) << why;

  e.all_succeeded = true;
  e.nodes.clear();
  EXPECT_TRUE(*e.met_deadline(&why));
  e.makespan_ns = 1801 * 1'000'000'000LL;
  EXPECT_FALSE(*e.met_deadline(&why));
  e.deadline_ns.reset();
  EXPECT_FALSE(e.met_deadline(&why).has_value());
}

}  // namespace
}  // namespace tstsim::scenarios
