#pragma once
// Deterministic synthetic terrain: seeded fractal value noise plus explicit Gaussian hills and
// ridges. Used to generate the case-study heightmap (scenarios/data/case-study-terrain.png) and
// small test worlds. Independent of tstsim's runtime: same spec and seed => same heights on any
// platform (integer hashing, no std:: distributions).

#include <cstdint>
#include <vector>

#include "world/geometry.h"
#include "world/heightmap.h"

namespace tstsim::world {

/// A Gaussian bump: height_m * exp(-d^2 / (2 sigma^2)), d = distance to the centre point
/// (a hill) or to the segment from `a` to `b` (a ridge; use a == b for a hill).
struct Hill {
  Vec2 a;
  Vec2 b;
  double height_m = 100.0;
  double sigma_m = 200.0;
};

struct TerrainGenSpec {
  int width = 257;                    ///< Samples along x.
  int height = 257;                   ///< Samples along y.
  double metres_per_pixel = 4.0;      ///< Sample spacing (m).
  Vec2 origin{0.0, 0.0};              ///< South-west sample position (m).
  std::uint64_t seed = 1;             ///< Noise seed.
  double base_m = 10.0;               ///< Height added everywhere (m).
  double noise_amplitude_m = 20.0;    ///< Amplitude of the fractal noise (m).
  double noise_wavelength_m = 800.0;  ///< Wavelength of the first octave (m).
  int octaves = 5;                    ///< Octaves (each half the wavelength, half the amplitude).
  std::vector<Hill> hills;            ///< Explicit hills and ridges added on top.
};

/// Generate the heightmap (heights in metres, >= 0).
[[nodiscard]] Heightmap generate_terrain(const TerrainGenSpec& spec);

}  // namespace tstsim::world
