#include "world/places.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "tests/world/test_worlds.h"
#include "world/terrain.h"

namespace tstsim::world {
namespace {

const char* kJson = R"([
  {"name": "depot", "kind": "depot", "at": [20, 30]},
  {"name": "S1", "kind": "survivor", "at": [100.5, 50]},
  {"name": "A1", "kind": "area", "polygon": [[0, 0], [40, 0], [40, 20], [0, 20]]}
])";

TEST(Places, ParseWithGroundHeights) {
  const Terrain t = Terrain::from_heightmap(testing::ridge_heightmap(), 2.0);
  const Places p = parse_places(nlohmann::json::parse(kJson), "s.json#/places", &t);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p.at("depot").kind, PlaceKind::kDepot);
  EXPECT_DOUBLE_EQ(p.at("depot").position.z, 10.0);
  EXPECT_DOUBLE_EQ(p.at("S1").position.z, 70.0);  // on the ridge
  EXPECT_EQ(p.at("A1").area.size(), 4u);
  EXPECT_DOUBLE_EQ(p.at("A1").position.x, 20.0);
  EXPECT_DOUBLE_EQ(p.at("A1").position.y, 10.0);
  EXPECT_EQ(p.names_of(PlaceKind::kSurvivor), std::vector<std::string>{"S1"});
  EXPECT_EQ(p.find("nowhere"), nullptr);
  // Round trip.
  const Places back = parse_places(places_to_json(p), "x");
  EXPECT_EQ(back.at("S1").position.x, 100.5);
  EXPECT_EQ(back.at("A1").area, p.at("A1").area);
}

void expect_error_at(const std::string& json, const std::string& where) {
  try {
    (void)parse_places(nlohmann::json::parse(json), "s.json#/places");
    FAIL() << "expected InputError for " << json;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), where) << e.what();
  }
}

TEST(Places, ErrorsSayWhere) {
  expect_error_at(R"({"a": 1})", "s.json#/places");
  // A missing key is located at its object; a bad value at its own pointer (escaped, RFC 6901).
  expect_error_at(R"([{"name": "x", "kind": "depot"}])", "s.json#/places/0");
  expect_error_at(R"([{"name": "x", "kind": "depot", "at": [0, 0], "a/b": 1}])",
                  "s.json#/places/0/a~1b");
  expect_error_at(R"([{"name": "x", "kind": "castle", "at": [1, 2]}])", "s.json#/places/0/kind");
  expect_error_at(R"([{"name": "x", "kind": "depot", "at": [1, "y"]}])", "s.json#/places/0/at/1");
  expect_error_at(R"([{"name": "x", "kind": "depot", "at": [1, 2]},
                      {"name": "x", "kind": "depot", "at": [1, 2]}])",
                  "s.json#/places/1");
  expect_error_at(R"([{"name": "a", "kind": "area", "polygon": [[0, 0], [1, 1]]}])",
                  "s.json#/places/0");
  expect_error_at(R"([{"name": "a", "kind": "depot", "at": [0, 0], "colour": 1}])",
                  "s.json#/places/0/colour");
  Places p;
  EXPECT_THROW((void)p.at("nope"), InputError);
}

}  // namespace
}  // namespace tstsim::world
