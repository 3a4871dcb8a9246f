#pragma once
// A regular grid of terrain heights: what the terrain mesh is built from. Loaded from the
// header's heightmap (16-bit PNG) or made flat/procedural for synthetic scenes.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace tstsim::render {

struct TerrainRef;

/// Heights on nx x ny samples spaced cell_m apart; sample (i, j) sits at
/// origin + (i * cell_m, j * cell_m), j = 0 being the southern row.
struct HeightGrid {
  int nx = 0;
  int ny = 0;
  double cell_m = 1.0;               ///< Sample spacing (m).
  Eigen::Vector2d origin{0.0, 0.0};  ///< World x, y of sample (0, 0) (m).
  std::vector<float> heights;        ///< nx * ny heights (m), index j * nx + i.

  [[nodiscard]] float at(int i, int j) const {
    return heights[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
                   static_cast<std::size_t>(i)];
  }
  /// Bilinear height at world (x, y), clamped to the grid's edges (m).
  [[nodiscard]] double height_at(double x, double y) const;
  /// Extent in metres along x and y.
  [[nodiscard]] double width_m() const { return (nx - 1) * cell_m; }
  [[nodiscard]] double depth_m() const { return (ny - 1) * cell_m; }
  [[nodiscard]] float min_height() const;
  [[nodiscard]] float max_height() const;
};

/// A flat grid covering [x0, x1] x [y0, y1] at height z (2 x 2 samples at least).
[[nodiscard]] HeightGrid flat_grid(double x0, double y0, double x1, double y1, double z);

/// Loads the heightmap of `terrain` with world::Heightmap::load (16/8-bit grey PNG or PGM;
/// metres = offset + raw * height_scale; image top row = north). Throws InputError when the file
/// is unreadable.
[[nodiscard]] HeightGrid load_height_grid(const TerrainRef& terrain);

/// A grid with at most max_samples_per_side samples per side, by sampling `grid` bilinearly;
/// returns `grid` itself when already small enough.
[[nodiscard]] HeightGrid decimate(const HeightGrid& grid, int max_samples_per_side);

}  // namespace tstsim::render
