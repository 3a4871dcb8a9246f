#include "render/meshes.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "common/error.h"
#include "render/embedded_files.h"
#include "render/height_grid.h"
#include "render/mission_log.h"

#ifndef TSTSIM_RENDER_ASSET_DIR
#define TSTSIM_RENDER_ASSET_DIR ""
#endif

namespace tstsim::render {
namespace {

Vertex make_vertex(const Eigen::Vector3f& p, const Eigen::Vector3f& n, const Eigen::Vector3f& c,
                   float tint = 0.f) {
  return Vertex{{p.x(), p.y(), p.z()}, {n.x(), n.y(), n.z()}, {c.x(), c.y(), c.z()}, tint};
}

// Adds a flat quad (a, b, c, d counter-clockwise seen from outside).
void add_quad(MeshData& m, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
              const Eigen::Vector3f& c, const Eigen::Vector3f& d, const Eigen::Vector3f& color) {
  const Eigen::Vector3f n = (b - a).cross(c - a).normalized();
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (const auto* p : {&a, &b, &c, &d}) m.vertices.push_back(make_vertex(*p, n, color));
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

void add_triangle(MeshData& m, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                  const Eigen::Vector3f& c, const Eigen::Vector3f& color) {
  const Eigen::Vector3f n = (b - a).cross(c - a).normalized();
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (const auto* p : {&a, &b, &c}) m.vertices.push_back(make_vertex(*p, n, color));
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2});
}

bool inside_polygon(const std::vector<Eigen::Vector2d>& poly, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto& a = poly[i];
    const auto& b = poly[j];
    if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

Eigen::Vector3f lerp3(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float u) {
  return a + std::clamp(u, 0.f, 1.f) * (b - a);
}

// Appends every mesh under `node` (recursively) to the part its object name selects.
void collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent,
             HelicopterModel& model, const std::string& inherited, bool use_materials) {
  const aiMatrix4x4 tf = parent * node->mTransformation;
  std::string name = node->mName.C_Str();
  if (name.empty() || name == "defaultobject") name = inherited;
  for (unsigned k = 0; k < node->mNumMeshes; ++k) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[k]];
    std::string part = name.empty() ? std::string(mesh->mName.C_Str()) : name;
    // Default colours by part; the material's diffuse colour wins when the .mtl was found.
    Eigen::Vector3f color(0.25f, 0.25f, 0.27f);
    float tint = 0.f;
    const bool body =
        part == "fuselage" || part == "tail_boom" || part == "tail_fin" || part == "stabilizer";
    if (body) {
      color = {0.9f, 0.9f, 0.9f};
      tint = 1.f;
    } else if (part == "cockpit") {
      color = {0.15f, 0.22f, 0.3f};
    } else if (part == "main_rotor" || part == "tail_rotor") {
      color = {0.12f, 0.12f, 0.13f};
    }
    if (use_materials && scene->HasMaterials() && mesh->mMaterialIndex < scene->mNumMaterials) {
      aiColor4D kd;
      const aiMaterial* mat = scene->mMaterials[mesh->mMaterialIndex];
      aiString mat_name;
      mat->Get(AI_MATKEY_NAME, mat_name);
      if (std::string(mat_name.C_Str()) != AI_DEFAULT_MATERIAL_NAME &&
          aiGetMaterialColor(mat, AI_MATKEY_COLOR_DIFFUSE, &kd) == AI_SUCCESS)
        color = {kd.r, kd.g, kd.b};
    }
    MeshData* target = &model.body;
    if (part == "main_rotor") target = &model.main_rotor;
    if (part == "tail_rotor") target = &model.tail_rotor;
    const auto base = static_cast<std::uint32_t>(target->vertices.size());
    aiMatrix3x3 ntf(tf);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = tf * mesh->mVertices[v];
      aiVector3D n = mesh->HasNormals() ? ntf * mesh->mNormals[v] : aiVector3D(0, 0, 1);
      n.Normalize();
      target->vertices.push_back(make_vertex({p.x, p.y, p.z}, {n.x, n.y, n.z}, color, tint));
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (unsigned i = 0; i < 3; ++i) target->indices.push_back(base + face.mIndices[i]);
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c)
    collect(scene, node->mChildren[c], tf, model, name, use_materials);
}

