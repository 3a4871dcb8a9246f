#include "vehicles/cost/platform_model.h"

#include <cmath>
#include <utility>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/json_fields.h"

namespace tstsim::vehicles {
namespace {

struct NumberField {
  const char* key;
  double PlatformModel::*member;
  double lo, hi;  // documented bounds (docs/world.md), inclusive
  bool lo_open;   // lo itself excluded
  const char* unit;
};

// Every numeric field, by its JSON key (the member name), with its documented bounds: physically
// sensible ranges for an unmanned helicopter, so a typo (1e12 s, 1e-9 m/s) is refused at load
// time where it was written, not later as an overflowing duration.
constexpr NumberField kNumbers[] = {
    {"mass_kg", &PlatformModel::mass_kg, 0.1, 10'000, false, "kg"},
    {"cruise_speed_mps", &PlatformModel::cruise_speed_mps, 0.1, 100, false, "m/s"},
    {"loaded_speed_mps", &PlatformModel::loaded_speed_mps, 0.1, 100, false, "m/s"},
    {"carrier_speed_mps", &PlatformModel::carrier_speed_mps, 0.1, 100, false, "m/s"},
    {"climb_speed_mps", &PlatformModel::climb_speed_mps, 0.1, 50, false, "m/s"},
    {"descent_speed_mps", &PlatformModel::descent_speed_mps, 0.1, 50, false, "m/s"},
    {"max_accel_mps2", &PlatformModel::max_accel_mps2, 0.01, 50, false, "m/s^2"},
    {"max_decel_mps2", &PlatformModel::max_decel_mps2, 0.01, 50, false, "m/s^2"},
    {"takeoff_s", &PlatformModel::takeoff_s, 0, 3600, false, "s"},
    {"landing_s", &PlatformModel::landing_s, 0, 3600, false, "s"},
    {"hover_settle_s", &PlatformModel::hover_settle_s, 0, 3600, false, "s"},
    {"box_pickup_s", &PlatformModel::box_pickup_s, 0, 3600, false, "s"},
    {"box_drop_s", &PlatformModel::box_drop_s, 0, 3600, false, "s"},
    {"carrier_attach_s", &PlatformModel::carrier_attach_s, 0, 3600, false, "s"},
    {"carrier_detach_s", &PlatformModel::carrier_detach_s, 0, 3600, false, "s"},
    {"payload_capacity_kg", &PlatformModel::payload_capacity_kg, 0, 10'000, false, "kg"},
    {"box_mass_kg", &PlatformModel::box_mass_kg, 0, 10'000, false, "kg"},
    {"carrier_mass_kg", &PlatformModel::carrier_mass_kg, 0, 10'000, false, "kg"},
    {"cruise_agl_m", &PlatformModel::cruise_agl_m, 0, 10'000, true, "m"},
    {"max_altitude_m", &PlatformModel::max_altitude_m, 0, 1e9, true, "m"},
    {"clearance_m", &PlatformModel::clearance_m, 0, 1'000, false, "m"},
    {"power_hover_w", &PlatformModel::power_hover_w, 0, 1e7, false, "W"},
    {"power_per_kg_w", &PlatformModel::power_per_kg_w, 0, 1e6, false, "W/kg"},
    {"energy_capacity_j", &PlatformModel::energy_capacity_j, 0, 1e12, true, "J"},
    {"sensor_footprint_m", &PlatformModel::sensor_footprint_m, 0.1, 10'000, false, "m"},
    {"scan_speed_mps", &PlatformModel::scan_speed_mps, 0.1, 100, false, "m/s"},
    {"scan_agl_m", &PlatformModel::scan_agl_m, 0, 10'000, true, "m"},
    {"turn_s", &PlatformModel::turn_s, 0, 3600, false, "s"},
};

}  // namespace

PlatformModel rmax_model(std::string name) {
  PlatformModel m;
  m.name = std::move(name);
  return m;
}

PlatformModel parse_platform_model(const nlohmann::json& j, const std::string& where) {
  (void)object_at(j, where, "a platform object");
  PlatformModel m = rmax_model(string_at(require_key(j, "name", where), where + "/name"));
  if (m.name.empty()) throw InputError(where + "/name", "expected a name, got an empty string");
  for (const auto& [key, v] : j.items()) {
    const std::string w = json_pointer_child(where, key);
    if (key == "name") continue;
    if (key == "type") {
      m.type = string_at(v, w);
    } else if (key == "operator") {
      m.operator_name = string_at(v, w);
    } else if (key == "start_place") {
      m.start_place = string_at(v, w);
    } else if (key == "home_place") {
      if (v.is_null()) {
        m.home_place.reset();
      } else {
        m.home_place = string_at(v, w);
      }
    } else if (key == "capabilities") {
      (void)array_at(v, w, "an array of capability names");
      m.capabilities.clear();
      for (std::size_t k = 0; k < v.size(); ++k) {
        m.capabilities.insert(string_at(v[k], w + "/" + std::to_string(k)));
      }
    } else {
      const NumberField* f = nullptr;
      for (const auto& n : kNumbers) {
        if (key == n.key) f = &n;
      }
      if (f == nullptr) throw unknown_key_error(where, key, "a platform field of docs/world.md");
      const double x = number_in_range(v, w, f->lo, f->hi, f->unit, f->lo_open);
      m.*(f->member) = x;
    }
  }
  return m;
}

nlohmann::json to_json(const PlatformModel& m) {
  nlohmann::json j{{"name", m.name}, {"type", m.type}, {"operator", m.operator_name}};
  j["capabilities"] = nlohmann::json::array();
  for (const auto& c : m.capabilities) j["capabilities"].push_back(c);
  for (const auto& n : kNumbers) j[n.key] = m.*(n.member);
  j["start_place"] = m.start_place;
  j["home_place"] = m.home_place ? nlohmann::json(*m.home_place) : nlohmann::json(nullptr);
  return j;
}

PlatformState landed_at(std::string place, Vec3 ground) {
  PlatformState s;
  s.position = ground;
  s.place = std::move(place);
  s.airborne = false;
  return s;
}

}  // namespace tstsim::vehicles
