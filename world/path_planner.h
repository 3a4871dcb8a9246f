#pragma once
// Collision-free flight paths over the terrain in a 3-D box over the area and the altitude
// limits. A query tries, in order: the straight segment (fast path); a roadmap reused across
// queries (deterministic Halton samples, k-nearest links, A*); OMPL RRTConnect when the roadmap
// cannot connect. The shorter of that and a straight "climb over" path wins; OMPL's simplifier
// and a greedy shortcut clean the result. OMPL types stay inside world/ (pimpl). Deterministic:
// each RRTConnect run seeds its own OMPL random streams from (options.seed, the endpoints) and
// stops after a fixed number of iterations, so a leg's path does not depend on query order.

#include <cstdint>
#include <memory>
#include <vector>

#include "world/geometry.h"

namespace tstsim::world {

class Terrain;

enum class PathStatus { kFound, kNoPath, kInvalidStart, kInvalidGoal };

[[nodiscard]] const char* to_string(PathStatus s);

/// A planned flight path. Only meaningful when status == kFound.
struct FlightPath {
  PathStatus status = PathStatus::kNoPath;
  std::vector<Vec3> waypoints;  ///< From start to goal inclusive (straight segments between).
  double length_m = 0.0;        ///< Sum of segment lengths (m).
  double horizontal_m = 0.0;    ///< Sum of horizontal segment lengths (m).
  double climb_m = 0.0;         ///< Total ascent (m).
  double descent_m = 0.0;       ///< Total descent (m).
  bool straight = false;        ///< The direct segment was valid (no planning needed).
};

/// Planner settings; altitudes are absolute (m above the height datum).
struct PlannerOptions {
  double clearance_m = 10.0;        ///< Minimum distance to any occupied voxel (m).
  double min_altitude_m = -1e9;     ///< Lower altitude limit (m); terrain clearance still applies.
  double max_altitude_m = 1e9;      ///< Upper altitude limit (m); clipped to the planning box.
  double margin_xy_m = 0.0;         ///< Planning box = terrain xy bounds shrunk by this (m).
  std::uint32_t seed = 1;           ///< Base seed of the OMPL random streams.
  unsigned max_iterations = 20000;  ///< RRTConnect iterations before giving up (kNoPath).
  unsigned simplify_rounds = 2;     ///< Shortcutting passes (bounded, deterministic).
  double range_m = 0.0;             ///< RRT step (m); 0 = 1/20 of the box's largest extent.
  /// Roadmap reused across queries (built on the first query that needs it): this many nodes
  /// (deterministic Halton samples above the terrain), each linked to its k nearest.
  /// 0 = no roadmap (RRTConnect only).
  unsigned roadmap_nodes = 1500;
  unsigned roadmap_k = 12;
};

/// Plans paths over one terrain. The terrain must outlive the planner. plan() is const and
/// thread-safe (each call builds its own OMPL objects).
class PathPlanner {
 public:
  PathPlanner(const Terrain& terrain, PlannerOptions options);
  ~PathPlanner();
  PathPlanner(PathPlanner&&) noexcept;
  PathPlanner& operator=(PathPlanner&&) noexcept;
  PathPlanner(const PathPlanner&) = delete;
  PathPlanner& operator=(const PathPlanner&) = delete;

  /// Plan from `start` to `goal`. Never throws for a normal outcome (status says it).
  [[nodiscard]] FlightPath plan(const Vec3& start, const Vec3& goal) const;
  /// The validity test used for states: inside the planning box and clear of the terrain.
  [[nodiscard]] bool is_valid(const Vec3& p) const;
  /// Dense check of a straight segment at the planner's collision-check spacing.
  [[nodiscard]] bool segment_valid(const Vec3& a, const Vec3& b) const;
  /// Collision-check spacing along segments (m): voxel / 4.
  [[nodiscard]] double check_spacing_m() const;
  [[nodiscard]] const PlannerOptions& options() const;
  /// The planning box (terrain xy bounds minus margin, altitude limits).
  [[nodiscard]] Box3 planning_box() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Fill in length/horizontal/climb/descent from waypoints.
void compute_path_metrics(FlightPath& path);

}  // namespace tstsim::world
