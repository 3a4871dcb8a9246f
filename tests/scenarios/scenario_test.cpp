// Tests of scenarios/scenario.h: loading, located errors, the generator's shapes.
#include "scenarios/scenario.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "common/error.h"
#include "scenarios/logistics.h"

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
