#pragma once
// Small value types for world coordinates: x east, y north, z up, all in metres.

#include <cmath>
#include <vector>

namespace tstsim::world {

/// A point or vector on the ground plane (metres).
struct Vec2 {
  double x = 0.0;
  double y = 0.0;
  friend bool operator==(const Vec2&, const Vec2&) = default;
};

/// A point or vector in space (metres; z is altitude above the height datum, not above ground).
struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  friend bool operator==(const Vec3&, const Vec3&) = default;
  friend Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  friend Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  friend Vec3 operator*(const Vec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
  [[nodiscard]] double norm() const { return std::sqrt(x * x + y * y + z * z); }
  [[nodiscard]] double horizontal_norm() const { return std::hypot(x, y); }
};

[[nodiscard]] inline double distance(const Vec3& a, const Vec3& b) { return (a - b).norm(); }
[[nodiscard]] inline double distance(const Vec2& a, const Vec2& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

/// A simple polygon on the ground plane (vertices in order, not closed: last != first).
using Polygon = std::vector<Vec2>;

/// Area of a simple polygon (m^2, always >= 0).
[[nodiscard]] double polygon_area(const Polygon& poly);
/// True when `p` is inside the polygon (even-odd rule).
[[nodiscard]] bool polygon_contains(const Polygon& poly, Vec2 p);
/// Centroid of a simple polygon (vertex mean for degenerate polygons).
[[nodiscard]] Vec2 polygon_centroid(const Polygon& poly);

/// Axis-aligned box in space (metres).
struct Box3 {
  Vec3 min;
  Vec3 max;
  [[nodiscard]] bool contains(const Vec3& p) const {
    return p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y && p.z >= min.z &&
           p.z <= max.z;
  }
};

}  // namespace tstsim::world
