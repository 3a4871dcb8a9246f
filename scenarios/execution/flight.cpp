// Action programs flown on the ODE bodies: the steps of each action type (waits, flights, cargo
// operations), the flights themselves (spool-up, take-off, path, settling hover) and the legs
// recorded against the cost model's prediction.
#include <algorithm>
#include <cmath>

#include "scenarios/execution/executor.h"
#include "tst/action_types.h"
#include "vehicles/cost/action_models.h"

namespace tstsim::scenarios::execution {

// ---------------------------------------------------------------------------------------------
// Plans

std::string Executor::start_place(NodeId n) const {
  const auto& nd = tst_.node(n);
  if (nd.action == action::kFlyTo) return {};
  if (nd.action == action::kScanArea) return {};
  return text_param(nd, "from");
}

vehicles::SpeedProfile Executor::profile_for(const Agent& ag, const vehicles::PlatformState& st,
                                             double speed_override) const {
  const auto& m = *ag.model;
  const auto v =
      vehicles::flight_speeds(m, st.payload_kg(m), st.carrier.has_value(), st.box.has_value());
  vehicles::SpeedProfile p;
  p.cruise_speed_mps = (speed_override > 0 ? speed_override : v.horizontal_mps) * ag.speed_factor;
  p.accel_mps2 = std::min(v.accel_mps2, v.decel_mps2);
  p.climb_speed_mps = v.climb_mps * ag.speed_factor;
  return p;
}

const world::FlightPath* Executor::plan_leg(const vehicles::PlatformModel& m, const Vec3& from,
                                            const Vec3& to) {
  auto& planner = planners_[m.type];
  if (!planner)
    planner = std::make_unique<world::PathPlanner>(*s_.terrain, pcm_->planner_options(m));
  adhoc_paths_.push_back(planner->plan(from, to));
  return &adhoc_paths_.back();
}

std::vector<Step> Executor::action_program(Agent& ag, NodeId n) {
  const auto& nd = tst_.node(n);
  const auto& m = *ag.model;
  const std::string P = ag.name;
  const std::string box = text_param(nd, "box"), car = text_param(nd, "carrier");
  const std::string from = text_param(nd, "from"), to = text_param(nd, "to");
  std::vector<Step> prog;
  auto wait = [&](double s) {
    Step st;
    st.kind = Step::Kind::kWait;
    st.wait_ns = vehicles::seconds_to_ns_ceil(s);
    prog.push_back(st);
  };
  auto fly = [&](const std::string& place) {
    Step st;
    st.kind = Step::Kind::kFly;
    st.place = place;
    st.action = nd.action;
    prog.push_back(st);
  };
  auto op = [&](std::function<std::string()> f) {
    Step st;
    st.kind = Step::Kind::kOp;
    st.op = std::move(f);
    prog.push_back(st);
  };
  auto check = [](const carrier::CargoResult& r, const std::string& what) -> std::string {
    if (r.ok()) return {};
    std::string why = what + ": " + carrier::to_string(r.status);
    if (r.status == carrier::CargoStatus::kRejected)
      why += std::string(" (") + carrier::to_string(r.custody) + ")";
    return why;
  };
  carrier::CargoSystem* cargo = cargo_.get();
  Agent* a = &ag;
  if (nd.action == action::kFlyTo) {
    fly(to.empty() ? text_param(nd, "place") : to);
  } else if (nd.action == action::kLoadBox || nd.action == action::kDeliverBox ||
             nd.action == action::kUnloadDeliver) {
    wait(m.box_pickup_s);
    if (nd.action == action::kUnloadDeliver) {
      op([=] {
        auto r = check(cargo->unload_box(box, P), "unload " + box);
        if (r.empty()) a->nominal.box = box;
        return r;
      });
    } else {
      op([=] {
        auto r = check(cargo->pick_box(box, P), "pick " + box);
        if (r.empty()) a->nominal.box = box;
        return r;
      });
    }
    fly(to);
    wait(m.box_drop_s);
    if (nd.action == action::kLoadBox) {
      op([=] {
        const carrier::Carrier* c = cargo->carrier(car);
        if (c == nullptr) return std::string("no carrier ") + car;
        for (int slot = 0; slot < c->slot_count(); ++slot) {
          if (cargo->ledger().box_in_slot(car, slot)) continue;
          auto r = check(cargo->load_box(box, car, slot, P), "load " + box);
          if (r.empty()) a->nominal.box.reset();
          return r;
        }
        return std::string("carrier ") + car + " is full";
      });
    } else {
      op([=] {
        auto r = check(cargo->deliver_box(box, P, to), "deliver " + box);
        if (r.empty()) a->nominal.box.reset();
        return r;
      });
    }
  } else if (nd.action == action::kFlyCarrier) {
    wait(m.carrier_attach_s);
    op([=] {
      auto r = check(cargo->attach_carrier(car, P), "attach " + car);
      if (r.empty()) a->nominal.carrier = car;
      return r;
    });
    fly(to);
    wait(m.carrier_detach_s);
    op([=] {
      auto r = check(cargo->detach_carrier(car, to), "detach " + car);
      if (r.empty()) a->nominal.carrier.reset();
      return r;
    });
  } else if (nd.action == action::kScanArea) {
    const world::Place* area = s_.places.find(text_param(nd, "area"));
    if (area != nullptr && area->area.size() >= 3) {
      const auto cov = vehicles::lawnmower(area->area, m.sensor_footprint_m);
      Step st;
      st.kind = Step::Kind::kFly;
      st.action = nd.action;
      st.speed_override_mps = m.scan_speed_mps;
      for (std::size_t i = 0; i < cov.waypoints.size(); ++i) {
        const auto& w = cov.waypoints[i];
        // Dense samples so straight segments between hover points keep the height above ground.
        if (i > 0) {
          const auto& pw = cov.waypoints[i - 1];
          const double len = std::hypot(w.x - pw.x, w.y - pw.y);
          const int k = static_cast<int>(len / 40.0);
          for (int j = 1; j < k; ++j) {
            const double f = static_cast<double>(j) / k;
            const Vec3 g{pw.x + f * (w.x - pw.x), pw.y + f * (w.y - pw.y), 0};
            if (auto hp = pcm_->hover_point(m, {g.x, g.y, ground_(g.x, g.y)}, m.scan_agl_m))
              st.points.push_back(*hp);
          }
        }
        if (auto hp = pcm_->hover_point(m, {w.x, w.y, ground_(w.x, w.y)}, m.scan_agl_m))
          st.points.push_back(*hp);
      }
      if (!st.points.empty()) prog.push_back(st);
    }
  }
  return prog;
}

void Executor::start_fly(Agent& ag, const Step& st) {
  const auto& m = *ag.model;
  std::optional<Vec3> goal;
  std::vector<Vec3> path;
  if (!st.place.empty()) {
    const world::Place* p = s_.places.find(st.place);
    if (p != nullptr) goal = pcm_->hover_point(m, p->position, m.cruise_agl_m);
  } else if (!st.points.empty()) {
    goal = st.points.back();
  }
  auto fail = [&](const std::string& why) {
    if (ag.phase == Phase::kAction) {
      end_node(ag, NodeStatus::kFailed, why);
    } else {
      platform_failed(ag, why);
    }
  };
  if (!goal)
    return fail("no hover point at " + (st.place.empty() ? std::string("scan area") : st.place));
  // The cost model's prediction for this flight, from the nominal state.
  vehicles::TravelEstimate pred;
  if (!st.place.empty()) {
    pred = pcm_->travel(m, ag.nominal, st.place);
  } else {
    pred = pcm_->travel_to(m, ag.nominal, *goal);
  }
  // The air point the flight starts from (take-off point when landed).
  Vec3 start = ag.nominal.position;
  const bool landed = !ag.nominal.airborne;
  {
    // Take-off point when landed; when airborne, climb clear first if too low (as the model).
    const double g = ground_(start.x, start.y);
    const auto air = pcm_->hover_point(m, {start.x, start.y, g},
                                       landed ? m.cruise_agl_m : std::max(0.0, start.z - g));
    if (!air) return fail("no take-off point");
    start = *air;
  }
  if (st.points.size() > 1) {
    path = st.points;
  } else if (std::hypot(goal->x - start.x, goal->y - start.y) < 0.05) {
    path = {start, *goal};
  } else {
    const world::FlightPath* fp = nullptr;
    if (!st.place.empty() && ag.nominal.place && (landed || ag.nominal.airborne)) {
      const world::Place* from = s_.places.find(*ag.nominal.place);
      const auto hp = from ? pcm_->hover_point(m, from->position, m.cruise_agl_m) : std::nullopt;
      if (hp && world::distance(*hp, start) < 0.05) fp = &pcm_->leg(m, *ag.nominal.place, st.place);
    }
    if (fp == nullptr || fp->status != world::PathStatus::kFound) fp = plan_leg(m, start, *goal);
    if (fp->status != world::PathStatus::kFound)
      return fail("no flight path to " +
                  (st.place.empty() ? std::string("the scan area") : st.place));
    path = fp->waypoints;
  }
  ag.fly_points.clear();
  for (const auto& p : path) ag.fly_points.push_back(to_eigen(p));
  ag.fly_profile = profile_for(ag, ag.nominal, st.speed_override_mps);
  ag.leg = LegRecord{};
  ag.leg.platform = ag.name;
  ag.leg.node = tst_.node(ag.current).name;
  ag.leg.action = st.action;
  ag.leg.load = ag.nominal.carrier ? "carrier" : ag.nominal.box ? "box" : "empty";
  ag.leg.predicted_s = pred.status == vehicles::EstimateStatus::kOk ? seconds(pred.duration_ns) : 0;
  ag.leg.predicted_motion_s =
      std::max(0.0, ag.leg.predicted_s - (pred.duration_ns > 0 ? m.hover_settle_s : 0.0));
  for (std::size_t i = 1; i < path.size(); ++i)
    ag.leg.path_length_m += world::distance(path[i], path[i - 1]);
  ag.fly_start_ns = now();
  ag.in_leg = st.speed_override_mps <= 0;  // scans are validated per action, not as legs
  if (log_) {
    nlohmann::ordered_json pts = nlohmann::ordered_json::array();
    for (const auto& p : path) pts.push_back({p.x, p.y, p.z});
    log_->line(now(), "path",
               {{"platform", ag.name}, {"node", ag.leg.node}, {"kind", "planned"}, {"points", pts}},
               2);
  }
  // Nominal state once settled there.
  ag.nominal_next = ag.nominal;
  ag.nominal_next.position = *goal;
  ag.nominal_next.airborne = true;
  if (!st.place.empty()) {
    ag.nominal_next.place = st.place;
  } else {
    ag.nominal_next.place.reset();
  }
  if (landed && ag.heli->mode() == vehicles::FlightMode::kLanded) {
    ag.fly_stage = FlyStage::kSpool;
    const std::uint64_t id = ag.program_id;
    at(now() + vehicles::seconds_to_ns_ceil(m.takeoff_s), [this, a = &ag, id] {
      if (a->program_id != id || !a->alive || a->fly_stage != FlyStage::kSpool) return;
      fly_stage_done(*a);
    });
    return;
  }
  ag.fly_stage = FlyStage::kTakeoff;  // airborne: go straight to the path
  fly_stage_done(ag);
}

void Executor::fly_stage_done(Agent& ag) {
  auto& h = *ag.heli;
  if (ag.fly_stage == FlyStage::kSpool) {
    ag.fly_stage = FlyStage::kTakeoff;
    const Vector3d p = h.position();
    const double agl = ag.fly_points.front().z() - ground_(p.x(), p.y()) - h.params().skid_height_m;
    const auto r = h.takeoff(std::max(1.0, agl), ag.fly_profile);
    if (r != vehicles::CommandResult::kAccepted) {
      platform_failed(ag, std::string("take-off refused: ") + vehicles::to_string(r));
    }
    return;
  }
  if (ag.fly_stage == FlyStage::kTakeoff) {
    ag.fly_stage = FlyStage::kPath;
    const auto r = h.fly_path(ag.fly_points, ag.fly_profile);
    if (r != vehicles::CommandResult::kAccepted) {
      platform_failed(ag, std::string("path refused: ") + vehicles::to_string(r));
      return;
    }
    // When the reference reaches the goal (the controller switches to a hold on arrival).
    ag.ref_end_ns = now() + vehicles::seconds_to_ns_ceil(h.controller().path().duration_s());
    return;
  }
  if (ag.fly_stage == FlyStage::kPath) {
    // Arrived (the helicopter's criterion: close, slow, reference done). The model charges a
    // settling hover after every flight: hover out what is left of it.
    ag.fly_stage = FlyStage::kSettle;
    ag.leg.flown_s = seconds(now() - ag.fly_start_ns);
    const std::int64_t settle_end =
        ag.ref_end_ns + vehicles::seconds_to_ns_ceil(ag.model->hover_settle_s);
    const std::uint64_t id = ag.program_id;
    at(std::max(now(), settle_end), [this, a = &ag, id] {
      if (a->program_id != id || !a->alive || a->fly_stage != FlyStage::kSettle) return;
      fly_stage_done(*a);
    });
    return;
  }
  // Settled.
  ag.fly_stage = FlyStage::kNone;
  ag.nominal.position = ag.nominal_next.position;
  ag.nominal.airborne = true;
  ag.nominal.place = ag.nominal_next.place;
  if (ag.in_leg) {
    ag.leg.settled_s = seconds(now() - ag.fly_start_ns);
    result_.legs.push_back(ag.leg);
    ag.in_leg = false;
  }
  step_done(ag);
}

void Executor::check_flights() {
  for (const auto& name : team_) {
    Agent& ag = *agents_[name];
    if (!ag.alive) continue;
    auto& h = *ag.heli;
    if (h.failed()) {
      platform_failed(ag, std::string("flight failure: ") + vehicles::to_string(h.status()));
      continue;
    }
    if ((ag.fly_stage == FlyStage::kTakeoff || ag.fly_stage == FlyStage::kPath) &&
        h.status() == vehicles::FlightStatus::kSucceeded) {
      fly_stage_done(ag);
    }
  }
}

}  // namespace tstsim::scenarios::execution
