#include "vehicles/table_cost_model.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "vehicles/action_models.h"

namespace tstsim::vehicles {
namespace {

double seconds_at(const nlohmann::json& v, const std::string& where) {
  if (!v.is_number()) throw InputError(where, "expected a time in seconds, got " + v.dump());
  const double s = v.get<double>();
  if (!std::isfinite(s) || s < 0.0)
    throw InputError(where, "expected seconds >= 0, got " + v.dump());
  return s;
}

std::string ptr_escape(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

}  // namespace

TableCostModel TableCostModel::parse(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "expected a cost table object");
  for (const auto& [k, v] : j.items()) {
    if (k != "places" && k != "travel_s" && k != "symmetric" && k != "durations_s") {
      throw InputError(where + "/" + ptr_escape(k),
                       "unknown key (expected places, travel_s, symmetric, durations_s)");
    }
  }
  TableCostModel t;
  std::vector<std::string> places;
  if (j.contains("places")) {
    const auto& p = j["places"];
    if (!p.is_array()) throw InputError(where + "/places", "expected an array of place names");
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!p[i].is_string())
        throw InputError(where + "/places/" + std::to_string(i), "expected a name");
      places.push_back(p[i].get<std::string>());
      for (std::size_t q = 0; q + 1 < places.size(); ++q) {
        if (places[q] == places.back()) {
          throw InputError(where + "/places/" + std::to_string(i),
                           "duplicate place '" + places.back() + "'");
        }
      }
    }
  }
  bool symmetric = false;
  if (j.contains("symmetric")) {
    if (!j["symmetric"].is_boolean())
      throw InputError(where + "/symmetric", "expected true or false");
    symmetric = j["symmetric"].get<bool>();
  }
  if (j.contains("travel_s")) {
    const auto& tr = j["travel_s"];
    if (!tr.is_object()) throw InputError(where + "/travel_s", "expected {platform: matrix}");
    if (places.empty()) throw InputError(where + "/places", "travel_s needs the \"places\" list");
    for (const auto& [plat, mat] : tr.items()) {
      const std::string w = where + "/travel_s/" + ptr_escape(plat);
      if (!mat.is_array() || mat.size() != places.size()) {
        throw InputError(w, "expected a " + std::to_string(places.size()) + "x" +
                                std::to_string(places.size()) + " matrix (rows = from)");
      }
      for (std::size_t r = 0; r < places.size(); ++r) {
        const std::string wr = w + "/" + std::to_string(r);
        if (!mat[r].is_array() || mat[r].size() != places.size()) {
          throw InputError(wr, "expected a row of " + std::to_string(places.size()) + " entries");
        }
        for (std::size_t c = 0; c < places.size(); ++c) {
          if (mat[r][c].is_null()) continue;
          const double s = seconds_at(mat[r][c], wr + "/" + std::to_string(c));
          t.set_travel(plat, places[r], places[c], s);
          if (symmetric && !mat[c][r].is_null() && mat[c][r] != mat[r][c]) {
            throw InputError(wr + "/" + std::to_string(c),
                             "symmetric table differs from its mirror cell");
          }
          if (symmetric) t.set_travel(plat, places[c], places[r], s);
        }
      }
    }
  }
  if (j.contains("durations_s")) {
    const auto& du = j["durations_s"];
    if (!du.is_object()) throw InputError(where + "/durations_s", "expected {platform: {key: s}}");
    for (const auto& [plat, table] : du.items()) {
      const std::string w = where + "/durations_s/" + ptr_escape(plat);
      if (!table.is_object()) throw InputError(w, "expected {\"TYPE[@PLACE]\": seconds}");
      for (const auto& [key, v] : table.items()) {
        const std::string type = key.substr(0, key.find('@'));
        if (!is_known_action(type)) {
          throw InputError(w + "/" + ptr_escape(key), "unknown action type '" + type + "'");
        }
        t.set_duration(plat, key, seconds_at(v, w + "/" + ptr_escape(key)));
      }
    }
  }
  return t;
}

void TableCostModel::set_travel(const std::string& platform, const std::string& from,
                                const std::string& to, double seconds) {
  travel_[platform][{from, to}] = seconds;
}

void TableCostModel::set_duration(const std::string& platform, const std::string& key,
                                  double seconds) {
  durations_[platform][key] = seconds;
}

