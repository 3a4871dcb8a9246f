#include "world/terrain.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "common/error.h"
#include "tests/world/test_worlds.h"

namespace tstsim::world {
namespace {

using testing::make_heightmap;
using testing::ridge_heightmap;

TEST(Terrain, OccupiedBelowGroundFreeAbove) {
  const Terrain t = Terrain::from_heightmap(ridge_heightmap(), 2.0);
  EXPECT_DOUBLE_EQ(t.resolution(), 2.0);
  // Flat ground at 10 m.
  EXPECT_EQ(t.occupancy({40.5, 40.5, 8.5}), Occupancy::kOccupied);
  // Below the floor (min height - one voxel) the tree holds nothing.
  EXPECT_EQ(t.occupancy({40.5, 40.5, 5.0}), Occupancy::kUnknown);
  EXPECT_EQ(t.occupancy({40.5, 40.5, 9.0}), Occupancy::kOccupied);
  EXPECT_NE(t.occupancy({40.5, 40.5, 13.0}), Occupancy::kOccupied);
  EXPECT_EQ(t.occupancy({40.5, 40.5, 100.0}), Occupancy::kUnknown);
  // Inside the ridge (70 m top), deep down and near the top.
  EXPECT_TRUE(t.is_occupied({100.5, 100.5, 30.0}));
  EXPECT_TRUE(t.is_occupied({100.5, 100.5, 68.0}));
  EXPECT_FALSE(t.is_occupied({100.5, 100.5, 73.0}));
  EXPECT_DOUBLE_EQ(t.ground_height(100.5, 50.0), 70.0);
}

TEST(Terrain, ColumnsAreSolidDownToTheFloor) {
  const Terrain t = Terrain::from_heightmap(ridge_heightmap(), 2.0);
  for (double x : {11.0, 97.0, 101.0, 151.0}) {
    const double ground = t.ground_height(x, 33.0);
    // Every voxel centre from just above the floor (min height - res) to the ground surface.
    for (double z = 10.0 - 2.0 + 1.0; z < ground; z += 2.0) {
      EXPECT_TRUE(t.is_occupied({x, 33.0, z})) << "x=" << x << " z=" << z;
    }
  }
}

TEST(Terrain, ColumnTopsCoverTheGround) {
  const Terrain t =
      Terrain::from_heightmap(make_heightmap([](double x, double y) {
                                return 30.0 * std::sin(x / 23.0) * std::cos(y / 31.0) + 30.0;
                              }),
                              2.0);
  for (double x = 0.3; x < 200.0; x += 3.7) {
    for (double y = 0.1; y < 200.0; y += 4.3) {
      const double g = t.ground_height(x, y);
      const double top = t.column_top(x, y);
      EXPECT_GE(top, g - 1e-9);
      EXPECT_LE(top, g + 2.0 + 4.0);  // voxel quantization plus the slope across a column
      // The voxel holding the ground is occupied; well above is not.
      EXPECT_TRUE(t.is_occupied({x, y, g - 0.01}));
      EXPECT_FALSE(t.is_occupied({x, y, top + 0.5}));
    }
  }
}

TEST(Terrain, BtRoundTrip) {
  const Terrain t = Terrain::from_heightmap(ridge_heightmap(40.0, 60.0), 2.0);
  const std::string path =
      (std::filesystem::temp_directory_path() / "tstsim_world_ridge.bt").string();
  t.save_bt(path);
  const Terrain back = Terrain::load(path);
  EXPECT_EQ(back.octree().size(), t.octree().size());
  EXPECT_DOUBLE_EQ(back.resolution(), t.resolution());
  for (double x = 1.0; x < 200.0; x += 6.0) {
    for (double y = 1.0; y < 200.0; y += 7.0) {
      for (double z = 1.0; z < 90.0; z += 5.0) {
        ASSERT_EQ(back.is_occupied({x, y, z}), t.is_occupied({x, y, z}))
            << x << " " << y << " " << z;
      }
      // Without the heightmap, ground height comes from the column tops.
      EXPECT_DOUBLE_EQ(back.ground_height(x, y), t.column_top(x, y));
    }
  }
  EXPECT_THROW((void)Terrain::load(path + ".missing.bt"), InputError);
}

TEST(Terrain, LineOfSightOverAndBehindRidge) {
  const Terrain t = Terrain::from_heightmap(ridge_heightmap(), 2.0);
  // Low across the ridge: blocked at the ridge face.
  const LineOfSight low = t.line_of_sight({20, 100, 30}, {180, 100, 30});
  EXPECT_EQ(low.status, LosStatus::kBlocked);
  EXPECT_NEAR(low.hit.x, 95.0, 2.0);
  EXPECT_NEAR(low.hit_distance, 75.0, 2.5);
  // High over it: clear.
  EXPECT_EQ(t.line_of_sight({20, 100, 90}, {180, 100, 90}).status, LosStatus::kClear);
  // Behind the ridge, looking from high: the ray dives behind the crest.
  EXPECT_EQ(t.line_of_sight({20, 100, 75}, {120, 100, 14}).status, LosStatus::kBlocked);
  // Same side: clear. A short ray that stops before the ridge: clear.
  EXPECT_EQ(t.line_of_sight({20, 100, 14}, {80, 120, 14}).status, LosStatus::kClear);
  EXPECT_EQ(t.line_of_sight({20, 100, 30}, {92, 100, 30}).status, LosStatus::kClear);
  // Unknown cells block when asked to (the tree stores no free space).
  EXPECT_EQ(t.line_of_sight({20, 100, 90}, {180, 100, 90}, UnknownCells::kBlock).status,
            LosStatus::kUnknown);
  EXPECT_EQ(t.line_of_sight({20, 100, 9}, {180, 100, 90}).status, LosStatus::kOriginInside);
}

TEST(Terrain, ClearanceFieldIsConservative) {
  const Terrain t = Terrain::from_heightmap(ridge_heightmap(), 2.0);
  const double c = 6.0;
  EXPECT_TRUE(t.is_clear({40, 40, 10 + 2 + c + 0.1}, c));
  EXPECT_FALSE(t.is_clear({40, 40, 10 + c - 1.0}, c));
  // Beside the ridge face: within c horizontally of the 70 m column tops.
  EXPECT_FALSE(t.is_clear({90, 40, 50}, c));
  EXPECT_TRUE(t.is_clear({85, 40, 50}, c));
  // Independent oracle: every clear point has no occupied voxel centre within c.
  const auto& tree = t.octree();
  for (double x = 80; x < 120; x += 1.3) {
    for (double z = 10; z < 90; z += 1.7) {
      const Vec3 p{x, 40.2, z};
      if (!t.is_clear(p, c)) continue;
      for (double dx = -c; dx <= c; dx += 1.0) {
        for (double dy = -c; dy <= c; dy += 1.0) {
          for (double dz = -c; dz <= c; dz += 1.0) {
            if (dx * dx + dy * dy + dz * dz > c * c) continue;
            const auto* n = tree.search(p.x + dx, p.y + dy, p.z + dz);
            ASSERT_FALSE(n != nullptr && tree.isNodeOccupied(n)) << x << " " << z;
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace tstsim::world
