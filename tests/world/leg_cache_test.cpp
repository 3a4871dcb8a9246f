#include "world/leg_cache.h"

#include <thread>

#include <gtest/gtest.h>

#include "tests/world/test_worlds.h"
#include "world/terrain.h"

namespace tstsim::world {
namespace {

TEST(LegCache, PlansEachLegOnce) {
  const Terrain t = Terrain::from_heightmap(testing::ridge_heightmap(150.0, 180.0), 2.0);
  LegCache cache(t);
  PlannerOptions o;
  o.clearance_m = 5.0;
  o.max_altitude_m = 50.0;
  o.roadmap_nodes = 300;
  const int p = cache.profile(o);
  EXPECT_EQ(cache.profile(o), p);
  PlannerOptions other = o;
  other.max_altitude_m = 120.0;
  const int q = cache.profile(other);
  EXPECT_NE(q, p);

  const Vec3 a{30, 60, 30}, b{170, 60, 30};
  const FlightPath& first = cache.leg(p, a, b);
  const FlightPath& again = cache.leg(p, a, b);
  EXPECT_EQ(&first, &again);
  EXPECT_EQ(cache.misses(), 1u);
  EXPECT_EQ(cache.hits(), 1u);
  ASSERT_EQ(first.status, PathStatus::kFound);
  // Another profile plans its own leg (here: over the ridge, shorter).
  const FlightPath& high = cache.leg(q, a, b);
  EXPECT_NE(&high, &first);
  EXPECT_LT(high.length_m, first.length_m);
  EXPECT_EQ(cache.size(), 2u);
  // Equal to planning directly.
  EXPECT_EQ(first.waypoints, cache.planner(p).plan(a, b).waypoints);
}

TEST(LegCache, ConcurrentAsksAgree) {
  const Terrain t = Terrain::from_heightmap(testing::ridge_heightmap(150.0, 180.0), 2.0);
  LegCache cache(t);
  PlannerOptions o;
  o.clearance_m = 5.0;
  o.max_altitude_m = 50.0;
  o.roadmap_nodes = 300;
  const int p = cache.profile(o);
  std::vector<Vec3> pts{{30, 60, 30}, {170, 60, 30}, {20, 190, 30}, {180, 20, 40}, {60, 140, 25}};
  std::vector<std::vector<double>> len(2, std::vector<double>(25));
  auto work = [&](int w) {
    for (int k = 0; k < 25; ++k) {
      const int i = (w == 0 ? k : 24 - k) / 5, j = (w == 0 ? k : 24 - k) % 5;
      len[w][i * 5 + j] = cache.leg(p, pts[i], pts[j]).length_m;
    }
  };
  std::thread t1(work, 0), t2(work, 1);
  t1.join();
  t2.join();
  EXPECT_EQ(len[0], len[1]);
  EXPECT_EQ(cache.size(), 25u);
}

}  // namespace
}  // namespace tstsim::world
