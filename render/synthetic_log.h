#pragma once
// A small, fully deterministic mission log for tests, benchmarks and demos (until `tstsim run`
// writes real ones): 3 helicopters over a terrain with a depot, a carrier, 5 boxes, survivors, an
// operator and a scan area. P1 loads the carrier with 4 boxes, flies it slung to a landing zone
// and delivers the boxes; P2 scans the area (and meets a gust); P3 delivers the 5th box directly.

#include <cstdint>
#include <string>

namespace tstsim::render {

struct SyntheticLogOptions {
  /// Heightmap to fly over (16-bit PNG). "" = write a procedural 256 x 256 one next to the log
  /// as "<log stem>-terrain.png".
  std::string heightmap;
  double metres_per_pixel = 4.0;  ///< Of `heightmap` (the procedural one has 4 m).
  double height_scale = 0.01;     ///< Metres per raw pixel unit (world::HeightmapSpec).
  double pose_rate_hz = 10.0;     ///< Pose samples per second per platform and carrier.
  std::string scenario = "synthetic-log5-3p";
};

/// scenarios/data/case-study-terrain.png of the source tree this was built from ("" when it is
/// not there).
[[nodiscard]] std::string case_study_heightmap_path();

/// Writes the log to `path` (docs/mission-log.md format); the mission lasts 640 s of mission
/// time. Places scale with the terrain's extent. Throws InputError when a file cannot be
/// written or the heightmap cannot be read.
void write_synthetic_log(const std::string& path, const SyntheticLogOptions& options = {});

}  // namespace tstsim::render
