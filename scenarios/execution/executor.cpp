// The executor's frame: setup of the physics world, the helicopters, the cargo and the dispatch
// conditions; the main loop that steps the physics between DES events and the executor's agenda;
// the result assembled at the end; execute_mission.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include "common/error.h"
#include "des/random.h"
#include "scenarios/execution/executor.h"

namespace tstsim::scenarios::execution {

// ---------------------------------------------------------------------------------------------
// Setup

void Executor::setup() {
  pcm_ = dynamic_cast<const vehicles::PlannedPathCostModel*>(s_.cost_model.get());
  if (pcm_ == nullptr || !s_.terrain) {
    throw InputError(s_.path + "#/cost_model",
                     "execution needs the physics cost model and a terrain (kind \"physics\")");
  }
  TSTSIM_DEMAND(alloc_.status == delegation::AllocationStatus::kAllocated);
  const world::Terrain* terrain = s_.terrain.get();
  ground_ = [terrain](double x, double y) { return terrain->ground_height(x, y); };
  const auto step_ns = static_cast<std::int64_t>(std::llround(s_.execution.physics_step_s * 1e9));
  world_ = std::make_unique<vehicles::PhysicsWorld>(
      step_ns > 0 ? step_ns : vehicles::PhysicsWorld::kDefaultStepNs);
  vehicles::WindParams wp;
  wp.mean_mps = Vector3d(s_.execution.wind_mps, 0, 0);
  wind_ = std::make_unique<vehicles::WindField>(
      wp, des::RandomStream::derive(opt_.seed, "wind").next_u64());

  t0_ = sim_.now().count_ns();
  result_.start_ns = t0_;
  result_.record = tst::ExecutionRecord(tst_);
  if (alloc_.deadline_ns) {
    result_.deadline_ns = alloc_.deadline_ns;
    deadline_abs_ = t0_ + *alloc_.deadline_ns;
  }
  sample_period_ =
      static_cast<std::int64_t>(std::llround(1e9 / std::max(0.01, s_.execution.pose_rate_hz)));

  // Helicopters of the team (after borrows).
  std::vector<std::string> team = alloc_.team;
  if (team.empty())
    for (const auto& f : s_.fleet)
      if (f.available) team.push_back(f.model.name);
  for (const auto& name : team) {
    const FleetEntry* f = s_.find_platform(name);
    if (f == nullptr) continue;
    auto ag = std::make_unique<Agent>();
    ag->name = name;
    ag->model = &f->model;
    const auto start = pcm_->initial_state(f->model);
    ag->nominal = start;
    vehicles::HelicopterParams hp;
    hp.name = name;
    hp.airframe.mass_kg = f->model.mass_kg;
    ag->heli = std::make_unique<vehicles::Helicopter>(
        *world_, hp, ground_, Eigen::Vector2d(start.position.x, start.position.y));
    ag->heli->set_wind(wind_.get());
    const std::string ep = "exec:" + name;
    ag->endpoint = net_.find_endpoint(ep) ? net_.endpoint(ep) : net_.add_endpoint(ep);
    team_.push_back(name);
    team_agents_.push_back(ag.get());
    TSTSIM_DEMAND(agents_.count(name) == 0);  // team_agents_ keeps pointers to the agents
    agents_[name] = std::move(ag);
  }
  attach_receivers();
  setup_cargo();

  // Dispatch conditions of every primitive node: structural predecessors (sequence order) and
  // tree constraints bounding its start (or an ancestor's start) from below.
  auto primitives_of = [&](NodeId x) {
    std::vector<NodeId> out;
    for (NodeId d : tst_.subtree(x))
      if (!tst_.node(d).is_composite()) out.push_back(d);
    return out;
  };
  for (NodeId n : tst_.preorder()) {
    if (tst_.node(n).is_composite()) continue;
    std::vector<Condition> conds;
    std::set<NodeId> chain;
    for (NodeId a = n; a != tst::kNoNode; a = tst_.node(a).parent) {
      chain.insert(a);
      const NodeId p = tst_.node(a).parent;
      if (p == tst::kNoNode || tst_.node(p).kind != tst::NodeKind::kSequence) continue;
      const auto& kids = tst_.node(p).children;
      auto it = std::find(kids.begin(), kids.end(), a);
      if (it != kids.begin())
        for (NodeId d : primitives_of(*(it - 1))) conds.push_back({d, tst::TimePoint::kEnd, 0});
    }
    for (const auto& [id, c0] : tst_.tree_constraints()) {
      const tst::TemporalConstraint c = tst::normalized(c0);
      auto add = [&](const tst::TimeRef& lower, const tst::TimeRef& bound, std::int64_t lag) {
        // lower >= bound + lag, lower is the start of n or of an ancestor of n.
        if (lower.is_origin() || lower.point != tst::TimePoint::kStart) return;
        if (chain.count(lower.node) == 0 || bound.is_origin()) return;
        for (NodeId d : primitives_of(bound.node))
          if (d != n) conds.push_back({d, bound.point, lag});
      };
      // plus - minus <= b  =>  minus >= plus - b
      add(c.minus, c.plus, -c.bound_ns);
      if (c.rel == tst::Relation::kEqual) add(c.plus, c.minus, c.bound_ns);
    }
    conditions_[n] = std::move(conds);
  }
  setup_faults();
}

void Executor::setup_cargo() {
  carrier::CargoParams cp;
  // A winch: cargo is handled from the hover point (the cost model charges hover time for it).
  double top = 0;
  for (const auto& name : team_) top = std::max(top, agents_[name]->model->cruise_agl_m);
  cp.max_hook_height_m = std::max(cp.max_hook_height_m, top + 200.0);
  cp.reach_m = 8.0;
  cargo_ = std::make_unique<carrier::CargoSystem>(*world_, ground_, cp);
  for (const auto& name : team_) cargo_->add_platform(*agents_[name]->heli);
  const vehicles::PlatformModel& m0 = *agents_[team_.front()]->model;
  // Boxes and carriers from the TST's parameters: a box starts where the first action that
  // picks it starts from; a carrier where it is loaded or flown from.
  std::map<std::string, std::string> box_at, carrier_at;
  std::map<std::string, int> loads;
  for (NodeId n : tst_.preorder()) {
    const auto& nd = tst_.node(n);
    if (nd.is_composite()) continue;
    const std::string box = text_param(nd, "box"), car = text_param(nd, "carrier");
    const std::string from = text_param(nd, "from"), to = text_param(nd, "to");
    if (!box.empty() && !box_at.count(box) && !from.empty()) {
      if (nd.action != action::kUnloadDeliver) box_at[box] = from;
    }
    if (!car.empty() && !carrier_at.count(car)) {
      if (nd.action == action::kLoadBox && !to.empty()) carrier_at[car] = to;
      if (nd.action == action::kFlyCarrier && !from.empty()) carrier_at[car] = from;
      if (nd.action == action::kUnloadDeliver && !from.empty()) carrier_at[car] = from;
    }
    if (nd.action == action::kLoadBox) ++loads[car];
  }
  for (const auto& [car, place] : carrier_at) {
    const world::Place* p = s_.places.find(place);
    if (p == nullptr) continue;
    carrier::CarrierParams params;
    params.empty_mass_kg = m0.carrier_mass_kg;
    params.slot_count = std::max(4, loads[car]);
    cargo_->add_carrier(car, params, place, Eigen::Vector2d(p->position.x, p->position.y));
    carriers_.push_back(car);
  }
  std::map<std::string, int> per_place;
  for (const auto& [box, place] : box_at) {
    const world::Place* p = s_.places.find(place);
    if (p == nullptr) continue;
    carrier::BoxParams bp;
    bp.mass_kg = m0.box_mass_kg;
    const int k = per_place[place]++;
    // A row of boxes 0.6 m apart, within the winch's reach of the hover point.
    cargo_->add_box(box, bp, place,
                    Eigen::Vector2d(p->position.x + 0.6 * (k % 5), p->position.y + 0.6 * (k / 5)));
    boxes_.push_back(box);
  }
}

void Executor::main_loop() {
  const std::int64_t limit = t0_ + opt_.max_duration_ns;
  const auto wall0 = std::chrono::steady_clock::now();
  while (!all_terminal() && now() < limit) {
    if (!pending_repairs_.empty() && !repairing_) {
      repairing_ = true;
      const NodeId f = pending_repairs_.front();
      pending_repairs_.erase(pending_repairs_.begin());
      if (repairs_ < opt_.max_repairs) {
        ++repairs_;
        repair(f, "failure of " + (f != tst::kNoNode ? tst_.node(f).name : std::string("?")));
      } else {
        repair(f, "repair limit reached");
      }
      repairing_ = false;
      continue;
    }
    std::int64_t target = std::min(limit, next_sample_);
    if (!agenda_.empty()) target = std::min(target, agenda_.top().t);
    const std::int64_t tn = sim_.next_event_time().count_ns();
    target = std::min(target, tn);
    if (target > now()) {
      const auto r = world_->advance_to_ns(target, true);
      result_.physics_steps += r.steps;
    }
    const std::int64_t t = now();
    if (sim_.now().count_ns() < t) sim_.run_until(des::Time::ns(t));
    check_flights();
    log_custody();
    while (!agenda_.empty() && agenda_.top().t <= t) {
      auto f = std::move(const_cast<Item&>(agenda_.top()).f);
      agenda_.pop();
      f();
    }
    if (t >= next_sample_) {
      sample_poses();
      while (next_sample_ <= t) next_sample_ += sample_period_;
    }
  }
  result_.physics_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
}

void Executor::finish() {
  result_.completed = all_terminal();
  if (!result_.completed)
    result_.stop_reason = "stopped by the simulation cap (" + fmt_s(opt_.max_duration_ns) +
                          " of mission time) with nodes left undone";
  for (const auto& [n, st] : status_) {
    const auto* e = result_.record.find(n);
    if (e && e->status != st) result_.record.at(n).status = st;  // e.g. kRepaired, then failed
  }
  result_.physics_sim_s = seconds(now() - t0_);
  bool all_ok = result_.completed;
  std::int64_t makespan = 0;
  for (NodeId n : tst_.preorder()) {
    const auto& nd = tst_.node(n);
    if (nd.is_composite()) continue;
    NodeOutcome o;
    o.node = n;
    o.name = nd.name;
    o.action = nd.action;
    o.platform = owner_.count(n) ? owner_[n] : std::string();
    o.members = members(n);
    if (auto pe = part_end_.find(n); pe != part_end_.end()) o.part_end_ns = pe->second;
    o.status = status(n);
    if (o.status == NodeStatus::kPending || o.status == NodeStatus::kRunning) {
      reasons_.try_emplace(n, "mission stopped");
      result_.undone.push_back(nd.name + " (" + std::string(tst::to_string(o.status)) + ")");
    }
    if (auto it = planned_.find(n); it != planned_.end()) {
      o.planned_ts_ns = rel(it->second.first);
      o.planned_te_ns = rel(it->second.second);
    }
    if (const auto* e = result_.record.find(n)) {
      o.actual_ts_ns = e->actual_ts_ns;
      o.actual_te_ns = e->actual_te_ns;
      if (o.status == NodeStatus::kSucceeded && e->actual_te_ns)
        makespan = std::max(makespan, *e->actual_te_ns);
    }
    if (auto it = reasons_.find(n); it != reasons_.end()) o.reason = it->second;
    all_ok = all_ok && o.status == NodeStatus::kSucceeded;
    result_.nodes.push_back(o);
  }
  result_.all_succeeded = all_ok;
  result_.makespan_ns = makespan;
  const auto& ledger = cargo_->ledger();
  for (const auto& b : boxes_) {
    const auto w = ledger.where(b);
    if (!w) continue;
    result_.box_final[b] = carrier::to_string(*w);
    if (w->kind == carrier::Location::Kind::kLost) {
      result_.boxes_lost.push_back(b);
    } else if (w->kind == carrier::Location::Kind::kPlace) {
      const world::Place* p = s_.places.find(w->holder);
      if (p && p->kind == world::PlaceKind::kSurvivor) result_.boxes_delivered.push_back(b);
    }
  }
  // Cost-model error per action type: actual ts..te against the model's duration.
  std::map<std::string, std::vector<double>> errs;
  for (const auto& o : result_.nodes) {
    if (o.status != NodeStatus::kSucceeded || !o.actual_ts_ns || !o.actual_te_ns) continue;
    const auto it = predicted_duration_.find(o.node);
    if (it == predicted_duration_.end() || it->second <= 0) continue;
    const double actual = seconds(*o.actual_te_ns - *o.actual_ts_ns);
    const double pred = seconds(it->second);
    errs[o.action].push_back(100.0 * (actual - pred) / pred);
  }
  for (const auto& l : result_.legs) {
    if (l.predicted_motion_s > 0)
      errs["leg:" + l.load].push_back(100.0 * (l.flown_s - l.predicted_motion_s) /
                                      l.predicted_motion_s);
  }
  for (const auto& [type, v] : errs) {
    ActionTypeError e;
    e.action = type;
    e.count = static_cast<int>(v.size());
    double sum = 0;
    for (double x : v) {
      sum += x;
      e.max_abs_error_pct = std::max(e.max_abs_error_pct, std::abs(x));
    }
    e.mean_error_pct = sum / static_cast<double>(v.size());
    result_.action_errors.push_back(e);
  }
}

ExecutionResult Executor::run() {
  setup();
  // Physics catches up with the DES clock (everyone is landed), then the plan starts.
  (void)world_->advance_to_ns(t0_);
  t0_ = now();  // a step boundary
  result_.start_ns = t0_;
  next_sample_ = t0_;
  result_.planned_makespan_ns = alloc_.makespan_ns;
  {
    world_->set_step_observer([this](std::int64_t t) {
      if (opt_.check_custody_every_step) {
        // Every step is verified; the full check runs when the ledger changed since the last
        // one (its state, and so its invariant, only changes with its version).
        ++result_.custody_checks;
        const auto& ledger = cargo_->ledger();
        if (ledger.version() != custody_checked_version_) {
          custody_checked_version_ = ledger.version();
          std::string why;
          if (!ledger.check(&why) && result_.custody_violation.empty())
            result_.custody_violation = fmt_s(rel(t)) + ": " + why;
        }
      }
      for (Agent* a : team_agents_) {
        Agent& ag = *a;
        if (ag.in_leg && ag.fly_stage == FlyStage::kPath)
          ag.leg.min_clearance_m = std::min(ag.leg.min_clearance_m, ag.heli->ground_clearance_m());
      }
      if (opt_.on_step) opt_.on_step(cargo_->ledger(), t);
    });
  }
  // Initial custody lines.
  log_custody();
  if (opt_.trace) net_.set_trace(opt_.trace);
  apply_plan(alloc_, true);
  if (log_) {
    nlohmann::ordered_json nodes = nlohmann::ordered_json::array();
    for (const auto& sn : alloc_.schedule) {
      nodes.push_back(
          {{"node", sn.name},
           {"name", sn.name},
           {"platform", sn.platform},
           {"action", tst_.contains(sn.node) ? tst_.node(sn.node).action : std::string()},
           {"ts_ns", t0_ + sn.start_ns},
           {"te_ns", t0_ + sn.end_ns}});
    }
    log_->line(t0_, "schedule", {{"nodes", nodes}});
    log_event("info", "execution starts");
  }
  for (const auto& name : team_) at(t0_, [this, a = agents_[name].get()] { dispatch(*a); });
  at(t0_ + kMonitorPeriodNs, [this] { monitor(); });
  main_loop();
  finish();
  return std::move(result_);
}

}  // namespace tstsim::scenarios::execution

namespace tstsim::scenarios {

ExecutionResult execute_mission(const Scenario& s, const delegation::AllocationResult& allocation,
                                des::Simulator& sim, des::Network& net, MissionLogWriter* log,
                                const ExecutionOptions& options) {
  execution::Executor ex(s, allocation, sim, net, log, options);
  return ex.run();
}

}  // namespace tstsim::scenarios