HelicopterModel model_from_scene(const aiScene* scene, const std::string& source,
                                 bool use_materials) {
  HelicopterModel model;
  model.source = source;
  collect(scene, scene->mRootNode, aiMatrix4x4(), model, "", use_materials);
  if (model.main_rotor.vertices.empty())
    throw InputError(source, "helicopter model has no object named 'main_rotor'");
  if (model.body.vertices.empty())
    throw InputError(source, "helicopter model has no body objects (fuselage, ...)");
  auto centre = [](const MeshData& m) {
    const auto [lo, hi] = m.bounds();
    return Eigen::Vector3f(0.5f * (lo + hi));
  };
  model.main_pivot = centre(model.main_rotor);
  if (!model.tail_rotor.vertices.empty()) model.tail_pivot = centre(model.tail_rotor);
  return model;
}

constexpr unsigned kImportFlags =
    aiProcess_Triangulate | aiProcess_GenNormals | aiProcess_ValidateDataStructure;

}  // namespace

void MeshData::append(const MeshData& other, const Eigen::Affine3f& tf) {
  const auto base = static_cast<std::uint32_t>(vertices.size());
  const Eigen::Matrix3f rot = tf.linear();
  for (Vertex v : other.vertices) {
    const Eigen::Vector3f p = tf * Eigen::Vector3f(v.pos[0], v.pos[1], v.pos[2]);
    const Eigen::Vector3f n =
        (rot * Eigen::Vector3f(v.normal[0], v.normal[1], v.normal[2])).normalized();
    for (int i = 0; i < 3; ++i) {
      v.pos[i] = p[i];
      v.normal[i] = n[i];
    }
    vertices.push_back(v);
  }
  for (std::uint32_t i : other.indices) indices.push_back(base + i);
}

