#include "vehicles/physics_cost_model.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace tstsim::vehicles {

PhysicsCostModel::PhysicsCostModel(const world::Terrain& terrain, const world::Places& places,
                                   PhysicsCostOptions options)
    : terrain_(terrain),
      places_(places),
      options_(options),
      cache_(std::make_unique<world::LegCache>(terrain)) {}

PhysicsCostModel::~PhysicsCostModel() = default;

world::PlannerOptions PhysicsCostModel::planner_options(const PlatformModel& m) const {
  world::PlannerOptions o;
  o.clearance_m = m.clearance_m;
  o.max_altitude_m = std::min(m.max_altitude_m, options_.world_max_altitude_m);
  o.margin_xy_m = options_.margin_xy_m;
  o.seed = options_.seed;
  o.max_iterations = options_.max_iterations;
  return o;
}

int PhysicsCostModel::profile_for(const PlatformModel& m) const {
  return cache_->profile(planner_options(m));
}

std::optional<Vec3> PhysicsCostModel::hover_point(const PlatformModel& m, const Vec3& ground,
                                                  double agl_m) const {
  const world::PathPlanner& planner = cache_->planner(profile_for(m));
  const auto& field = terrain_.clearance_field(m.clearance_m);
  Vec3 p{ground.x, ground.y, ground.z + agl_m};
  p.z = std::max(p.z, field.dilated_top(p.x, p.y) + m.clearance_m);
  p.z = std::max(p.z, planner.planning_box().min.z);
  // Round up to whole decimetres so equal requests hit the same cache key.
  p.z = std::ceil(p.z * 10.0 - 1e-9) / 10.0;
  if (!planner.is_valid(p)) return std::nullopt;
  return p;
}

std::optional<Vec3> PhysicsCostModel::place_ground(const std::string& name) const {
  const world::Place* p = places_.find(name);
  if (p == nullptr) return std::nullopt;
  return p->position;
}

std::optional<Vec3> PhysicsCostModel::place_position(const std::string& place) const {
  return place_ground(place);
}

const world::Polygon* PhysicsCostModel::area(const std::string& name) const {
  const world::Place* p = places_.find(name);
  if (p == nullptr || p->kind != world::PlaceKind::kArea) return nullptr;
  return &p->area;
}

TravelEstimate PhysicsCostModel::fly(const PlatformModel& m, const PlatformState& from,
                                     const Vec3& target, double agl_m,
                                     const std::optional<std::string>& place) const {
  TravelEstimate t;
  t.after = from;
  const double payload = from.payload_kg(m);
  const FlightSpeeds v = flight_speeds(m, payload, from.carrier.has_value(), from.box.has_value());
  const double power = flight_power_w(m, payload);
  double seconds = 0.0;
  // Ground under the target (a position's z is ignored: hover agl_m above the terrain).
  const Vec3 target_ground{target.x, target.y, terrain_.ground_height(target.x, target.y)};
  const auto goal = hover_point(m, target_ground, agl_m);
  if (!goal) {
    t.status = EstimateStatus::kNoPath;
    return t;
  }
  // Already hovering there: nothing to do.
  if (from.airborne && world::distance(from.position, *goal) < 0.05) {
    t.after.place = place;
    return t;
  }
  Vec3 start = from.position;
  if (!from.airborne) {
    const Vec3 g{start.x, start.y, terrain_.ground_height(start.x, start.y)};
    const auto air = hover_point(m, g, m.cruise_agl_m);
    if (!air) {
      t.status = EstimateStatus::kNoPath;
      return t;
    }
    seconds += m.takeoff_s + (air->z - g.z) / v.climb_mps;
    start = *air;
  } else {
    const Vec3 g{start.x, start.y, terrain_.ground_height(start.x, start.y)};
    const auto air = hover_point(m, g, std::max(0.0, start.z - g.z));
    if (!air) {
      t.status = EstimateStatus::kNoPath;
      return t;
    }
    seconds += (air->z - start.z) / v.climb_mps;  // climb clear if too low
    start = *air;
  }
  if (std::hypot(goal->x - start.x, goal->y - start.y) < 0.05) {
    const double dz = goal->z - start.z;
    seconds += dz >= 0 ? dz / v.climb_mps : -dz / v.descent_mps;
    t.distance_m = std::abs(dz);
  } else {
    const world::FlightPath& path = cache_->leg(profile_for(m), start, *goal);
    if (path.status != world::PathStatus::kFound) {
      t.status = EstimateStatus::kNoPath;
      return t;
    }
    seconds += path_time_s(path, v);
    t.distance_m = path.length_m;
  }
  seconds += m.hover_settle_s;
  t.duration_ns = seconds_to_ns_ceil(seconds);
  t.energy_j = seconds * power;
  t.after.position = *goal;
  t.after.airborne = true;
  t.after.place = place;
  t.after.energy_used_j = from.energy_used_j + t.energy_j;
  return t;
}

TravelEstimate PhysicsCostModel::travel(const PlatformModel& model, const PlatformState& from,
                                        const std::string& place) const {
  const auto g = place_ground(place);
  if (!g) {
    TravelEstimate t;
    t.status = EstimateStatus::kUnknownPlace;
    t.after = from;
    return t;
  }
  return fly(model, from, *g, model.cruise_agl_m, place);
}

TravelEstimate PhysicsCostModel::travel_to(const PlatformModel& model, const PlatformState& from,
                                           const Vec3& position) const {
  return fly(model, from, position, model.cruise_agl_m, std::nullopt);
}

ActionEstimate PhysicsCostModel::estimate(const PlatformModel& model, const PlatformState& before,
                                          const ActionRequest& req) const {
  return estimate_action(model, before, req, *this);
}

TravelEstimate PhysicsCostModel::return_home(const PlatformModel& model,
                                             const PlatformState& from) const {
  TravelEstimate t = CostModel::return_home(model, from);
  if (t.status == EstimateStatus::kOk && model.home_place) {
    t.after.position.z = terrain_.ground_height(t.after.position.x, t.after.position.y);
  }
  return t;
}

const world::FlightPath& PhysicsCostModel::leg(const PlatformModel& model, const std::string& from,
                                               const std::string& to) const {
  static const world::FlightPath kNone{};
  const auto a = place_ground(from), b = place_ground(to);
  if (!a || !b) return kNone;
  const auto pa = hover_point(model, *a, model.cruise_agl_m);
  const auto pb = hover_point(model, *b, model.cruise_agl_m);
  if (!pa || !pb) return kNone;
  return cache_->leg(profile_for(model), *pa, *pb);
}

PlatformState PhysicsCostModel::initial_state(const PlatformModel& model) const {
  const auto g = place_ground(model.start_place);
  if (!g)
    throw InputError("platform " + model.name + "/start_place",
                     "unknown place '" + model.start_place + "'");
  return landed_at(model.start_place, *g);
}

}  // namespace tstsim::vehicles
