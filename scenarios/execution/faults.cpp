// Fault injection (the kinds: scenarios/fault_kind.h): when each fault happens and what it does
// to the helicopters, the wind and the radio links.
#include <algorithm>

#include "common/error.h"
#include "scenarios/execution/executor.h"

namespace tstsim::scenarios::execution {

void Executor::setup_faults() {
  const auto& faults = opt_.faults ? *opt_.faults : s_.faults;
  for (const FaultSpec& f : faults) {
    const std::int64_t t = t0_ + f.time_ns;
    const std::int64_t until = f.duration_ns > 0 ? t + f.duration_ns : kForever;
    const std::string where = s_.path + "#/faults";
    // Radio faults hit the execution messages, and decide who takes part in a repair (only the
    // platforms in contact at that moment: Executor::repair). The allocation protocol itself
    // assumes reliable links (delegation/allocator.h), so its endpoints are left up.
    auto endpoint_pair = [&](const std::string& name) {
      std::vector<des::EndpointId> eps;
      if (auto e = net_.find_endpoint("exec:" + name)) eps.push_back(*e);
      return eps;
    };
    std::string text;
    if (f.kind == FaultKind::kCrash || f.kind == FaultKind::kSlowed) {
      if (!agent(f.target))
        throw InputError(where, "fault target '" + f.target + "' is not in the team");
    }
    switch (f.kind) {
      case FaultKind::kGust:
        wind_->add_gust(t, until, Vector3d(f.factor, 0, 0));
        text = "wind gust " + std::to_string(f.factor) + " m/s";
        break;
      case FaultKind::kRadioLoss: {
        const auto eps = endpoint_pair(f.target);
        if (eps.empty()) throw InputError(where, "unknown radio-loss target '" + f.target + "'");
        for (auto e : eps) net_.set_endpoint_down(e, des::Time::ns(t), des::Time::ns(until));
        text = "radio loss of " + f.target;
        break;
      }
      case FaultKind::kPartition: {
        const auto dash = f.target.find('-');
        if (dash == std::string::npos) throw InputError(where, "partition target must be \"A-B\"");
        const auto a = endpoint_pair(f.target.substr(0, dash)),
                   b = endpoint_pair(f.target.substr(dash + 1));
        if (a.empty() || b.empty())
          throw InputError(where, "unknown partition target '" + f.target + "'");
        for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
          net_.set_link_down(a[i], b[i], des::Time::ns(t), des::Time::ns(until));
        text =
            "partition between " + f.target.substr(0, dash) + " and " + f.target.substr(dash + 1);
        break;
      }
      case FaultKind::kMessageLoss:
        text = "messages lost with probability " + std::to_string(f.factor);
        break;
      case FaultKind::kCrash:
        text = f.target + " crashes";
        break;
      case FaultKind::kSlowed:
        text = f.target + " slowed to " + std::to_string(f.factor) + " of its speed";
        break;
    }
    at(t, [this, f, text, until] {
      result_.faults.push_back({rel(now()), f.kind, f.target, text});
      if (log_) {
        log_->line(
            now(), "fault",
            {{"kind", std::string(to_string(f.kind))}, {"target", f.target}, {"text", text}});
        log_event("failure", "fault: " + text);
      }
      if (f.kind == FaultKind::kCrash) {
        Agent* ag = agent(f.target);
        if (ag && ag->alive) ag->heli->inject_crash();
      } else if (f.kind == FaultKind::kSlowed) {
        Agent* ag = agent(f.target);
        if (ag && ag->alive) {
          ag->speed_factor = std::clamp(f.factor, 0.05, 1.0);
          // Re-issue the rest of a path being flown at the reduced speed.
          if (ag->fly_stage == FlyStage::kPath &&
              ag->heli->status() == vehicles::FlightStatus::kInProgress) {
            const double done_m = ag->heli->controller().last_reference().arc_length_m;
            std::vector<Vector3d> rest;
            double acc = 0;
            for (std::size_t i = 1; i < ag->fly_points.size(); ++i) {
              acc += (ag->fly_points[i] - ag->fly_points[i - 1]).norm();
              if (acc > done_m) rest.push_back(ag->fly_points[i]);
            }
            if (rest.empty()) rest.push_back(ag->fly_points.back());
            ag->fly_profile.cruise_speed_mps *= ag->speed_factor;
            ag->fly_profile.climb_speed_mps *= ag->speed_factor;
            ag->fly_points = rest;
            if (ag->heli->fly_path(rest, ag->fly_profile) == vehicles::CommandResult::kAccepted)
              ag->ref_end_ns =
                  now() + vehicles::seconds_to_ns_ceil(ag->heli->controller().path().duration_s());
            // In a joint scan the others are re-paced to its new end (or it to theirs).
            if (ag->current != tst::kNoNode) repace_joint_scan(ag->current);
          }
        }
      } else if (f.kind == FaultKind::kMessageLoss) {
        des::LinkModel lossy = s_.link;
        lossy.loss = std::clamp(f.factor, 0.0, 1.0);
        set_message_loss(f.target, lossy);
        if (until < kForever) at(until, [this, f] { set_message_loss(f.target, s_.link); });
      }
    });
  }
}

void Executor::set_message_loss(const std::string& target, const des::LinkModel& model) {
  // Execution messages between platforms, and the protocol's links (platforms and operators)
  // that a repair would use; the protocol's transport re-sends what a lossy link loses.
  std::vector<std::pair<std::string, des::EndpointId>> exec, proto;
  for (const auto& name : team_) {
    exec.emplace_back(name, agents_[name]->endpoint);
    if (auto e = net_.find_endpoint(name)) proto.emplace_back(name, *e);
  }
  for (const auto& op : s_.operators)
    if (auto e = net_.find_endpoint(op.name)) proto.emplace_back(op.name, *e);
  for (const auto* group : {&exec, &proto})
    for (const auto& [a, ea] : *group)
      for (const auto& [b, eb] : *group)
        if (a != b && (target == "*" || target == a || target == b))
          net_.set_link(ea, eb, model, false);
}

}  // namespace tstsim::scenarios::execution
