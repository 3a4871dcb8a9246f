// Tests of scenarios/scenario.h: loading, located errors, the generator's shapes.
#include "scenarios/scenario.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "common/error.h"
#include "delegation/guarantee.h"
#include "scenarios/logistics.h"
#include "scenarios/runner.h"
#include "scenarios/scenario_check.h"

namespace tstsim::scenarios {
namespace {
using nlohmann::json;

const std::string kData = std::string(TSTSIM_SOURCE_DIR) + "/scenarios/data";

json small_table_scenario() {
  LogisticsSpec spec;
  spec.boxes = 5;
  spec.platforms = 2;
  return make_logistics_scenario(spec);
}

// The error thrown for a document, as "where" and "what".
std::pair<std::string, std::string> error_of(const json& doc) {
  try {
    (void)scenario_from_json(doc, "s.json#", "");
  } catch (const InputError& e) {
    return {e.where(), e.detail()};
  }
  return {"", "no error"};
}

TEST(Scenario, CaseStudyParsesWithoutBuildingTheWorld) {
  auto s = load_scenario(kData + "/case-study.json", {.build_world = false});
  EXPECT_EQ(s->name, "case-study");
  EXPECT_EQ(s->tst.size(), 14u);
  ASSERT_EQ(s->fleet.size(), 4u);
  EXPECT_FALSE(s->find_platform("P4")->available);
  EXPECT_TRUE(s->find_platform("P1")->model.has("fly-carrier"));
  EXPECT_FALSE(s->find_platform("P2")->model.has("fly-carrier"));
  ASSERT_NE(s->find_operator("OP1"), nullptr);
  EXPECT_EQ(s->find_operator("OP1")->platforms, (std::vector<std::string>{"P1", "P2"}));
  EXPECT_EQ(s->mission_operator, "OP1");
  const auto& script = s->find_operator("OP1")->script;
  ASSERT_EQ(script.size(), 4u);
  EXPECT_EQ(script[0].kind, delegation::OperatorScriptStep::Kind::kAddDeadline);
  EXPECT_EQ(script[0].deadline_ns, 30LL * 60 * 1'000'000'000);
  EXPECT_EQ(script[1].platform, "P3");
  EXPECT_EQ(s->link.base_latency, des::Time::ms(20));
}

TEST(Scenario, RepairModeDefaultsToFromScratch) {
  json d = small_table_scenario();
  EXPECT_EQ(scenario_from_json(d, "s.json#", "")->execution.repair, RepairMode::kFromScratch);
  d["execution"] = {{"repair", "in-place"}};
  EXPECT_EQ(scenario_from_json(d, "s.json#", "")->execution.repair, RepairMode::kInPlace);
}

TEST(Scenario, GeneratedLogisticsHasThePapersSizes) {
  EXPECT_EQ(logistics_node_count(5), 14);
  EXPECT_EQ(logistics_node_count(17), 50);
  for (int boxes : {1, 4, 5, 9, 17}) {
    LogisticsSpec spec;
    spec.boxes = boxes;
    spec.platforms = 3;
    auto s = scenario_from_json(make_logistics_scenario(spec), "g#", "");
    EXPECT_EQ(static_cast<int>(s->tst.size()), logistics_node_count(boxes)) << boxes;
    EXPECT_EQ(s->fleet.size(), 3u);
    ASSERT_NE(s->cost_model, nullptr);
  }
}

TEST(Scenario, GeneratorIsDeterministicAndSeeded) {
  LogisticsSpec a;
  a.boxes = 9;
  a.platforms = 4;
  LogisticsSpec b = a;
  EXPECT_EQ(make_logistics_scenario(a).dump(), make_logistics_scenario(b).dump());
  b.seed = 2;
  EXPECT_NE(make_logistics_scenario(a).dump(), make_logistics_scenario(b).dump());
}

TEST(Scenario, LocatedErrors) {
  {
    json d = small_table_scenario();
    d.erase("fleet");
    EXPECT_EQ(error_of(d).first, "s.json#");
    EXPECT_NE(error_of(d).second.find("fleet"), std::string::npos);
  }
  {
    json d = small_table_scenario();
    d["fleet"][1]["name"] = "P1";
    EXPECT_EQ(error_of(d).first, "s.json#/fleet/1/name");
  }
  {
    json d = small_table_scenario();
    d["fleet"][0]["start_place"] = "nowhere";
    EXPECT_EQ(error_of(d).first, "s.json#/fleet/0/start_place");
  }
  {
    json d = small_table_scenario();
    d["network"]["loss"] = 1.5;
    EXPECT_EQ(error_of(d).first, "s.json#/network/loss");
  }
  {
    json d = small_table_scenario();
    d["execution"] = {{"repair", "sideways"}};
    EXPECT_EQ(error_of(d).first, "s.json#/execution/repair");
    EXPECT_NE(error_of(d).second.find("in-place"), std::string::npos);
  }
  {
    json d = small_table_scenario();
    d["operators"][0]["script"] = json::array({{{"do", "dance"}}});
    EXPECT_EQ(error_of(d).first, "s.json#/operators/0/script/0/do");
  }
  {
    json d = small_table_scenario();
    d["operators"][0]["script"] = json::array({{{"do", "borrow"}, {"platform", "P9"}}});
    EXPECT_EQ(error_of(d).first, "s.json#/operators/0/script/0/platform");
  }
  {
    json d = small_table_scenario();
    d["operators"][0]["script"] =
        json::array({{{"do", "add-constraint"}, {"constraint", "N99.te <= N1.ts"}}});
    EXPECT_EQ(error_of(d).first.rfind("s.json#/operators/0/script/0/constraint", 0), 0u)
        << error_of(d).first;
  }
  {
    json d = small_table_scenario();
    d["cost_model"]["kind"] = "magic";
    EXPECT_EQ(error_of(d).first, "s.json#/cost_model/kind");
  }
  {
    json d = small_table_scenario();
    d["faults"] = json::array({{{"time", "1min"}, {"kind", "crash"}, {"target", "P7"}}});
    EXPECT_EQ(error_of(d).first, "s.json#/faults/0/target");
  }
  {
    json d = small_table_scenario();
    d["faults"] = json::array({{{"time", "1min"}, {"kind", "meteor"}}});
    EXPECT_EQ(error_of(d).first, "s.json#/faults/0/kind");
  }
  {
    json d = small_table_scenario();
    d["bogus"] = 1;
    EXPECT_EQ(error_of(d).first, "s.json#/bogus");
  }
  {
    json d = small_table_scenario();
    d["tst"]["nodes"][1]["kind"] = "parallel";
    EXPECT_EQ(error_of(d).first.rfind("s.json#/tst/nodes/1", 0), 0u) << error_of(d).first;
  }
  {
    json d = small_table_scenario();
    d["tst"]["nodes"][3]["params"]["to"] = "Atlantis";
    EXPECT_NE(error_of(d).second.find("Atlantis"), std::string::npos);
  }
}

json case_study_json() { return read_json_file(kData + "/case-study.json"); }

json& place_of(json& doc, const std::string& name) {
  for (auto& p : doc["world"]["places"])
    if (p["name"] == name) return p;
  throw std::runtime_error("no place " + name);
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// `tstsim validate` of the case study: what it checked, and that it all holds (P4 is not
// available, so it is not among the platforms).
TEST(ScenarioCheck, CaseStudyHoldsAndTheVerdictSaysWhatWasChecked) {
  auto s = load_scenario(kData + "/case-study.json");
  const ScenarioCheck c = check_scenario(*s);
  EXPECT_TRUE(c.ok()) << (c.findings.empty() ? "" : c.findings.front());
  EXPECT_TRUE(c.notes.empty());
  EXPECT_EQ(c.nodes_checked, 10u);
  EXPECT_EQ(c.places_checked, 8u);  // depot, carrier-start, carrier-dest, S1-S5
  EXPECT_EQ(c.platforms, (std::vector<std::string>{"P1", "P2", "P3"}));
  EXPECT_EQ(c.verdict,
            "TST consistent (temporal network alone); every node priceable and doable by some "
            "platform; all 8 places reachable from the start of every capable platform (P1, P2, "
            "P3); allocation not attempted (run `tstsim allocate`)");
  // And the guarantee the case study's allocation carries.
  const auto g = delegation::analyze_guarantee(s->tst, make_team(*s), *s->cost_model);
  EXPECT_EQ(g.level, delegation::Guarantee::Level::kComplete) << g.reason;
}

// As a new user would: survivor S4 moved to [1500, 1300], on the ridge. Allocation finds
// nothing; validate names the place, the reason and the node that needs it.
TEST(ScenarioCheck, UnreachablePlaceIsNamedWithTheReason) {
  json doc = case_study_json();
  place_of(doc, "S4")["at"] = {1500, 1300};
  auto s = scenario_from_json(doc, "cs.json#", kData);
  const ScenarioCheck c = check_scenario(*s);
  ASSERT_FALSE(c.ok());
  ASSERT_EQ(c.findings.size(), 2u);
  EXPECT_TRUE(contains(c.findings[0], "place S4 is not reachable by any platform"))
      << c.findings[0];
  EXPECT_TRUE(contains(c.findings[0], "P1, P2, P3: the ground at 'S4' (1500, 1300)"))
      << c.findings[0];
  EXPECT_TRUE(contains(c.findings[0], "above the 200.0 m ceiling")) << c.findings[0];
  EXPECT_TRUE(contains(c.findings[1], "N12 (unload-deliver)")) << c.findings[1];
  EXPECT_TRUE(contains(c.verdict, "7 of 8 places reachable")) << c.verdict;
  EXPECT_TRUE(contains(c.verdict, "9 of 10 nodes priceable")) << c.verdict;
  // Outside the map.
  place_of(doc, "S4")["at"] = {4500, 1300};
  s = scenario_from_json(doc, "cs.json#", kData);
  const ScenarioCheck out = check_scenario(*s);
  ASSERT_FALSE(out.ok());
  EXPECT_TRUE(contains(out.findings[0], "'S4' at (4500, 1300) is outside the map"))
      << out.findings[0];
}

// A node no platform can do, for want of capabilities or of a price, is a finding; a place
// only some capable platforms reach is a note.
TEST(ScenarioCheck, NodesNoPlatformCanDoOrPriceAreFindings) {
  json doc = small_table_scenario();
  {
    auto s = scenario_from_json(doc, "t.json#", "");
    const ScenarioCheck c = check_scenario(*s);
    EXPECT_TRUE(c.ok()) << (c.findings.empty() ? "" : c.findings.front());
    EXPECT_TRUE(contains(c.verdict, "every node priceable and doable by some platform"));
  }
  auto& nodes = doc["tst"]["nodes"];
  const std::string root = nodes[0]["name"];
  const int next = static_cast<int>(nodes.size());
  nodes.push_back({{"id", next},
                   {"kind", "action"},
                   {"name", "INSPECT"},
                   {"action", "inspect"},
                   {"capabilities", {"fly"}},
                   {"params", {{"place", "S1"}}}});
  nodes.push_back({{"id", next + 1},
                   {"kind", "action"},
                   {"name", "PHOTO"},
                   {"action", "scan-area"},
                   {"capabilities", {"camera"}},
                   {"params", {{"area", "S2"}}}});
  nodes[0]["children"].push_back("INSPECT");
  nodes[0]["children"].push_back("PHOTO");
  auto s = scenario_from_json(doc, "t.json#", "");
  const ScenarioCheck c = check_scenario(*s);
  ASSERT_EQ(c.findings.size(), 2u);
  EXPECT_TRUE(contains(c.findings[0],
                       "INSPECT (inspect): no capable platform can price or do it (P1: no tabled "
                       "duration of action type 'inspect' for P1 (looked up inspect@S1, inspect "
                       "under P1, rmax, *); P2: "))
      << c.findings[0];
  EXPECT_EQ(c.findings[1], "PHOTO (scan-area) needs camera: no available platform has it");
  EXPECT_TRUE(contains(c.verdict, "10 of 12 nodes priceable")) << c.verdict;
  // Priced once the table has a duration for it: no longer a finding.
  doc["cost_model"]["durations_s"]["*"]["inspect"] = 60;
  doc["fleet"][0]["capabilities"].push_back("camera");
  doc["cost_model"]["durations_s"]["*"]["scan-area@S2"] = 60;
  s = scenario_from_json(doc, "t.json#", "");
  EXPECT_TRUE(check_scenario(*s).ok()) << check_scenario(*s).findings.front();
}

// A coalition node (docs/tst-format.md, "Coalition nodes"): validate finds a coalition no set
// of the available platforms holding the node's own capabilities can cover (naming what is
// uncovered), and one whose size bounds no minimal cover meets.
TEST(ScenarioCheck, CoalitionsNoPlatformSetCanFormAreFindings) {
  json doc = small_table_scenario();
  doc["fleet"][0]["capabilities"].push_back("camera");
  doc["fleet"][1]["capabilities"].push_back("relay");
  doc["fleet"][1]["capabilities"].push_back("lift");
  doc["cost_model"]["durations_s"]["*"]["inspect"] = 60;
  auto& nodes = doc["tst"]["nodes"];
  const int next = static_cast<int>(nodes.size());
  nodes.push_back({{"id", next},
                   {"kind", "action"},
                   {"name", "TEAM"},
                   {"action", "inspect"},
                   {"capabilities", {"fly"}},
                   {"params", {{"place", "S1"}}}});
  nodes[0]["children"].push_back("TEAM");
  auto check = [&](const json& coalition, const json& caps = json::array({"fly"})) {
    json d = doc;
    d["tst"]["nodes"][next]["coalition"] = coalition;
    d["tst"]["nodes"][next]["capabilities"] = caps;
    return check_scenario(*scenario_from_json(d, "t.json#", ""));
  };
  // P1 + P2 is the one minimal cover of {camera, relay}.
  EXPECT_TRUE(check(json::parse(R"({"covers": ["camera", "relay"]})")).ok());
  EXPECT_TRUE(check(json::parse(R"({"covers": ["camera", "relay"], "size": {"min": 2}})")).ok());
  {
    const ScenarioCheck c = check(json::parse(R"({"covers": ["camera", "thermal", "xray"]})"));
    ASSERT_EQ(c.findings.size(), 1u);
    EXPECT_EQ(c.findings[0],
              "TEAM (inspect): coalition covering camera, thermal, xray: no set of the available "
              "platforms holding the node's own capabilities covers thermal, xray");
    EXPECT_TRUE(contains(c.verdict, "of " + std::to_string(c.nodes_checked) + " nodes"))
        << c.verdict;
  }
  {
    const ScenarioCheck c =
        check(json::parse(R"({"covers": ["camera", "relay"], "size": {"max": 1}})"));
    ASSERT_EQ(c.findings.size(), 1u);
    EXPECT_EQ(c.findings[0],
              "TEAM (inspect): coalition size 1..1: no minimal cover of camera, relay by the "
              "available platforms has that size (minimal covers have 2 members)");
  }
  {
    // P2 alone holds relay and lift: adding P1 is never minimal, so no cover of size >= 2.
    const ScenarioCheck c =
        check(json::parse(R"({"covers": ["relay", "lift"], "size": {"min": 2}})"));
    ASSERT_EQ(c.findings.size(), 1u);
    EXPECT_TRUE(contains(c.findings[0], "coalition size 2..any")) << c.findings[0];
    EXPECT_TRUE(contains(c.findings[0], "(minimal covers have 1 member)")) << c.findings[0];
  }
  {
    // Members need the node's own capabilities: with camera among them only P1 qualifies, and
    // P1 has no relay although P2 does.
    const ScenarioCheck c =
        check(json::parse(R"({"covers": ["relay"]})"), json::array({"fly", "camera"}));
    ASSERT_EQ(c.findings.size(), 1u);
    EXPECT_TRUE(contains(c.findings[0], "covers relay")) << c.findings[0];
  }
  // Withdrawn platforms do not count.
  doc["fleet"][1]["available"] = false;
  {
    const ScenarioCheck c = check(json::parse(R"({"covers": ["camera", "relay"]})"));
    EXPECT_FALSE(c.ok());
  }
}

TEST(Scenario, JsonSyntaxErrorsGiveLineAndColumn) {
  const auto path = std::filesystem::temp_directory_path() / "tstsim_bad_scenario.json";
  {
    std::ofstream out(path);
    out << "{\n  \"name\": \"x\",\n  \"fleet\": [,]\n}\n";
  }
  try {
    (void)load_scenario(path.string());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), path.string() + ":3:13");
  }
  std::filesystem::remove(path);
}

TEST(Scenario, AtomicWriteLeavesNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / "tstsim_atomic_write";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "out.txt").string();
  write_file_atomic(path, "hello\n");
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "hello");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  EXPECT_THROW(write_file_atomic((dir / "missing" / "x.txt").string(), "x"), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tstsim::scenarios
