#include "vehicles/table_cost_model.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/error.h"

namespace tstsim::vehicles {
namespace {

const char* kTable = R"({
  "places": ["depot", "C", "S1", "S2"],
  "travel_s": {
    "*":  [[0, 10.5, 120, 130], [11, 0, 100, 90], [121, 101, 0, 33.25], [131, 91, 34, 0]],
    "P2": [[0, 20, null, 260], [21, 0, 200, 180], [241, 201, 0, 66], [261, 181, 67, 0]]
  },
  "durations_s": {
    "*": {"load-box": 60, "deliver-box": 150.125},
    "P1": {"deliver-box@S2": 99, "deliver-box@depot>S1": 77, "scan-area@A1": 300}
  }
})";

PlatformState at(const std::string& place) {
  PlatformState s;
  s.place = place;
  s.airborne = true;
  return s;
}

TEST(TableCostModel, ReproducesTravelExactly) {
  const nlohmann::json j = nlohmann::json::parse(kTable);
  const TableCostModel t = TableCostModel::parse(j, "s.json#/costs");
  const std::vector<std::string> places = j["places"];
  for (const std::string plat : {"P1", "P2"}) {
    const PlatformModel m = rmax_model(plat);
    const auto& mat = j["travel_s"].contains(plat) ? j["travel_s"][plat] : j["travel_s"]["*"];
    for (std::size_t r = 0; r < places.size(); ++r) {
      for (std::size_t c = 0; c < places.size(); ++c) {
        const TravelEstimate e = t.travel(m, at(places[r]), places[c]);
        // A null cell is "not given here": the "*" table answers.
        const auto& cell = mat[r][c].is_null() ? j["travel_s"]["*"][r][c] : mat[r][c];
        ASSERT_EQ(e.status, EstimateStatus::kOk) << plat << " " << r << " " << c;
        EXPECT_EQ(e.duration_ns, static_cast<std::int64_t>(cell.get<double>() * 1e9));
        EXPECT_EQ(e.after.place.value_or(""), places[c]);
      }
    }
  }
}

TEST(TableCostModel, ReproducesDurationsMostSpecificFirst) {
  const TableCostModel t = TableCostModel::parse(nlohmann::json::parse(kTable), "x");
  const PlatformModel p1 = rmax_model("P1"), p2 = rmax_model("P2");
  ActionRequest r;
  r.type = "deliver-box";
  r.from = "depot";
  r.to = "S1";
  ActionEstimate e = t.estimate(p1, at("C"), r);
  ASSERT_TRUE(e.ok()) << e.reason;
  EXPECT_EQ(e.travel.duration_ns, 11'000'000'000);
  EXPECT_EQ(e.duration_ns, 77'000'000'000);  // deliver-box@depot>S1
  EXPECT_EQ(e.after.place.value_or(""), "S1");
  r.to = "S2";
  EXPECT_EQ(t.estimate(p1, at("C"), r).duration_ns, 99'000'000'000);   // deliver-box@S2
  EXPECT_EQ(t.estimate(p2, at("C"), r).duration_ns, 150'125'000'000);  // "*"
  // No tabled duration for a moving action: the tabled travel from start to end.
  r.type = "unload-deliver";
  r.from = "C";
  r.to = "S1";
  EXPECT_EQ(t.estimate(p1, at("C"), r).duration_ns, 100'000'000'000);
  // fly-to: its flight is the action.
  ActionRequest f;
  f.type = "fly-to";
  f.to = "S2";
  e = t.estimate(p2, at("S1"), f);
  EXPECT_EQ(e.travel.duration_ns, 0);
  EXPECT_EQ(e.duration_ns, 66'000'000'000);
  ActionRequest s;
  s.type = "scan-area";
  s.area = "A1";
  EXPECT_EQ(t.estimate(p1, at("A1"), s).duration_ns, 300'000'000'000);
  EXPECT_EQ(t.estimate(p2, at("A1"), s).status, EstimateStatus::kUnknownAction);
  PlatformModel scout = p1;
  scout.capabilities = {"fly", "scan"};
  EXPECT_EQ(t.estimate(scout, at("C"), r).status, EstimateStatus::kIncapable);
  EXPECT_EQ(t.estimate(p1, PlatformState{}, r).status, EstimateStatus::kBadState);
}

TEST(TableCostModel, SymmetricAndHome) {
  const TableCostModel t =
      TableCostModel::parse(nlohmann::json::parse(R"({"places": ["a", "b"], "symmetric": true,
                                "travel_s": {"rmax": [[0, 42], [null, 0]]}})"),
                            "x");
  PlatformModel m = rmax_model("P9");  // matched by its type
  EXPECT_EQ(t.travel(m, at("b"), "a").duration_ns, 42'000'000'000);
  m.home_place = "a";
  EXPECT_EQ(t.return_home(m, at("b")).duration_ns, 42'000'000'000);
}

void expect_error_at(const char* json, const std::string& where) {
  try {
    (void)TableCostModel::parse(nlohmann::json::parse(json), "s.json#/costs");
    FAIL() << "expected InputError for " << json;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), where) << e.what();
  }
}

TEST(TableCostModel, ErrorsSayWhere) {
  expect_error_at(R"([])", "s.json#/costs");
  expect_error_at(R"({"travel": {}})", "s.json#/costs/travel");
  expect_error_at(R"({"places": ["a", "a"]})", "s.json#/costs/places/1");
  expect_error_at(R"({"places": ["a", "b"], "travel_s": {"*": [[0, 1]]}})",
                  "s.json#/costs/travel_s/*");
  expect_error_at(R"({"places": ["a", "b"], "travel_s": {"*": [[0, 1], [1, -2]]}})",
                  "s.json#/costs/travel_s/*/1/1");
  expect_error_at(
      R"({"places": ["a", "b"], "symmetric": true, "travel_s": {"*": [[0, 1], [2, 0]]}})",
      "s.json#/costs/travel_s/*/0/1");
  expect_error_at(R"({"durations_s": {"P1": {"dance@a": 3}}})",
                  "s.json#/costs/durations_s/P1/dance@a");
  expect_error_at(R"({"durations_s": {"P1": {"load-box": "x"}}})",
                  "s.json#/costs/durations_s/P1/load-box");
}

}  // namespace
}  // namespace tstsim::vehicles
