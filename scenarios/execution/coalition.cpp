// Coalition nodes in execution: one node in several members' timelines (issue 13). Every member
// flies to the node's start place on its own; the node starts when the last member is there and
// every member may start it (its own knowledge of the predecessors), and ends when every
// member's part is done (a member done first holds, hovering). The leader (the first member in
// team order) does the node's cargo operations; the others fly its flights beside it (at its
// speed with the load it carries then, when slower than their own); in a joint scan each flies
// its own pattern, paced to the slowest member so that all end together, and re-paced from
// where they are when a member is slowed mid-scan (repace_joint_scan). A member
// that fails, or is lost during the node, fails the node for all: the others stop where they
// are and the repair re-allocates, as for a node of one platform.
#include <algorithm>

#include "scenarios/execution/executor.h"
#include "vehicles/cost/action_models.h"
#include "vehicles/flight/flight_controller.h"

namespace tstsim::scenarios::execution {

namespace {

/// `path` as the helicopter will fly it from `here`: its first point moved there when it is
/// close (within 2 m), or `here` put before it.
void fly_from_here(std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& here) {
  if ((path.front() - here).norm() < 2.0) {
    path.front() = here;
  } else {
    path.insert(path.begin(), here);
  }
}

/// The largest speed up to `own` whose part (`part_ns(speed)`, falling as the speed grows)
/// lasts at least `slowest`: `own` when its part already does, else found by bisection; a
/// thousandth of `own` when even that ends earlier.
template <typename PartNs>
double paced_speed(double own, std::int64_t slowest, const PartNs& part_ns) {
  if (part_ns(own) >= slowest) return own;
  double lo = own / 1000.0, hi = own;
  if (part_ns(lo) >= slowest)
    for (int i = 0; i < 80 && part_ns(lo) != slowest; ++i) {
      const double mid = 0.5 * (lo + hi);
      (part_ns(mid) >= slowest ? lo : hi) = mid;
    }
  return lo;
}

}  // namespace

void Executor::pace_escort(Agent& escort, const Agent& leader, NodeId n) {
  // The leader's load on the action's flights: the carrier for fly-carrier, the box for the
  // box actions (picked before the flight, dropped after it).
  const auto& nd = tst_.node(n);
  vehicles::PlatformState st = leader.nominal;
  if (nd.action == action::kFlyCarrier) {
    st.carrier = text_param(nd, "carrier");
  } else if (nd.action == action::kLoadBox || nd.action == action::kDeliverBox ||
             nd.action == action::kUnloadDeliver) {
    st.box = text_param(nd, "box");
  }
  const double lead = profile_for(leader, st, 0.0).cruise_speed_mps;
  const auto& m = *escort.model;
  const double own =
      vehicles::flight_speeds(m, escort.nominal.payload_kg(m), escort.nominal.carrier.has_value(),
                              escort.nominal.box.has_value())
          .horizontal_mps;
  for (Step& s : escort.program)
    if (s.kind == Step::Kind::kFly && !s.place.empty() && s.speed_override_mps <= 0.0)
      s.speed_override_mps = std::min(own, lead / escort.speed_factor);  // profile_for scales back
}

void Executor::pace_joint_scan(NodeId n) {
  // Every member's part is one flight along its own lawnmower (its sensor footprint, its scan
  // speed), which ends a settling hover after its reference path does (fly_stage_done). The
  // node's end is its slowest member's (the cost model's coalition duration): the others are
  // slowed, by bisection on the cruise speed of their pattern, so that their reference plus
  // settle lasts as long as the slowest's. Their sweep is then a slower flight over the same
  // lines, and every member ends together.
  std::vector<JointPart> parts;
  std::vector<Step*> scans;
  for (const auto& m : members(n)) {
    Agent* a = agent(m);
    if (a == nullptr || !a->alive || a->current != n || a->program.size() != 1 ||
        a->program.front().kind != Step::Kind::kFly || a->program.front().points.size() < 2 ||
        !a->nominal.airborne)
      return;  // not a plain joint scan from the air: each flies its own
    JointPart p;
    p.ag = a;
    Step* scan = &a->program.front();
    for (const auto& q : scan->points) p.path.push_back(to_eigen(q));
    fly_from_here(p.path, a->heli->position());
    p.settle_ns = vehicles::seconds_to_ns_ceil(a->model->hover_settle_s);
    p.own_mps = scan->speed_override_mps;
    parts.push_back(std::move(p));
    scans.push_back(scan);
  }
  if (parts.size() < 2) return;
  const std::vector<double> speeds = paced_speeds(parts);
  for (std::size_t i = 0; i < parts.size(); ++i) scans[i]->speed_override_mps = speeds[i];
}

std::vector<double> Executor::paced_speeds(const std::vector<JointPart>& parts) const {
  auto part_ns = [&](const JointPart& p, double override_mps) {
    const vehicles::SpeedProfile prof = profile_for(*p.ag, p.ag->nominal, override_mps);
    return vehicles::seconds_to_ns_ceil(vehicles::reference_time_s(p.path, prof)) + p.settle_ns;
  };
  std::int64_t slowest = 0;
  for (const JointPart& p : parts) slowest = std::max(slowest, part_ns(p, p.own_mps));
  std::vector<double> speeds;
  for (const JointPart& p : parts)
    speeds.push_back(paced_speed(p.own_mps, slowest, [&](double v) { return part_ns(p, v); }));
  return speeds;
}

void Executor::repace_joint_scan(NodeId n) {
  // Each flying member's rest of the pattern (the controller's path beyond the arc flown), as
  // the helicopter will fly it from where it is; its part then lasts the rest's reference plus
  // the settle. The new common end is the latest of the members' fastest (their own scan
  // speed, times their speed factor: a slowed member can go no faster than the fault lets
  // it); every member is set to the largest speed whose part ends no earlier, by bisection as
  // at the start (pace_joint_scan), and its path re-issued at it.
  if (tst_.node(n).action != action::kScanArea || members(n).size() < 2) return;
  std::vector<JointPart> parts;
  std::vector<std::vector<Eigen::Vector3d>> rests;  // what fly_path gets, by part
  for (const auto& m : members(n)) {
    Agent* a = agent(m);
    if (a == nullptr || !a->alive || a->current != n || a->phase != Phase::kAction) return;
    if (a->fly_stage != FlyStage::kPath) continue;  // done (holding) or settling: its end stays
    if (a->program.size() != 1 || a->program.front().kind != Step::Kind::kFly ||
        a->heli->status() != vehicles::FlightStatus::kInProgress)
      return;  // not a plain joint scan: each flies its own
    const auto& ctl = a->heli->controller();
    const std::vector<Eigen::Vector3d>& wp = ctl.path().waypoints();
    const double done_m = ctl.last_reference().arc_length_m;
    std::vector<Eigen::Vector3d> rest;
    double acc = 0;
    for (std::size_t i = 1; i < wp.size(); ++i) {
      acc += (wp[i] - wp[i - 1]).norm();
      if (acc > done_m) rest.push_back(wp[i]);
    }
    if (rest.empty()) rest.push_back(wp.back());
    JointPart p;
    p.ag = a;
    p.path = rest;
    fly_from_here(p.path, a->heli->position());
    p.settle_ns = vehicles::seconds_to_ns_ceil(a->model->hover_settle_s);
    p.own_mps = a->model->scan_speed_mps;
    parts.push_back(std::move(p));
    rests.push_back(std::move(rest));
  }
  if (parts.size() < 2) return;
  const std::vector<double> speeds = paced_speeds(parts);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    Agent& a = *parts[i].ag;
    a.program.front().speed_override_mps = speeds[i];
    a.fly_profile = profile_for(a, a.nominal, speeds[i]);
    a.fly_points = rests[i];
    if (a.heli->fly_path(rests[i], a.fly_profile) == vehicles::CommandResult::kAccepted)
      a.ref_end_ns = now() + vehicles::seconds_to_ns_ceil(a.heli->controller().path().duration_s());
  }
}

