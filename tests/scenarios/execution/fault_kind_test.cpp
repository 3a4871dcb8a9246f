// Tests of scenarios/fault_kind.h: the one fault-kind table, against the places that list the
// kinds without reading it: the scenario schema (docs/scenario.schema.json), the scenario format
// page (docs/scenario-format.md, "Fault kinds") and the mission-log page (docs/mission-log.md,
// the `fault` line). A kind added to the table alone, or to a page alone, fails here.
#include "scenarios/fault_kind.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tstsim::scenarios {
namespace {

std::string read(const std::string& rel) {
  std::ifstream in(std::string(TSTSIM_SOURCE_DIR) + "/" + rel);
  EXPECT_TRUE(in.good()) << rel;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> table_names() {
  std::vector<std::string> out;
  for (const FaultKindInfo& f : kFaultKinds) out.emplace_back(f.name);
  return out;
}

TEST(FaultKindTest, TableIsConsistent) {
  std::set<std::string> seen;
  std::set<FaultKind> kinds;
  for (const FaultKindInfo& f : kFaultKinds) {
    EXPECT_TRUE(seen.insert(std::string(f.name)).second) << "duplicate name " << f.name;
    EXPECT_TRUE(kinds.insert(f.kind).second) << "duplicate kind " << f.name;
    EXPECT_EQ(fault_kind_from_string(f.name), f.kind);
    EXPECT_EQ(to_string(f.kind), f.name);
  }
  EXPECT_FALSE(fault_kind_from_string("meteor"));
  EXPECT_EQ(fault_kind_names(), "crash, slowed, gust, radio-loss, partition, message-loss");
  EXPECT_EQ(fault_kind_names(true), "slowed, gust, message-loss");
}

TEST(FaultKindTest, SchemaListsExactlyTheTablesKinds) {
  const auto schema = nlohmann::json::parse(read("docs/scenario.schema.json"));
  const auto& e = schema.at("$defs").at("fault").at("properties").at("kind").at("enum");
  std::vector<std::string> listed;
  for (const auto& k : e) listed.push_back(k.get<std::string>());
  EXPECT_EQ(listed, table_names()) << "docs/scenario.schema.json $defs/fault/properties/kind/enum";
}

TEST(FaultKindTest, ScenarioFormatPageListsExactlyTheTablesKinds) {
  // The rows of the table under "### Fault kinds": the first cell of each, in backticks.
  const std::string doc = read("docs/scenario-format.md");
  const auto start = doc.find("### Fault kinds");
  ASSERT_NE(start, std::string::npos) << "docs/scenario-format.md has no \"### Fault kinds\"";
  std::istringstream in(doc.substr(start));
  std::string line;
  std::vector<std::string> listed;
  bool in_table = false;
  std::getline(in, line);  // the heading
  while (std::getline(in, line)) {
    if (line.rfind("### ", 0) == 0 || line.rfind("## ", 0) == 0) break;
    if (line.rfind("| ", 0) != 0) {
      if (in_table) break;
      continue;
    }
    in_table = true;
    if (line.rfind("| `", 0) != 0) continue;  // header and separator rows
    const auto close = line.find('`', 3);
    ASSERT_NE(close, std::string::npos) << line;
    listed.push_back(line.substr(3, close - 3));
  }
  EXPECT_EQ(listed, table_names()) << "docs/scenario-format.md, \"Fault kinds\"";
}

TEST(FaultKindTest, MissionLogPageListsExactlyTheTablesKinds) {
  const std::string doc = read("docs/mission-log.md");
  const std::string row = "| `fault` | `kind` (";
  const auto at = doc.find(row);
  ASSERT_NE(at, std::string::npos) << "docs/mission-log.md has no `fault` row";
  const auto from = at + row.size();
  const std::string list = doc.substr(from, doc.find(')', from) - from);
  std::vector<std::string> listed;
  std::istringstream in(list);
  for (std::string k; std::getline(in, k, ',');) {
    while (!k.empty() && k.front() == ' ') k.erase(0, 1);
    listed.push_back(k);
  }
  EXPECT_EQ(listed, table_names()) << "docs/mission-log.md, the `fault` line";
}

}  // namespace
}  // namespace tstsim::scenarios
