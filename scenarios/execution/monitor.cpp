// Monitoring: statuses, lateness and deadline errors, the custody and pose lines of the mission
// log.
#include <algorithm>
#include <cmath>

#include "scenarios/execution/executor.h"

namespace tstsim::scenarios::execution {

// ---------------------------------------------------------------------------------------------
// Monitoring and repair

bool Executor::terminal(NodeId n) const {
  const NodeStatus st = status(n);
  return st == NodeStatus::kSucceeded || st == NodeStatus::kFailed || st == NodeStatus::kAborted;
}

bool Executor::all_terminal() const {
  if (!pending_repairs_.empty()) return false;
  for (NodeId n : tst_.preorder()) {
    if (tst_.node(n).is_composite()) continue;
    const NodeStatus st = status(n);
    if (st == NodeStatus::kPending || st == NodeStatus::kRunning) return false;
  }
  return true;
}

void Executor::note_error(NodeId n, const std::string& text) {
  result_.record.note_error(n, rel(now()), text);
  result_.execution_errors.push_back(fmt_s(rel(now())) + " " + text);
  if (log_) log_event("failure", text);
}

void Executor::log_event(const std::string& kind, const std::string& text) {
  if (log_) log_->line(now(), "event", {{"kind", kind}, {"text", text}});
}

void Executor::monitor() {
  for (const auto& name : team_) {
    Agent& ag = *agents_[name];
    if (!ag.alive || ag.phase != Phase::kAction) continue;
    const NodeId n = ag.current;
    auto it = planned_.find(n);
    if (it == planned_.end() || late_flagged_.count(n)) continue;
    const std::int64_t dur = it->second.second - it->second.first;
    if (now() > it->second.second + opt_.late_tolerance_ns + dur / 10) {
      late_flagged_.insert(n);
      note_error(n, tst_.node(n).name + " late: planned end " + fmt_s(rel(it->second.second)) +
                        ", still running");
    }
  }
  if (!deadline_flagged_ && now() > deadline_abs_ && !all_terminal()) {
    deadline_flagged_ = true;
    note_error(tst_.root(), "mission deadline " + fmt_s(rel(deadline_abs_)) + " passed");
  }
  at(now() + kMonitorPeriodNs, [this] { monitor(); });
}

void Executor::log_custody() {
  const auto& h = cargo_->ledger().history();
  for (; custody_logged_ < h.size(); ++custody_logged_) {
    const auto& c = h[custody_logged_];
    if (!log_ || c.is_carrier) continue;
    std::string kind, where;
    switch (c.to.kind) {
      case carrier::Location::Kind::kPlace:
        kind = "place";
        where = c.to.holder;
        break;
      case carrier::Location::Kind::kSlot:
        kind = "slot";
        where = c.to.holder + ":" + std::to_string(c.to.slot);
        break;
      case carrier::Location::Kind::kPlatform:
        kind = "platform";
        where = c.to.holder;
        break;
      case carrier::Location::Kind::kLost:
        kind = "lost";
        break;
    }
    nlohmann::ordered_json f = {{"box", c.item}, {"kind", kind}, {"where", where}};
    if (const carrier::Box* b = cargo_->box(c.item)) {
      const Vector3d p = b->position();
      f["pos"] = {p.x(), p.y(), p.z()};
    }
    f["reason"] = c.reason;
    log_->line(std::max(c.t_ns, now()), "custody", f, 3);
  }
}

// ---------------------------------------------------------------------------------------------
// Main loop

void Executor::sample_poses() {
  if (!log_ || !log_->keeps_samples()) return;  // execution.log_level below "full"
  const std::int64_t t = now();
  for (const auto& name : team_) {
    Agent& ag = *agents_[name];
    auto& h = *ag.heli;
    const auto mode = h.mode();
    const bool moving =
        mode != vehicles::FlightMode::kLanded && mode != vehicles::FlightMode::kFailed;
    const bool falling = mode == vehicles::FlightMode::kFailed && h.velocity().norm() > 0.01;
    if (moving) ag.rotor = std::fmod(ag.rotor + 30.0 * seconds(sample_period_), 2 * M_PI);
    if (!moving && !falling && ag.logged_once && mode == ag.last_mode) continue;
    ag.logged_once = true;
    ag.last_mode = mode;
    const Vector3d p = h.position(), v = h.velocity();
    const Eigen::Quaterniond q = h.orientation();
    const double pos[3] = {p.x(), p.y(), p.z()}, vel[3] = {v.x(), v.y(), v.z()};
    const double quat[4] = {q.w(), q.x(), q.y(), q.z()};
    const std::string node = ag.phase == Phase::kAction && ag.current != tst::kNoNode
                                 ? tst_.node(ag.current).name
                                 : std::string();
    log_->pose(t, name, pos, quat, vel, ag.rotor, node);
  }
  for (const auto& c : carriers_) {
    const carrier::Carrier* car = cargo_->carrier(c);
    if (!car) continue;
    const bool attached = car->host() != nullptr;
    bool& was = carrier_attached_[c];
    if (!attached && !was && t != t0_) continue;
    was = attached;
    const Vector3d p = car->position();
    const Eigen::Quaterniond q = car->orientation();
    const double pos[3] = {p.x(), p.y(), p.z()}, quat[4] = {q.w(), q.x(), q.y(), q.z()};
    log_->carrier_pose(t, c, pos, quat, car->host() ? car->host()->name() : std::string());
  }
}

}  // namespace tstsim::scenarios::execution