std::pair<Eigen::Vector3f, Eigen::Vector3f> MeshData::bounds() const {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (const Vertex& v : vertices) {
    const Eigen::Vector3f p(v.pos[0], v.pos[1], v.pos[2]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {lo, hi};
}

MeshData make_box(const Eigen::Vector3f& h, const Eigen::Vector3f& color) {
  MeshData m;
  auto p = [&](float sx, float sy, float sz) {
    return Eigen::Vector3f(sx * h.x(), sy * h.y(), sz * h.z());
  };
  add_quad(m, p(-1, -1, 1), p(1, -1, 1), p(1, 1, 1), p(-1, 1, 1), color);      // top
  add_quad(m, p(-1, -1, -1), p(-1, 1, -1), p(1, 1, -1), p(1, -1, -1), color);  // bottom
  add_quad(m, p(1, -1, -1), p(1, 1, -1), p(1, 1, 1), p(1, -1, 1), color);      // +x
  add_quad(m, p(-1, -1, -1), p(-1, -1, 1), p(-1, 1, 1), p(-1, 1, -1), color);  // -x
  add_quad(m, p(-1, 1, -1), p(-1, 1, 1), p(1, 1, 1), p(1, 1, -1), color);      // +y
  add_quad(m, p(-1, -1, -1), p(1, -1, -1), p(1, -1, 1), p(-1, -1, 1), color);  // -y
  return m;
}

MeshData make_cylinder(float radius, float height, int segments, const Eigen::Vector3f& color) {
  MeshData m;
  for (int s = 0; s < segments; ++s) {
    const float a0 = 2.f * std::numbers::pi_v<float> * s / segments;
    const float a1 = 2.f * std::numbers::pi_v<float> * (s + 1) / segments;
    const Eigen::Vector3f b0(radius * std::cos(a0), radius * std::sin(a0), 0.f);
    const Eigen::Vector3f b1(radius * std::cos(a1), radius * std::sin(a1), 0.f);
    const Eigen::Vector3f up(0.f, 0.f, height);
    add_quad(m, b0, b1, b1 + up, b0 + up, color);
    add_triangle(m, up, b0 + up, b1 + up, color);
  }
  return m;
}

MeshData make_diamond(float r, const Eigen::Vector3f& color) {
  MeshData m;
  const Eigen::Vector3f top(0, 0, r), bottom(0, 0, -r);
  const Eigen::Vector3f ring[4] = {{r, 0, 0}, {0, r, 0}, {-r, 0, 0}, {0, -r, 0}};
  for (int i = 0; i < 4; ++i) {
    const auto& a = ring[i];
    const auto& b = ring[(i + 1) % 4];
    add_triangle(m, a, b, top, color);
    add_triangle(m, b, a, bottom, color);
  }
  return m;
}

MeshData make_terrain_mesh(const HeightGrid& g, const std::vector<AreaInfo>& areas) {
  TSTSIM_DEMAND(g.nx >= 2 && g.ny >= 2);
  MeshData m;
  const float lo = g.min_height();
  const float span = std::max(g.max_height() - lo, 1.f);
  const Eigen::Vector3f kLow(0.30f, 0.48f, 0.24f), kMid(0.48f, 0.52f, 0.30f),
      kHigh(0.55f, 0.47f, 0.36f), kTop(0.80f, 0.80f, 0.78f), kArea(0.95f, 0.85f, 0.30f);
  m.vertices.reserve(static_cast<std::size_t>(g.nx) * g.ny);
  const auto c = static_cast<float>(g.cell_m);
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const float h = g.at(i, j);
      // Central differences for the normal.
      const float hx = g.at(std::min(i + 1, g.nx - 1), j) - g.at(std::max(i - 1, 0), j);
      const float hy = g.at(i, std::min(j + 1, g.ny - 1)) - g.at(i, std::max(j - 1, 0));
      const float dx = c * static_cast<float>(std::min(i + 1, g.nx - 1) - std::max(i - 1, 0));
      const float dy = c * static_cast<float>(std::min(j + 1, g.ny - 1) - std::max(j - 1, 0));
      const Eigen::Vector3f n = Eigen::Vector3f(-hx / dx, -hy / dy, 1.f).normalized();
      const float u = (h - lo) / span;
      Eigen::Vector3f col = u < 0.4f   ? lerp3(kLow, kMid, u / 0.4f)
                            : u < 0.8f ? lerp3(kMid, kHigh, (u - 0.4f) / 0.4f)
                                       : lerp3(kHigh, kTop, (u - 0.8f) / 0.2f);
      col *= 0.75f + 0.25f * n.z();  // steeper is darker (rock)
      const double x = g.origin.x() + i * g.cell_m;
      const double y = g.origin.y() + j * g.cell_m;
      for (const AreaInfo& a : areas)
        if (a.polygon.size() >= 3 && inside_polygon(a.polygon, x, y))
          col = lerp3(col, kArea, 0.35f);
      m.vertices.push_back(make_vertex({static_cast<float>(x), static_cast<float>(y), h}, n, col));
    }
  }
  m.indices.reserve(static_cast<std::size_t>(g.nx - 1) * (g.ny - 1) * 6);
  for (int j = 0; j + 1 < g.ny; ++j) {
    for (int i = 0; i + 1 < g.nx; ++i) {
      const auto a = static_cast<std::uint32_t>(j * g.nx + i);
      const auto b = a + 1;
      const auto d = static_cast<std::uint32_t>((j + 1) * g.nx + i);
      const auto e = d + 1;
      m.indices.insert(m.indices.end(), {a, b, e, a, e, d});
    }
  }
  return m;
}

HelicopterModel load_helicopter_model(const std::string& path) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, kImportFlags);
  if (scene == nullptr || scene->mRootNode == nullptr)
    throw InputError(path,
                     std::string("cannot load the helicopter model: ") + importer.GetErrorString());
  return model_from_scene(scene, path, true);
}

HelicopterModel load_default_helicopter_model() {
  const std::filesystem::path file =
      std::filesystem::path(TSTSIM_RENDER_ASSET_DIR) / "helicopter.obj";
  std::error_code ec;
  if (!std::string(TSTSIM_RENDER_ASSET_DIR).empty() && std::filesystem::exists(file, ec))
    return load_helicopter_model(file.string());
  for (const auto& f : embedded::kFiles) {
    if (f.name != "helicopter.obj") continue;
    Assimp::Importer importer;
    const aiScene* scene =
        importer.ReadFileFromMemory(f.text.data(), f.text.size(), kImportFlags, "obj");
    if (scene == nullptr || scene->mRootNode == nullptr)
      throw InputError("embedded helicopter.obj", importer.GetErrorString());
    return model_from_scene(scene, "embedded", false);
  }
  throw InputError("helicopter.obj", "no helicopter model found");
}

}  // namespace tstsim::render
