#include "render/height_grid.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "render/mission_log.h"
#include "world/heightmap.h"

namespace tstsim::render {

double HeightGrid::height_at(double x, double y) const {
  TSTSIM_DEMAND(nx >= 1 && ny >= 1);
  const double fx = std::clamp((x - origin.x()) / cell_m, 0.0, static_cast<double>(nx - 1));
  const double fy = std::clamp((y - origin.y()) / cell_m, 0.0, static_cast<double>(ny - 1));
  const int i0 = std::min(static_cast<int>(fx), std::max(nx - 2, 0));
  const int j0 = std::min(static_cast<int>(fy), std::max(ny - 2, 0));
  const int i1 = std::min(i0 + 1, nx - 1);
  const int j1 = std::min(j0 + 1, ny - 1);
  const double u = fx - i0;
  const double v = fy - j0;
  const double h0 = at(i0, j0) * (1 - u) + at(i1, j0) * u;
  const double h1 = at(i0, j1) * (1 - u) + at(i1, j1) * u;
  return h0 * (1 - v) + h1 * v;
}

float HeightGrid::min_height() const {
  return heights.empty() ? 0.f : *std::min_element(heights.begin(), heights.end());
}

float HeightGrid::max_height() const {
  return heights.empty() ? 0.f : *std::max_element(heights.begin(), heights.end());
}

HeightGrid flat_grid(double x0, double y0, double x1, double y1, double z) {
  HeightGrid g;
  const double extent = std::max({x1 - x0, y1 - y0, 1.0});
  g.cell_m = extent / 16.0;
  g.nx = static_cast<int>(std::ceil((x1 - x0) / g.cell_m)) + 1;
  g.ny = static_cast<int>(std::ceil((y1 - y0) / g.cell_m)) + 1;
  g.nx = std::max(g.nx, 2);
  g.ny = std::max(g.ny, 2);
  g.origin = {x0, y0};
  g.heights.assign(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny),
                   static_cast<float>(z));
  return g;
}

HeightGrid load_height_grid(const TerrainRef& terrain) {
  world::HeightmapSpec spec;
  spec.metres_per_pixel = terrain.metres_per_pixel;
  spec.height_scale = terrain.height_scale;
  spec.height_offset = terrain.height_offset;
  spec.origin = {terrain.origin.x(), terrain.origin.y()};
  const world::Heightmap map = world::Heightmap::load(terrain.heightmap, spec);
  if (map.width() < 2 || map.height() < 2)
    throw InputError(terrain.heightmap, "heightmap must be at least 2 x 2 pixels");
  HeightGrid g;
  g.nx = map.width();
  g.ny = map.height();
  g.cell_m = map.metres_per_pixel();
  g.origin = {map.origin().x, map.origin().y};
  g.heights.reserve(map.heights().size());
  for (double h : map.heights()) g.heights.push_back(static_cast<float>(h));
  return g;
}

HeightGrid decimate(const HeightGrid& grid, int max_samples_per_side) {
  TSTSIM_DEMAND(max_samples_per_side >= 2);
  if (grid.nx <= max_samples_per_side && grid.ny <= max_samples_per_side) return grid;
  const double extent = std::max(grid.width_m(), grid.depth_m());
  HeightGrid g;
  g.cell_m = extent / (max_samples_per_side - 1);
  g.nx = std::max(2, static_cast<int>(std::floor(grid.width_m() / g.cell_m + 1e-9)) + 1);
  g.ny = std::max(2, static_cast<int>(std::floor(grid.depth_m() / g.cell_m + 1e-9)) + 1);
  g.origin = grid.origin;
  g.heights.resize(static_cast<std::size_t>(g.nx) * g.ny);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      g.heights[static_cast<std::size_t>(j) * g.nx + i] = static_cast<float>(
          grid.height_at(g.origin.x() + i * g.cell_m, g.origin.y() + j * g.cell_m));
  return g;
}

}  // namespace tstsim::render
