#include "vehicles/cost/platform_model.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/error.h"

namespace tstsim::vehicles {
namespace {

TEST(PlatformModel, RmaxDefaults) {
  const PlatformModel m = rmax_model("P1");
  EXPECT_EQ(m.name, "P1");
  EXPECT_DOUBLE_EQ(m.mass_kg, 95.0);
  EXPECT_DOUBLE_EQ(m.cruise_speed_mps, 10.0);
  EXPECT_TRUE(m.has(capability::kFly));
  EXPECT_TRUE(m.has(capability::kCarryBox));
  EXPECT_FALSE(m.has(capability::kFlyCarrier));
  EXPECT_FALSE(m.home_place.has_value());
}

TEST(PlatformModel, ParseAndRoundTrip) {
  const auto j = nlohmann::json::parse(R"({
    "name": "P2", "type": "rmax-heavy", "operator": "OP1",
    "capabilities": ["fly", "fly-carrier"], "cruise_speed_mps": 12.5,
    "payload_capacity_kg": 40, "start_place": "P2-start", "home_place": "depot", "turn_s": 0
  })");
  const PlatformModel m = parse_platform_model(j, "s.json#/fleet/1");
  EXPECT_EQ(m.type, "rmax-heavy");
  EXPECT_EQ(m.operator_name, "OP1");
  EXPECT_TRUE(m.has("fly-carrier"));
  EXPECT_FALSE(m.has("carry-box"));  // the list replaces the defaults
  EXPECT_DOUBLE_EQ(m.cruise_speed_mps, 12.5);
  EXPECT_DOUBLE_EQ(m.payload_capacity_kg, 40.0);
  EXPECT_DOUBLE_EQ(m.turn_s, 0.0);
  EXPECT_DOUBLE_EQ(m.loaded_speed_mps, rmax_model("x").loaded_speed_mps);
  EXPECT_EQ(m.home_place.value_or(""), "depot");
  const PlatformModel back = parse_platform_model(to_json(m), "x");
  EXPECT_EQ(to_json(back), to_json(m));
}

void expect_error_at(const char* json, const std::string& where) {
  try {
    (void)parse_platform_model(nlohmann::json::parse(json), "s.json#/fleet/0");
    FAIL() << "expected InputError for " << json;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), where) << e.what();
  }
}

TEST(PlatformModel, ErrorsSayWhere) {
  expect_error_at(R"([1])", "s.json#/fleet/0");
  expect_error_at(R"({"type": "rmax"})", "s.json#/fleet/0");  // missing key: at its object
  expect_error_at(R"({"name": "P1", "sp~eed": 3})", "s.json#/fleet/0/sp~0eed");
  expect_error_at(R"({"name": "P1", "cruise_speed_mps": 0})", "s.json#/fleet/0/cruise_speed_mps");
  expect_error_at(R"({"name": "P1", "mass_kg": "heavy"})", "s.json#/fleet/0/mass_kg");
  expect_error_at(R"({"name": "P1", "speed": 3})", "s.json#/fleet/0/speed");
  expect_error_at(R"({"name": "P1", "capabilities": ["fly", 3]})",
                  "s.json#/fleet/0/capabilities/1");
  expect_error_at(R"({"name": "P1", "takeoff_s": -1})", "s.json#/fleet/0/takeoff_s");
}

}  // namespace
}  // namespace tstsim::vehicles
