#pragma once
// Small synthetic worlds shared by the world/ and vehicles/ tests.

#include <functional>
#include <vector>

#include "world/heightmap.h"
#include "world/terrain.h"

namespace tstsim::world::testing {

/// A 200 m x 200 m heightmap at 2 m/pixel (101 x 101), flat at 10 m, plus `extra(x, y)`.
inline Heightmap make_heightmap(const std::function<double(double, double)>& extra) {
  const int n = 101;
  std::vector<double> h(n * n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) h[j * n + i] = 10.0 + extra(i * 2.0, j * 2.0);
  }
  return Heightmap(n, n, std::move(h), 2.0, {0.0, 0.0});
}

/// A 60 m high, 10 m thick ridge across x = 95..105; `gap_lo..gap_hi` (y) is left flat.
inline Heightmap ridge_heightmap(double gap_lo = 1e9, double gap_hi = -1e9) {
  return make_heightmap([=](double x, double y) {
    const bool in_gap = y >= gap_lo && y <= gap_hi;
    return (x >= 95.0 && x <= 105.0 && !in_gap) ? 60.0 : 0.0;
  });
}

/// A square crater: walls 80 m high around the box [70, 130]^2 (3 cells thick).
inline Heightmap crater_heightmap() {
  return make_heightmap([](double x, double y) {
    const bool outer = x >= 64 && x <= 136 && y >= 64 && y <= 136;
    const bool inner = x > 70 && x < 130 && y > 70 && y < 130;
    return outer && !inner ? 80.0 : 0.0;
  });
}

}  // namespace tstsim::world::testing