std::optional<double> TableCostModel::travel_s(const PlatformModel& m, const std::string& from,
                                               const std::string& to) const {
  if (from == to) return 0.0;
  for (const std::string& k : {m.name, m.type, std::string("*")}) {
    auto it = travel_.find(k);
    if (it == travel_.end()) continue;
    auto c = it->second.find({from, to});
    if (c != it->second.end()) return c->second;
  }
  return std::nullopt;
}

std::optional<double> TableCostModel::duration_s(const PlatformModel& m,
                                                 const std::vector<std::string>& keys) const {
  for (const auto& key : keys) {
    for (const std::string& k : {m.name, m.type, std::string("*")}) {
      auto it = durations_.find(k);
      if (it == durations_.end()) continue;
      auto c = it->second.find(key);
      if (c != it->second.end()) return c->second;
    }
  }
  return std::nullopt;
}

TravelEstimate TableCostModel::travel(const PlatformModel& model, const PlatformState& from,
                                      const std::string& place) const {
  TravelEstimate t;
  t.after = from;
  if (!from.place) {
    t.status = EstimateStatus::kBadState;
    return t;
  }
  const auto s = travel_s(model, *from.place, place);
  if (!s) {
    t.status = EstimateStatus::kUnknownPlace;
    return t;
  }
  t.duration_ns = seconds_to_ns_ceil(*s);
  t.energy_j = *s * model.power_hover_w;
  t.after.place = place;
  t.after.airborne = *from.place != place || from.airborne;
  t.after.energy_used_j += t.energy_j;
  return t;
}

TravelEstimate TableCostModel::travel_to(const PlatformModel&, const PlatformState& from,
                                         const Vec3& position) const {
  TravelEstimate t;
  t.after = from;
  if (!(world::distance(from.position, position) < 1e-9)) t.status = EstimateStatus::kUnknownPlace;
  return t;
}

std::optional<Vec3> TableCostModel::place_position(const std::string&) const {
  return std::nullopt;
}

TravelEstimate TableCostModel::return_home(const PlatformModel& model,
                                           const PlatformState& from) const {
  if (!model.home_place) {
    TravelEstimate t;
    t.after = from;
    return t;
  }
  return travel(model, from, *model.home_place);
}

ActionEstimate TableCostModel::estimate(const PlatformModel& model, const PlatformState& before,
                                        const ActionRequest& req) const {
  ActionEstimate e;
  auto fail = [&](EstimateStatus s, std::string why) {
    ActionEstimate f;
    f.status = s;
    f.reason = std::move(why);
    return f;
  };
  if (!is_known_action(req.type))
    return fail(EstimateStatus::kUnknownAction, "unknown action type '" + req.type + "'");
  for (auto cap : required_capabilities(req.type)) {
    if (!model.has(cap))
      return fail(EstimateStatus::kIncapable, model.name + " lacks '" + std::string(cap) + "'");
  }
  if (!before.place)
    return fail(EstimateStatus::kBadState, "table model: platform not at a named place");
  const bool moves = req.type != action::kScanArea;
  // Start and end places of the action.
  std::string start = req.from;
  std::string end = req.to;
  if (req.type == action::kFlyTo) start = *before.place;
  if (req.type == action::kScanArea) start = end = req.area;
  if (start.empty()) start = *before.place;
  if (end.empty()) return fail(EstimateStatus::kUnknownPlace, req.type + ": needs a destination");
  e.start_place = start;
  e.end_place = end;
  if (req.type == action::kFlyTo) {
    e.travel.after = before;
  } else {
    e.travel = travel(model, before, start);
    if (e.travel.status != EstimateStatus::kOk)
      return fail(e.travel.status, req.type + ": no tabled travel to '" + start + "'");
  }
  std::vector<std::string> keys;
  if (!req.from.empty() && !req.to.empty())
    keys.push_back(req.type + "@" + req.from + ">" + req.to);
  if (!req.area.empty()) keys.push_back(req.type + "@" + req.area);
  if (!req.to.empty()) keys.push_back(req.type + "@" + req.to);
  keys.push_back(req.type);
  std::optional<double> d = duration_s(model, keys);
  if (!d && moves) d = travel_s(model, start, end);
  if (!d)
    return fail(EstimateStatus::kUnknownAction,
                req.type + ": no tabled duration for " + model.name);
  e.duration_ns = seconds_to_ns_ceil(*d);
  e.energy_j = *d * model.power_hover_w;
  e.after = e.travel.after;
  e.after.place = end;
  e.after.airborne = true;
  e.after.box.reset();
  e.after.carrier.reset();
  e.after.energy_used_j = before.energy_used_j + e.travel.energy_j + e.energy_j;
  return e;
}

}  // namespace tstsim::vehicles
