#include "world/places.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/json_fields.h"
#include "world/terrain.h"

namespace tstsim::world {
namespace {

constexpr std::pair<PlaceKind, std::string_view> kKindNames[] = {
    {PlaceKind::kDepot, "depot"},       {PlaceKind::kCarrierStart, "carrier-start"},
    {PlaceKind::kSurvivor, "survivor"}, {PlaceKind::kArea, "area"},
    {PlaceKind::kOperator, "operator"}, {PlaceKind::kStart, "start"},
    {PlaceKind::kOther, "other"},
};

// A coordinate (m) within the documented bound.
double coordinate_at(const nlohmann::json& j, const std::string& where) {
  return number_in_range(j, where, -kMaxPlaceCoordinateM, kMaxPlaceCoordinateM, "m");
}

Vec2 xy_at(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() < 2 || j.size() > 3) {
    throw InputError(where, "expected [x, y] in metres, got " + j.dump());
  }
  return {coordinate_at(j[0], where + "/0"), coordinate_at(j[1], where + "/1")};
}

}  // namespace

std::string_view to_string(PlaceKind kind) {
  for (const auto& [k, n] : kKindNames) {
    if (k == kind) return n;
  }
  return "other";
}

std::optional<PlaceKind> place_kind_from_string(std::string_view s) {
  for (const auto& [k, n] : kKindNames) {
    if (n == s) return k;
  }
  return std::nullopt;
}

void Places::add(Place place, const std::string& where) {
  if (place.name.empty()) throw InputError(where, "place name must not be empty");
  if (find(place.name) != nullptr)
    throw InputError(where, "duplicate place name '" + place.name + "' (first given as place " +
                                std::to_string(index_.find(place.name)->second) +
                                ", counting from 0)");
  if (place.kind == PlaceKind::kArea) {
    if (place.area.size() < 3) throw InputError(where, "an area needs a polygon of >= 3 vertices");
    if (polygon_area(place.area) <= 0.0) throw InputError(where, "area polygon has zero area");
    const Vec2 c = polygon_centroid(place.area);
    place.position.x = c.x;
    place.position.y = c.y;
  }
  index_.emplace(place.name, places_.size());
  places_.push_back(std::move(place));
}

const Place* Places::find(std::string_view name) const {
  const auto it = index_.find(name);
  return it == index_.end() ? nullptr : &places_[it->second];
}

const Place& Places::at(std::string_view name, const std::string& where) const {
  const Place* p = find(name);
  if (p == nullptr) throw InputError(where, "unknown place '" + std::string(name) + "'");
  return *p;
}

std::vector<std::string> Places::names_of(PlaceKind kind) const {
  std::vector<std::string> out;
  for (const auto& p : places_) {
    if (p.kind == kind) out.push_back(p.name);
  }
  return out;
}

void Places::set_ground_heights(const Terrain& terrain) {
  for (auto& p : places_) p.position.z = terrain.ground_height(p.position.x, p.position.y);
}

Places parse_places(const nlohmann::json& j, const std::string& where, const Terrain* terrain) {
  (void)array_at(j, where, "an array of places");
  Places places;
  for (std::size_t k = 0; k < j.size(); ++k) {
    const std::string w = where + "/" + std::to_string(k);
    const auto& e = object_at(j[k], w, "a place object");
    only_keys(e, w, {"name", "kind", "at", "polygon", "z"});
    Place p;
    p.name = string_at(require_key(e, "name", w), w + "/name", "a place name");
    const std::string kind_text = string_at(require_key(e, "kind", w), w + "/kind", "a kind");
    const auto kind = place_kind_from_string(kind_text);
    if (!kind) {
      throw InputError(w + "/kind", "unknown kind '" + kind_text +
                                        "' (expected depot, carrier-start, survivor, area, "
                                        "operator, start, other)");
    }
    p.kind = *kind;
    if (p.kind == PlaceKind::kArea) {
      if (!e.contains("polygon") || !e["polygon"].is_array()) {
        throw InputError(w + "/polygon", "an area needs \"polygon\": [[x, y], ...]");
      }
      for (std::size_t v = 0; v < e["polygon"].size(); ++v) {
        p.area.push_back(xy_at(e["polygon"][v], w + "/polygon/" + std::to_string(v)));
      }
    } else {
      if (!e.contains("at")) throw InputError(w, "missing key \"at\" (the place's [x, y], m)");
      const Vec2 xy = xy_at(e["at"], w + "/at");
      p.position = {xy.x, xy.y, 0.0};
      if (e.contains("polygon")) throw InputError(w + "/polygon", "only areas have polygons");
    }
    if (e.contains("z")) p.position.z = coordinate_at(e["z"], w + "/z");
    places.add(std::move(p), w);
  }
  if (terrain != nullptr) places.set_ground_heights(*terrain);
  return places;
}

nlohmann::json places_to_json(const Places& places) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& p : places.all()) {
    nlohmann::json e{{"name", p.name}, {"kind", std::string(to_string(p.kind))}};
    if (p.kind == PlaceKind::kArea) {
      nlohmann::json poly = nlohmann::json::array();
      for (const auto& v : p.area) poly.push_back({v.x, v.y});
      e["polygon"] = poly;
    } else {
      e["at"] = {p.position.x, p.position.y};
    }
    out.push_back(e);
  }
  return out;
}

}  // namespace tstsim::world
