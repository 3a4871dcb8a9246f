#pragma once
// CPU-side triangle meshes: primitives for markers, the terrain mesh from a height grid, and the
// helicopter model loaded with assimp.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tstsim::render {

struct AreaInfo;
struct HeightGrid;

/// One vertex as uploaded to GL (interleaved, 40 bytes).
struct Vertex {
  float pos[3];     ///< Model frame (m).
  float normal[3];  ///< Unit normal.
  float color[3];   ///< Linear RGB 0..1.
  float tint;       ///< 1: the colour is multiplied by the draw's tint (platform colour).
};

/// An indexed triangle list.
struct MeshData {
  std::vector<Vertex> vertices;
  std::vector<std::uint32_t> indices;

  /// Appends `other` transformed by `tf` (normals by its rotation).
  void append(const MeshData& other, const Eigen::Affine3f& tf = Eigen::Affine3f::Identity());
  [[nodiscard]] std::size_t triangle_count() const { return indices.size() / 3; }
  /// Axis-aligned bounds of the vertices (min, max).
  [[nodiscard]] std::pair<Eigen::Vector3f, Eigen::Vector3f> bounds() const;
};

/// A box centred on the origin with the given half extents, flat-shaded.
[[nodiscard]] MeshData make_box(const Eigen::Vector3f& half, const Eigen::Vector3f& color);
/// A vertical cylinder from z = 0 to z = height.
[[nodiscard]] MeshData make_cylinder(float radius, float height, int segments,
                                     const Eigen::Vector3f& color);
/// An octahedron ("diamond") of the given radius centred on the origin.
[[nodiscard]] MeshData make_diamond(float radius, const Eigen::Vector3f& color);

/// The terrain as a smooth-shaded grid mesh (2 triangles per cell) coloured by height and
/// slope; vertices inside a scan area are tinted.
[[nodiscard]] MeshData make_terrain_mesh(const HeightGrid& grid,
                                         const std::vector<AreaInfo>& areas);

/// The helicopter split into its rigid body and the two rotors, each with the point and axis it
/// spins about (model frame: x forward, y left, z up, metres).
struct HelicopterModel {
  MeshData body;  ///< Fuselage etc.; vertices with tint = 1 take the platform colour.
  MeshData main_rotor;
  Eigen::Vector3f main_pivot{0.f, 0.f, 0.f};
  MeshData tail_rotor;
  Eigen::Vector3f tail_pivot{0.f, 0.f, 0.f};
  std::string source;  ///< File it was loaded from (or "embedded").
};

/// Loads a helicopter model (OBJ or anything assimp reads) whose objects are named fuselage,
/// cockpit, tail_boom, tail_fin, stabilizer, mast, skids, main_rotor, tail_rotor. Throws
/// InputError when the file cannot be read or has no main_rotor.
[[nodiscard]] HelicopterModel load_helicopter_model(const std::string& path);

/// render/assets/helicopter.obj from the source tree when present, else the copy embedded in
/// the binary at build time.
[[nodiscard]] HelicopterModel load_default_helicopter_model();

}  // namespace tstsim::render
