#include "world/path_planner.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "common/error.h"
#include "tests/world/test_worlds.h"
#include "world/terrain.h"

namespace tstsim::world {
namespace {

// Independent of the planner and the clearance field: distance from p to the nearest occupied
// voxel box, by brute force over the tree's voxels near p (max-depth search).
double distance_to_occupied(const octomap::OcTree& tree, const Vec3& p, double reach) {
  const double res = tree.getResolution();
  double best = std::numeric_limits<double>::infinity();
  const auto cell = [&](double v) { return std::floor(v / res); };
  for (double i = cell(p.x - reach); i <= cell(p.x + reach); ++i) {
    for (double j = cell(p.y - reach); j <= cell(p.y + reach); ++j) {
      for (double k = cell(p.z - reach); k <= cell(p.z + reach); ++k) {
        const auto* n = tree.search((i + 0.5) * res, (j + 0.5) * res, (k + 0.5) * res);
        if (n == nullptr || !tree.isNodeOccupied(n)) continue;
        const double dx = std::max({i * res - p.x, 0.0, p.x - (i + 1) * res});
        const double dy = std::max({j * res - p.y, 0.0, p.y - (j + 1) * res});
        const double dz = std::max({k * res - p.z, 0.0, p.z - (k + 1) * res});
        best = std::min(best, std::sqrt(dx * dx + dy * dy + dz * dz));
      }
    }
  }
  return best;
}

void expect_path_clear(const Terrain& t, const FlightPath& path, const PlannerOptions& o) {
  ASSERT_EQ(path.status, PathStatus::kFound);
  ASSERT_GE(path.waypoints.size(), 2u);
  double length = 0.0;
  for (std::size_t s = 1; s < path.waypoints.size(); ++s) {
    const Vec3 a = path.waypoints[s - 1], b = path.waypoints[s];
    length += distance(a, b);
    const int n = std::max(1, static_cast<int>(std::ceil(distance(a, b) / 0.25)));
    for (int k = 0; k <= n; ++k) {
      const Vec3 p = a + (b - a) * (static_cast<double>(k) / n);
      ASSERT_GE(distance_to_occupied(t.octree(), p, o.clearance_m + 0.1), o.clearance_m)
          << "segment " << s << " at (" << p.x << ", " << p.y << ", " << p.z << ")";
      ASSERT_LE(p.z, o.max_altitude_m + 1e-9);
    }
  }
  EXPECT_NEAR(path.length_m, length, 1e-6);
}

PlannerOptions opts(double max_alt) {
  PlannerOptions o;
  o.clearance_m = 5.0;
  o.max_altitude_m = max_alt;
  o.seed = 7;
  o.max_iterations = 3000;
  o.roadmap_nodes = 400;
  return o;
}

using testing::crater_heightmap;
using testing::ridge_heightmap;

TEST(PathPlanner, StraightLegIsTheFastPath) {
  const Terrain t = Terrain::from_heightmap(ridge_heightmap(), 2.0);
  const PathPlanner planner(t, opts(120));
  const FlightPath p = planner.plan({20, 20, 30}, {80, 180, 35});
  ASSERT_EQ(p.status, PathStatus::kFound);
  EXPECT_TRUE(p.straight);
  EXPECT_EQ(p.waypoints.size(), 2u);
  EXPECT_NEAR(p.length_m, std::sqrt(60.0 * 60 + 160 * 160 + 25), 1e-9);
  EXPECT_NEAR(p.climb_m, 5.0, 1e-9);
  expect_path_clear(t, p, planner.options());
}

TEST(PathPlanner, BlockedLegFliesOverTheRidge) {
  const Terrain t = Terrain::from_heightmap(ridge_heightmap(), 2.0);
  const PlannerOptions o = opts(120);
  const PathPlanner planner(t, o);
  const Vec3 a{30, 100, 30}, b{170, 100, 30};
  EXPECT_FALSE(planner.segment_valid(a, b));
  const FlightPath p = planner.plan(a, b);
  ASSERT_EQ(p.status, PathStatus::kFound);
  EXPECT_FALSE(p.straight);
  const double top =
      std::max_element(p.waypoints.begin(), p.waypoints.end(), [](const Vec3& u, const Vec3& v) {
        return u.z < v.z;
      })->z;
  EXPECT_GE(top, 70.0 + o.clearance_m);  // over the 70 m crest
  EXPECT_GT(p.climb_m, 40.0);
  expect_path_clear(t, p, o);
}

TEST(PathPlanner, BlockedLegFliesAroundThroughTheGap) {
  // Ceiling 50 m: below the 70 m crest, so the only way is the gap at y = 150..180.
  const Terrain t = Terrain::from_heightmap(ridge_heightmap(150.0, 180.0), 2.0);
  const PlannerOptions o = opts(50);
  const PathPlanner planner(t, o);
  const FlightPath p = planner.plan({30, 60, 30}, {170, 60, 30});
  ASSERT_EQ(p.status, PathStatus::kFound);
  EXPECT_FALSE(p.straight);
  bool through_gap = false;
  for (std::size_t s = 1; s < p.waypoints.size(); ++s) {
    const Vec3 a = p.waypoints[s - 1], b = p.waypoints[s];
    if ((a.x - 100) * (b.x - 100) <= 0) {
      const double t100 = (100 - a.x) / (b.x - a.x);
      const double y = a.y + t100 * (b.y - a.y);
      through_gap = through_gap || (y > 150 && y < 180);
    }
  }
  EXPECT_TRUE(through_gap);
  EXPECT_GT(p.length_m, 2 * std::hypot(70.0, 90.0));  // a detour north to the gap and back
  expect_path_clear(t, p, o);
}

TEST(PathPlanner, RrtConnectAloneAlsoFindsAClearPath) {
  const Terrain t = Terrain::from_heightmap(ridge_heightmap(150.0, 180.0), 2.0);
  PlannerOptions o = opts(50);
  o.roadmap_nodes = 0;  // OMPL only
  o.max_iterations = 20000;
  const PathPlanner planner(t, o);
  const FlightPath p = planner.plan({30, 60, 30}, {170, 60, 30});
  expect_path_clear(t, p, o);
}

TEST(PathPlanner, NoPathIntoAnEnclosedGoal) {
  const Terrain t = Terrain::from_heightmap(crater_heightmap(), 2.0);
  PlannerOptions o = opts(60);  // walls top at 90 m
  o.max_iterations = 1500;
  const PathPlanner planner(t, o);
  EXPECT_EQ(planner.plan({20, 20, 30}, {100, 100, 30}).status, PathStatus::kNoPath);
  // With a ceiling above the walls it flies in over them.
  PlannerOptions high = opts(150);
  const PathPlanner over(t, high);
  const FlightPath p = over.plan({20, 20, 30}, {100, 100, 30});
  expect_path_clear(t, p, high);
}

TEST(PathPlanner, InvalidEndpointsAreStatuses) {
  const Terrain t = Terrain::from_heightmap(ridge_heightmap(), 2.0);
  const PathPlanner planner(t, opts(120));
  EXPECT_EQ(planner.plan({100, 100, 40}, {20, 20, 30}).status, PathStatus::kInvalidStart);
  EXPECT_EQ(planner.plan({20, 20, 30}, {20, 40, 12}).status, PathStatus::kInvalidGoal);
  EXPECT_EQ(planner.plan({20, 20, 30}, {20, 40, 500}).status, PathStatus::kInvalidGoal);
  EXPECT_EQ(planner.plan({-50, 20, 30}, {20, 40, 30}).status, PathStatus::kInvalidStart);
  EXPECT_STREQ(to_string(PathStatus::kNoPath), "no-path");
}

TEST(PathPlanner, SameSeedSamePathWhateverTheQueryOrder) {
  const Terrain t = Terrain::from_heightmap(ridge_heightmap(150.0, 180.0), 2.0);
  for (unsigned roadmap : {400u, 0u}) {
    PlannerOptions o = opts(50);
    o.roadmap_nodes = roadmap;
    o.max_iterations = 20000;
    const Vec3 a{30, 60, 30}, b{170, 60, 30}, c{20, 190, 30}, d{180, 20, 40};
    const PathPlanner first(t, o), second(t, o);
    const FlightPath p1 = first.plan(a, b);
    const FlightPath q1 = first.plan(c, d);
    const FlightPath q2 = second.plan(c, d);
    const FlightPath p2 = second.plan(a, b);
    ASSERT_EQ(p1.status, PathStatus::kFound);
    ASSERT_EQ(q1.status, PathStatus::kFound);
    EXPECT_EQ(p1.waypoints, p2.waypoints) << "roadmap " << roadmap;
    EXPECT_EQ(q1.waypoints, q2.waypoints) << "roadmap " << roadmap;
    EXPECT_EQ(first.plan(a, b).waypoints, p1.waypoints);
  }
}

TEST(PathPlanner, CheckSpacingFollowsTheVoxel) {
  const Terrain t = Terrain::from_heightmap(ridge_heightmap(), 2.0);
  const PathPlanner planner(t, opts(120));
  EXPECT_DOUBLE_EQ(planner.check_spacing_m(), 0.5);
  // A 1 m thick wall never slips between checks: a thin spike on flat ground.
  const Terrain spike = Terrain::from_heightmap(
      testing::make_heightmap([](double x, double) { return (x >= 99 && x <= 101) ? 50.0 : 0.0; }),
      2.0);
  const PathPlanner sp(spike, opts(120));
  EXPECT_FALSE(sp.segment_valid({30, 100, 30}, {170, 100, 30}));
}

}  // namespace
}  // namespace tstsim::world
