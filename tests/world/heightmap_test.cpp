#include "world/heightmap.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "common/error.h"

namespace tstsim::world {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("tstsim_world_" + name)).string();
}

TEST(Heightmap, BilinearBetweenSamples) {
  // 3 x 2 samples, 10 m apart: heights j=0: 0 10 20; j=1: 10 20 30.
  Heightmap hm(3, 2, {0, 10, 20, 10, 20, 30}, 10.0, {100.0, 200.0});
  EXPECT_DOUBLE_EQ(hm.ground_height(100, 200), 0.0);
  EXPECT_DOUBLE_EQ(hm.ground_height(120, 210), 30.0);
  EXPECT_DOUBLE_EQ(hm.ground_height(105, 200), 5.0);
  EXPECT_DOUBLE_EQ(hm.ground_height(105, 205), 10.0);
  EXPECT_DOUBLE_EQ(hm.ground_height(115, 207.5), 0.25 * 15 + 0.75 * 25);
  // Outside: clamped to the edge.
  EXPECT_DOUBLE_EQ(hm.ground_height(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(hm.ground_height(1000, 1000), 30.0);
  EXPECT_TRUE(hm.contains(110, 205));
  EXPECT_FALSE(hm.contains(99, 205));
  EXPECT_DOUBLE_EQ(hm.size_x(), 20.0);
  EXPECT_DOUBLE_EQ(hm.min_height(), 0.0);
  EXPECT_DOUBLE_EQ(hm.max_height(), 30.0);
}

TEST(Heightmap, PgmTopRowIsNorth) {
  const std::string path = temp_path("a.pgm");
  {
    std::ofstream f(path);
    f << "P2\n# comment\n2 2\n1000\n100 200\n300 400\n";
  }
  HeightmapSpec spec;
  spec.metres_per_pixel = 5.0;
  spec.height_scale = 0.5;
  spec.height_offset = -10.0;
  const Heightmap hm = Heightmap::load(path, spec);
  // Top row (north, j = 1): 100 200; bottom row (south, j = 0): 300 400.
  EXPECT_DOUBLE_EQ(hm.at(0, 1), -10.0 + 0.5 * 100);
  EXPECT_DOUBLE_EQ(hm.at(1, 1), -10.0 + 0.5 * 200);
  EXPECT_DOUBLE_EQ(hm.at(0, 0), -10.0 + 0.5 * 300);
  EXPECT_DOUBLE_EQ(hm.ground_height(0, 5), 40.0);
}

TEST(Heightmap, BinaryPgm16) {
  const std::string path = temp_path("b.pgm");
  {
    std::ofstream f(path, std::ios::binary);
    f << "P5 2 2 65535\n";
    const unsigned char px[] = {0x01, 0x00, 0xff, 0xff, 0x00, 0x00, 0x00, 0x02};
    f.write(reinterpret_cast<const char*>(px), sizeof px);
  }
  HeightmapSpec spec;
  spec.height_scale = 1.0;
  const Heightmap hm = Heightmap::load(path, spec);
  EXPECT_DOUBLE_EQ(hm.at(0, 1), 256.0);
  EXPECT_DOUBLE_EQ(hm.at(1, 1), 65535.0);
  EXPECT_DOUBLE_EQ(hm.at(1, 0), 2.0);
}

TEST(Heightmap, Png16RoundTrip) {
  std::vector<double> h;
  for (int k = 0; k < 12; ++k) h.push_back(3.0 + 17.25 * k);
  const Heightmap hm(4, 3, h, 4.0);
  const std::string path = temp_path("c.png");
  hm.save_png16(path, 0.01);
  HeightmapSpec spec;
  spec.metres_per_pixel = 4.0;
  spec.height_scale = 0.01;
  const Heightmap back = Heightmap::load(path, spec);
  ASSERT_EQ(back.width(), 4);
  ASSERT_EQ(back.height(), 3);
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(back.at(i, j), hm.at(i, j), 0.005);
  }
}

TEST(Heightmap, BadFilesAreInputErrors) {
  HeightmapSpec spec;
  EXPECT_THROW((void)Heightmap::load(temp_path("missing.png"), spec), InputError);
  const std::string path = temp_path("bad.pgm");
  {
    std::ofstream f(path);
    f << "P7\n";
  }
  try {
    (void)Heightmap::load(path, spec);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), path);
  }
  spec.metres_per_pixel = 0.0;
  EXPECT_THROW((void)Heightmap::load(path, spec), InputError);
}

}  // namespace
}  // namespace tstsim::world
