#include "world/terrain_generator.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace tstsim::world {
namespace {

std::uint64_t hash3(std::uint64_t seed, std::int64_t x, std::int64_t y, int octave) {
  std::uint64_t h = seed * 0x9e3779b97f4a7c15ULL;
  for (std::uint64_t v : {static_cast<std::uint64_t>(x), static_cast<std::uint64_t>(y),
                          static_cast<std::uint64_t>(octave)}) {
    h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    h ^= h >> 30;
    h *= 0xbf58476d1ce4e5b9ULL;
    h ^= h >> 27;
    h *= 0x94d049bb133111ebULL;
    h ^= h >> 31;
  }
  return h;
}

// Lattice value in [-1, 1].
double lattice(std::uint64_t seed, std::int64_t x, std::int64_t y, int octave) {
  return static_cast<double>(hash3(seed, x, y, octave) >> 11) / static_cast<double>(1ULL << 52) -
         1.0;
}

double smooth(double t) { return t * t * (3.0 - 2.0 * t); }

double value_noise(std::uint64_t seed, double x, double y, int octave) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = smooth(x - fx), ty = smooth(y - fy);
  const double v00 = lattice(seed, ix, iy, octave), v10 = lattice(seed, ix + 1, iy, octave);
  const double v01 = lattice(seed, ix, iy + 1, octave), v11 = lattice(seed, ix + 1, iy + 1, octave);
  return (v00 * (1 - tx) + v10 * tx) * (1 - ty) + (v01 * (1 - tx) + v11 * tx) * ty;
}

double segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

}  // namespace

Heightmap generate_terrain(const TerrainGenSpec& spec) {
  TSTSIM_DEMAND(spec.width >= 2 && spec.height >= 2 && spec.metres_per_pixel > 0.0);
  TSTSIM_DEMAND(spec.noise_wavelength_m > 0.0 && spec.octaves >= 0);
  std::vector<double> h(static_cast<std::size_t>(spec.width) * spec.height);
  for (int j = 0; j < spec.height; ++j) {
    for (int i = 0; i < spec.width; ++i) {
      const Vec2 p{spec.origin.x + i * spec.metres_per_pixel,
                   spec.origin.y + j * spec.metres_per_pixel};
      double v = 0.0, amp = 1.0, norm = 0.0, wl = spec.noise_wavelength_m;
      for (int o = 0; o < spec.octaves; ++o) {
        v += amp * value_noise(spec.seed, p.x / wl, p.y / wl, o);
        norm += amp;
        amp *= 0.5;
        wl *= 0.5;
      }
      double z = spec.base_m + (norm > 0 ? spec.noise_amplitude_m * (0.5 + 0.5 * v / norm) : 0.0);
      for (const auto& hill : spec.hills) {
        const double d = segment_distance(p, hill.a, hill.b);
        z += hill.height_m * std::exp(-d * d / (2.0 * hill.sigma_m * hill.sigma_m));
      }
      h[static_cast<std::size_t>(j) * spec.width + i] = std::max(0.0, z);
    }
  }
  return Heightmap(spec.width, spec.height, std::move(h), spec.metres_per_pixel, spec.origin);
}

}  // namespace tstsim::world