const std::vector<std::string>& Executor::members(NodeId n) const {
  static const std::vector<std::string> kNone;
  auto it = members_.find(n);
  return it == members_.end() ? kNone : it->second;
}

void Executor::try_start_coalition(Agent& ag, NodeId n) {
  const std::vector<std::string> who = members(n);
  for (const auto& m : who) {
    Agent* a = agent(m);
    // A lost member: the repair its loss triggered decides. One not there yet (or still busy)
    // retries when it is ready; one whose own conditions are not met retries when they are.
    if (a == nullptr || !a->alive || a->current != n || a->phase != Phase::kReady) return;
    std::int64_t wake = kForever;
    if (a != &ag && !conditions_met(*a, n, &wake)) return;
  }
  bool lead = true;
  for (const auto& m : who) {
    start_node(*agent(m), lead, false);
    lead = false;
  }
  part_end_.erase(n);
  if (tst_.node(n).action == action::kScanArea) pace_joint_scan(n);
  for (const auto& m : who) {
    Agent& a = *agent(m);
    if (a.alive && a.current == n && a.phase == Phase::kAction) run_program(a);
  }
}

void Executor::end_coalition_part(Agent& ag, NodeId n, NodeStatus st, const std::string& why) {
  const std::vector<std::string> who = members(n);
  if (st == NodeStatus::kSucceeded) {
    auto& done = coalition_done_[n];
    done.insert(ag.name);
    part_end_[n][ag.name] = rel(now());
    if (done.size() < who.size()) {
      // Done first: hold at the node (hovering) until the others are.
      ag.program.clear();
      ++ag.program_id;
      ag.fly_stage = FlyStage::kNone;
      return;
    }
    coalition_done_.erase(n);
    record_end(*agent(who.front()), n, st, why);
    for (const auto& m : who) release(*agent(m), n, st, m == who.front());
    for (const auto& m : who)
      if (Agent* a = agent(m); a->alive) dispatch(*a);
    return;
  }
  coalition_done_.erase(n);
  record_end(ag, n, st, why);
  for (const auto& m : who) {
    Agent* a = agent(m);
    if (a == nullptr || a->current != n) continue;
    // The others stop where they are; the repair's new plan flies them on (apply_plan).
    release(*a, n, st, false);
  }
  pending_repairs_.push_back(n);  // the repair re-dispatches
}

}  // namespace tstsim::scenarios::execution
