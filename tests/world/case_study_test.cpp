#include "world/case_study.h"

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "world/path_planner.h"

namespace tstsim::world {
namespace {

const std::string kData = std::string(TSTSIM_SOURCE_DIR) + "/scenarios/data/";

TEST(CaseStudy, StoredHeightmapMatchesTheGenerator) {
  const Heightmap stored =
      Heightmap::load(kData + "case-study-terrain.png", case_study_heightmap_spec());
  const Heightmap generated = generate_terrain(case_study_terrain_spec());
  ASSERT_EQ(stored.width(), generated.width());
  ASSERT_EQ(stored.height(), generated.height());
  for (std::size_t k = 0; k < stored.heights().size(); k += 7) {
    ASSERT_NEAR(stored.heights()[k], generated.heights()[k], kCaseStudyHeightScale / 2 + 1e-9);
  }
  EXPECT_DOUBLE_EQ(stored.size_x(), 4000.0);
}

TEST(CaseStudy, StoredPlacesMatchTheCode) {
  std::ifstream in(kData + "case-study-places.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j, places_to_json(case_study_places()));
}

TEST(CaseStudy, TerrainPlacesAndBlockedLegs) {
  const Terrain t = load_case_study_terrain(kData + "case-study-terrain.png");
  EXPECT_LT(t.octree_memory_bytes(), 50u * 1000 * 1000);
  const Places places = case_study_places(&t);
  EXPECT_EQ(places.size(), 20u);
  EXPECT_EQ(places.names_of(PlaceKind::kSurvivor).size(), 9u);
  // S5 is the far north-east one.
  EXPECT_GT(places.at("S5").position.x, 3500);
  EXPECT_GT(places.at("S5").position.y, 3500);
  PlannerOptions o;
  o.clearance_m = 10.0;
  o.max_altitude_m = kCaseStudyMaxAltitude;
  const PathPlanner planner(t, o);
  auto hover = [&](const std::string& name) {
    Vec3 p = places.at(name).position;
    p.z += 40.0;
    while (!planner.is_valid(p) && p.z < kCaseStudyMaxAltitude) p.z += 1.0;
    EXPECT_TRUE(planner.is_valid(p)) << name;
    return p;
  };
  for (const auto& p : places.all()) (void)hover(p.name);
  // The ridge blocks the depot -> survivors legs; the hill blocks the way to S5.
  for (const auto& [a, b] :
       {std::pair{"depot", "carrier-dest"}, {"depot", "S1"}, {"carrier-dest", "S5"}}) {
    const FlightPath path = planner.plan(hover(a), hover(b));
    ASSERT_EQ(path.status, PathStatus::kFound) << a << "->" << b;
    EXPECT_FALSE(path.straight) << a << "->" << b;
  }
  // The survivors' cluster is open ground.
  EXPECT_TRUE(planner.plan(hover("S1"), hover("S2")).straight);
  // The ridge crest is above the ceiling (legs must use the pass or go around).
  EXPECT_GT(t.ground_height(1330, 700), kCaseStudyMaxAltitude);
}

}  // namespace
}  // namespace tstsim::world
