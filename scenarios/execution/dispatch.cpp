// Dispatch: which node each platform does next, when it may start (the schedule and what it knows
// of its predecessors), starting and ending nodes, a platform lost, a new plan applied.
#include <algorithm>
#include <cmath>

#include "scenarios/execution/executor.h"
#include "tst/action_types.h"
#include "vehicles/cost/action_models.h"

namespace tstsim::scenarios::execution {

void Executor::apply_plan(const delegation::AllocationResult& r, bool initial) {
  std::map<NodeId, const delegation::ScheduledNode*> sched;
  for (const auto& sn : r.schedule) sched[sn.node] = &sn;
  for (const auto& [n, platform] : r.allocation) {
    if (!tst_.contains(n) || tst_.node(n).is_composite()) continue;
    if (terminal(n) || status(n) == NodeStatus::kRunning) continue;
    owner_[n] = platform;
    result_.record.allocate(n, platform, now());
    if (auto it = sched.find(n); it != sched.end()) {
      planned_[n] = {t0_ + it->second->start_ns, t0_ + it->second->end_ns};
      result_.record.set_planned(n, it->second->start_ns, it->second->end_ns);
    }
  }
  // Coalition nodes: a node in several timelines (members in team order). A running one keeps
  // the members it started with.
  std::map<NodeId, std::vector<std::string>> in_timelines;
  for (const auto& name : team_) {
    auto it = r.timelines.find(name);
    if (it == r.timelines.end()) continue;
    for (NodeId n : it->second) in_timelines[n].push_back(name);
  }
  for (auto& [n, who] : in_timelines) {
    if (!tst_.contains(n) || terminal(n) || status(n) == NodeStatus::kRunning) continue;
    if (who.size() > 1) {
      members_[n] = who;
    } else {
      members_.erase(n);
    }
    coalition_done_.erase(n);
  }
  for (auto& [name, ag] : agents_) {
    ag->queue.clear();
    auto it = r.timelines.find(name);
    if (it == r.timelines.end()) continue;
    for (NodeId n : it->second) {
      if (!tst_.contains(n) || terminal(n) || status(n) == NodeStatus::kRunning) continue;
      ag->queue.push_back(n);
    }
  }
  if (initial) return;
  // Agents not executing a node re-plan their way to their (new) next node.
  for (auto& [name, ag] : agents_) {
    if (!ag->alive || ag->phase == Phase::kAction) continue;
    if (ag->fly_stage == FlyStage::kSettle) {
      ag->nominal.position = ag->nominal_next.position;  // there already
      ag->nominal.place = ag->nominal_next.place;
      ag->nominal.airborne = true;
    } else if (ag->heli->mode() != vehicles::FlightMode::kLanded) {
      // Stop where it is; the next flight starts from here.
      (void)ag->heli->hover();
      const Vector3d p = ag->heli->position();
      ag->nominal.position = {std::round(p.x() * 100) / 100, std::round(p.y() * 100) / 100,
                              std::round(p.z() * 10) / 10};
      ag->nominal.place.reset();
      ag->nominal.airborne = true;
    }  // still landed (spooling up): nominal unchanged
    ag->in_leg = false;
    ag->fly_stage = FlyStage::kNone;
    ag->program.clear();
    ++ag->program_id;
    ag->phase = Phase::kIdle;
    ag->current = tst::kNoNode;
    at(now(), [this, a = ag.get()] { dispatch(*a); });
  }
}

// ---------------------------------------------------------------------------------------------
// Agents

void Executor::dispatch(Agent& ag) {
  if (!ag.alive || ag.phase != Phase::kIdle) return;
  while (!ag.queue.empty() && terminal(ag.queue.front())) ag.queue.pop_front();
  if (ag.queue.empty()) {
    ag.phase = Phase::kDone;
    return;
  }
  const NodeId n = ag.queue.front();
  ag.current = n;
  ag.phase = Phase::kTravel;
  ag.program.clear();
  ++ag.program_id;
  ag.pc = 0;
  const auto& nd = tst_.node(n);
  // Reposition to the action's start (a place, or the first scan point).
  const std::string sp = start_place(n);
  if (!sp.empty() && !(ag.nominal.airborne && ag.nominal.place == sp)) {
    Step st;
    st.kind = Step::Kind::kFly;
    st.place = sp;
    ag.program.push_back(st);
  } else if (nd.action == action::kScanArea) {
    auto prog = action_program(ag, n);
    if (!prog.empty() && !prog.front().points.empty()) {
      Step st;
      st.kind = Step::Kind::kFly;
      st.points = {prog.front().points.front()};
      ag.program.push_back(st);
    }
  } else if (!ag.nominal.airborne && nd.action == action::kFlyTo) {
    // fly-to flies from where it is, take-off included, as part of the action.
  }
  run_program(ag);
}

void Executor::run_program(Agent& ag) {
  while (ag.alive && ag.pc < ag.program.size()) {
    Step& st = ag.program[ag.pc];
    if (st.kind == Step::Kind::kWait) {
      const std::uint64_t id = ag.program_id;
      const std::size_t pc = ag.pc;
      at(now() + st.wait_ns, [this, a = &ag, id, pc] {
        if (a->program_id != id || a->pc != pc || !a->alive) return;
        step_done(*a);
      });
      return;
    }
    if (st.kind == Step::Kind::kFly) {
      start_fly(ag, st);
      return;
    }
    const std::string why = st.op();
    log_custody();
    if (!why.empty()) {
      if (ag.phase == Phase::kAction) {
        end_node(ag, NodeStatus::kFailed, why);
      } else {
        platform_failed(ag, why);
      }
      return;
    }
    ++ag.pc;
  }
  if (!ag.alive) return;
  // Program done.
  if (ag.phase == Phase::kTravel) {
    ag.phase = Phase::kReady;
    try_start(ag);
  } else if (ag.phase == Phase::kAction) {
    end_node(ag, NodeStatus::kSucceeded, {});
  }
}

void Executor::step_done(Agent& ag) {
  ++ag.pc;
  run_program(ag);
}

bool Executor::conditions_met(Agent& ag, NodeId n, std::int64_t* wake) const {
  *wake = kForever;
  auto pit = planned_.find(n);
  std::int64_t earliest = pit != planned_.end() ? pit->second.first : now();
  bool ok = true;
  auto cit = conditions_.find(n);
  if (cit != conditions_.end()) {
    for (const Condition& c : cit->second) {
      if (terminal(c.x) && status(c.x) != NodeStatus::kSucceeded) continue;  // aborted: dropped
      auto k = ag.known.find(c.x);
      std::optional<std::int64_t> t;
      if (k != ag.known.end())
        t = c.point == tst::TimePoint::kStart ? k->second.first : k->second.second;
      if (!t) {
        ok = false;
        continue;
      }
      earliest = std::max(earliest, *t + c.lag_ns);
    }
  }
  if (!ok) return false;
  if (earliest > now()) {
    *wake = earliest;
    return false;
  }
  return true;
}

void Executor::try_start(Agent& ag) {
  if (!ag.alive || ag.phase != Phase::kReady) return;
  std::int64_t wake = kForever;
  if (conditions_met(ag, ag.current, &wake)) {
    if (!members(ag.current).empty()) {
      try_start_coalition(ag, ag.current);
    } else {
      start_node(ag);
    }
    return;
  }
  if (wake < kForever) {
    const std::uint64_t id = ag.program_id;
    at(wake, [this, a = &ag, id] {
      if (a->program_id == id) try_start(*a);
    });
  }
}

void Executor::start_node(Agent& ag, bool lead, bool run) {
  const NodeId n = ag.current;
  ag.phase = Phase::kAction;
  ag.program = action_program(ag, n);
  const auto& who = members(n);
  if (!who.empty() && who.front() != ag.name) {
    // A coalition member other than the leader flies the action's flights and hovers its
    // waits beside the leader; the cargo operations are the leader's alone.
    std::erase_if(ag.program, [](const Step& st) { return st.kind == Step::Kind::kOp; });
    if (const Agent* leader = agent(who.front())) pace_escort(ag, *leader, n);
  }
  ++ag.program_id;
  ag.pc = 0;
  // The model's prediction of the action itself (travel excluded), from where it is.
  const auto& nd = tst_.node(n);
  vehicles::ActionRequest req = delegation::action_request(nd);
  if (req.type == action::kFlyCarrier && cargo_->carrier(req.carrier)) {
    int k = 0;
    for (int i = 0; i < cargo_->carrier(req.carrier)->slot_count(); ++i)
      if (cargo_->ledger().box_in_slot(req.carrier, i)) ++k;
    req.boxes_in_carrier = k;
  }
  const auto est = pcm_->estimate(*ag.model, ag.nominal, req);
  // A coalition node lasts as long as its slowest member's part.
  const std::int64_t predicted = est.ok() ? est.duration_ns : 0;
  predicted_duration_[n] = lead ? predicted : std::max(predicted_duration_[n], predicted);
  ag.after_current = est.ok() ? est.after : ag.nominal;
  learn(ag, n, true, now());
  if (!lead) {
    if (run) run_program(ag);
    return;
  }
  set_st(n, NodeStatus::kRunning, rel(now()));
  if (log_) {
    nlohmann::ordered_json f = {{"node", nd.name}, {"platform", ag.name}, {"action", nd.action}};
    if (!who.empty()) f["members"] = who;
    if (auto it = planned_.find(n); it != planned_.end()) {
      f["planned_ts_ns"] = it->second.first;
      f["planned_te_ns"] = it->second.second;
    }
    log_->line(now(), "node_start", f);
  }
  announce(ag, n, true, now());
  // Deadline projection: this node's delay carried to the planned makespan.
  if (auto it = planned_.find(n);
      it != planned_.end() && deadline_abs_ < kForever && !deadline_flagged_) {
    const std::int64_t delay = now() - it->second.first;
    const std::int64_t projected =
        t0_ + result_.planned_makespan_ns + std::max<std::int64_t>(0, delay);
    if (projected > deadline_abs_) {
      deadline_flagged_ = true;
      note_error(n, "deadline at risk: " + nd.name + " starts " + fmt_s(delay) +
                        " late, projected mission end " + fmt_s(rel(projected)) + " > deadline " +
                        fmt_s(rel(deadline_abs_)));
    }
  }
  if (run) run_program(ag);
}

void Executor::end_node(Agent& ag, NodeStatus st, const std::string& why) {
  const NodeId n = ag.current;
  if (n == tst::kNoNode) return;
  if (!members(n).empty()) {
    end_coalition_part(ag, n, st, why);
    return;
  }
  record_end(ag, n, st, why);
  release(ag, n, st, true);
  if (st != NodeStatus::kSucceeded) {
    pending_repairs_.push_back(n);
    return;  // the repair re-dispatches
  }
  if (ag.alive) dispatch(ag);
}

void Executor::record_end(Agent& ag, NodeId n, NodeStatus st, const std::string& why) {
  const auto& nd = tst_.node(n);
  set_st(n, st, rel(now()), why);
  if (!why.empty()) reasons_[n] = why;
  if (!log_) return;
  const auto& who = members(n);
  nlohmann::ordered_json f = {{"node", nd.name},
                              {"platform", who.empty() ? ag.name : who.front()},
                              {"status", std::string(tst::to_string(st))}};
  if (!who.empty()) f["members"] = who;
  if (auto it = planned_.find(n); it != planned_.end()) {
    f["planned_ts_ns"] = it->second.first;
    f["planned_te_ns"] = it->second.second;
  }
  if (!why.empty()) f["text"] = why;
  log_->line(now(), "node_end", f);
  if (st != NodeStatus::kSucceeded)
    log_event("failure", nd.name + " " + std::string(tst::to_string(st)) + ": " + why);
}

void Executor::release(Agent& ag, NodeId n, NodeStatus st, bool tell) {
  ag.program.clear();
  ++ag.program_id;
  ag.fly_stage = FlyStage::kNone;
  ag.current = tst::kNoNode;
  if (!ag.queue.empty() && ag.queue.front() == n) ag.queue.pop_front();
  if (st == NodeStatus::kSucceeded) {
    learn(ag, n, false, now());
    if (tell) announce(ag, n, false, now());
  }
  ag.phase = ag.alive ? Phase::kIdle : Phase::kDead;
}

void Executor::platform_failed(Agent& ag, const std::string& why) {
  if (!ag.alive) return;
  ag.alive = false;
  ag.in_leg = false;
  const std::string text = ag.name + " lost: " + why;
  result_.execution_errors.push_back(fmt_s(rel(now())) + " " + text);
  if (log_) log_event("failure", text);
  // Everything it held is lost (the cargo system may already have done it this step).
  (void)cargo_->platform_lost(ag.name);
  log_custody();
  if (auto e = net_.find_endpoint("exec:" + ag.name))
    net_.set_endpoint_down(*e, des::Time::ns(std::max(now(), sim_.now().count_ns())),
                           des::Time::ns(kForever));
  NodeId failed = tst::kNoNode;
  if (ag.current != tst::kNoNode && ag.phase == Phase::kAction) {
    failed = ag.current;
    end_node(ag, NodeStatus::kFailed, why);
  } else {
    failed = ag.current != tst::kNoNode ? ag.current
                                        : (ag.queue.empty() ? tst::kNoNode : ag.queue.front());
    ag.current = tst::kNoNode;
    ag.program.clear();
    ++ag.program_id;
    if (failed != tst::kNoNode) pending_repairs_.push_back(failed);
  }
  ag.phase = Phase::kDead;
  // Its future nodes wait for the repair (they are re-allocated or aborted there).
  ag.queue.clear();
}

}  // namespace tstsim::scenarios::execution
