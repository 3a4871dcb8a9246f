// A repair after a failure: who takes part (in radio contact), what is impossible and what stays
// fixed (repair_plan.h), the re-allocation (in place or from scratch, with the counterfactual and
// the optimum), its verification, and the new plan applied.
#include <algorithm>

#include "delegation/verify/brute_force.h"
#include "des/random.h"
#include "scenarios/execution/executor.h"
#include "scenarios/execution/repair_plan.h"
#include "scenarios/verification.h"

namespace tstsim::scenarios::execution {

void Executor::repair(NodeId failed, const std::string& why) {
  const std::string failed_name = failed != tst::kNoNode ? tst_.node(failed).name : "";
  RepairOutcome rec;
  rec.t_ns = rel(now());
  rec.failed_node = failed_name;
  const auto& ledger = cargo_->ledger();
  for (const auto& b : boxes_) {
    auto w = ledger.where(b);
    if (w && w->kind == carrier::Location::Kind::kLost) rec.lost_boxes.push_back(b);
  }
  std::vector<std::string> live;
  for (const auto& n : team_)
    if (agents_[n]->alive) live.push_back(n);
  // Radio: the repair runs among the live platforms in contact with each other now (greedy, in
  // team order: endpoint up, links to every member so far up both ways). A platform cut off by
  // a radio loss or a partition cannot hear of the repair: it carries on with its plan, so its
  // nodes stay pinned to it (their times are re-planned) and it takes no new node.
  std::vector<std::string> contact, cut_off;
  {
    const des::Time tn = des::Time::ns(now());
    for (const auto& p : live) {
      const des::EndpointId e = agents_[p]->endpoint;
      bool ok = net_.endpoint_up(e, tn);
      for (const auto& q : contact) {
        const des::EndpointId f = agents_[q]->endpoint;
        ok = ok && net_.link_up(e, f, tn) && net_.link_up(f, e, tn);
      }
      (ok ? contact : cut_off).push_back(p);
    }
  }
  // What cannot be done any more, from the situation now (repair_plan.h).
  RepairSituation situation;
  auto lost_reason = [&](const std::string& item, bool is_carrier) {
    for (auto it = ledger.history().rbegin(); it != ledger.history().rend(); ++it)
      if (it->item == item && it->is_carrier == is_carrier &&
          it->to.kind == carrier::Location::Kind::kLost)
        return it->reason;
    return std::string("lost");
  };
  for (const auto& b : boxes_) {
    auto w = ledger.where(b);
    if (w && w->kind == carrier::Location::Kind::kLost)
      situation.lost_boxes[b] = lost_reason(b, false);
  }
  for (const auto& c : carriers_) {
    auto w = ledger.where_carrier(c);
    if (w && w->kind == carrier::Location::Kind::kLost)
      situation.lost_carriers[c] = lost_reason(c, true);
  }
  auto is_cut_off = [&](const std::string& p) {
    return std::find(cut_off.begin(), cut_off.end(), p) != cut_off.end();
  };
  for (const auto& [n, platform] : owner_)
    if (is_cut_off(platform)) situation.cut_off.insert(n);
  // A coalition node with a member cut off: that member flies on with its plan, which holds the
  // node with all its members, so the node stays with all of them (pin_nodes) when every one is
  // alive. One with a member lost cannot be kept: it is auctioned again.
  for (const auto& [n, who] : members_) {
    const bool all_live = std::all_of(who.begin(), who.end(), [&](const std::string& m) {
      return std::find(live.begin(), live.end(), m) != live.end();
    });
    if (!all_live)
      situation.cut_off.erase(n);
    else if (std::any_of(who.begin(), who.end(), is_cut_off))
      situation.cut_off.insert(n);
  }
  for (const auto& p : contact) situation.contact.push_back(agents_[p]->model);
  situation.some_out_of_contact = contact.size() < live.size();
  const std::map<NodeId, std::string> impossible = impossible_nodes(tst_, status_, situation);
  for (const auto& [n, reason] : impossible) {
    rec.impossible.emplace_back(tst_.node(n).name, reason);
    reasons_[n] = reason;
    if (status(n) == NodeStatus::kFailed) {
      result_.record.note_error(n, rel(now()), reason);
      continue;
    }
    set_st(n, NodeStatus::kAborted, rel(now()), reason);
    if (log_) {
      nlohmann::ordered_json f = {{"node", tst_.node(n).name},
                                  {"platform", owner_.count(n) ? owner_[n] : std::string()},
                                  {"status", "aborted"},
                                  {"text", reason}};
      log_->line(now(), "node_end", f);
    }
  }
  // The failed node itself stays failed in the record; a fresh copy of it is re-allocated
  // when still possible (its status goes back to pending for the new attempt).
  std::map<NodeId, ActualTimes> actual;
  for (NodeId n : tst_.preorder())
    if (const auto* e = result_.record.find(n)) actual[n] = {e->actual_ts_ns, e->actual_te_ns};
  RepairPins pins_now = pin_nodes(tst_, status_, actual, owner_, predicted_duration_, rel(now()),
                                  situation.cut_off, impossible, members_);
  const std::map<NodeId, delegation::FixedNode>& fixed = pins_now.fixed;
  const std::vector<NodeId>& todo = pins_now.todo;
  const tst::Tst rt = remaining_tst(tst_, pins_now.dropped);
  delegation::AllocationResult r;
  r.status = delegation::AllocationStatus::kNoAllocation;
  if (!todo.empty() && !rt.empty() && !contact.empty()) {
    // Every platform flying the mission now answers to the mission operator (borrowed ones
    // included), which runs the repair.
    const std::string mission_op =
        !opt_.config.mission_operator.empty()
            ? opt_.config.mission_operator
            : (s_.operators.empty() ? std::string() : s_.operators[0].name);
    std::vector<delegation::TeamMember> team;
    for (const auto& p : contact) {
      delegation::TeamMember m;
      m.model = *agents_[p]->model;
      const Agent& ag = *agents_[p];
      m.start = ag.phase == Phase::kAction ? ag.after_current : ag.nominal;
      m.operator_name = mission_op.empty() ? m.model.operator_name : mission_op;
      team.push_back(std::move(m));
    }
    // Platforms out of radio contact keep their plan: unavailable members holding their
    // pinned nodes, from where they are now.
    for (const auto& p : cut_off) {
      delegation::TeamMember m;
      m.model = *agents_[p]->model;
      const Agent& ag = *agents_[p];
      m.start = ag.phase == Phase::kAction ? ag.after_current : ag.nominal;
      m.operator_name = m.model.operator_name;
      m.available = false;
      team.push_back(std::move(m));
    }
    // Platforms that are gone but did nodes that stay pinned (done before the failure) take
    // part as unavailable members, so the pinned nodes keep their platform.
    // (A pinned coalition node: every member.)
    for (const auto& [n, f] : fixed) {
      (void)n;
      std::vector<std::string> holders = f.members;
      if (holders.empty()) holders.push_back(f.platform);
      for (const std::string& h : holders) {
        if (std::find(live.begin(), live.end(), h) != live.end()) continue;
        if (std::any_of(team.begin(), team.end(),
                        [&](const delegation::TeamMember& t) { return t.model.name == h; }))
          continue;
        const Agent& ag = *agents_[h];
        delegation::TeamMember m;
        m.model = *ag.model;
        m.model.home_place.reset();
        m.start = ag.nominal;
        m.operator_name = m.model.operator_name;
        m.available = false;
        team.push_back(std::move(m));
      }
    }
    std::vector<delegation::OperatorSpec> ops;
    for (const auto& o : s_.operators) ops.push_back({o.name, {}});
    delegation::AllocationConfig cfg = opt_.config;
    cfg.on_check = {};
    auto fn = opt_.reallocate ? opt_.reallocate : ReallocateFn(&delegation::reallocate);
    if (sim_.now().count_ns() < now()) sim_.run_until(des::Time::ns(now()));
    tst::Tst with_deadline = rt;
    if (result_.deadline_ns) (void)with_deadline.add_deadline(*result_.deadline_ns);
    const des::Time t_rel = des::Time::ns(rel(now()));
    // In place: a node not started keeps its platform when that one is alive and in contact
    // (its times are re-planned); only the failed node and the nodes of lost platforms are
    // auctioned.
    const std::map<NodeId, delegation::FixedNode> kept =
        in_place_pins(fixed, todo, owner_, contact, failed, members_);
    // One approach on a simulator and network: the operator's deadline first, without it when
    // no allocation meets it; in place falls back to from-scratch when it finds nothing.
    struct Attempt {
      delegation::AllocationResult r;
      bool dropped_deadline = false;
      bool fell_back = false;
    };
    auto attempt = [&](RepairMode m, des::Simulator& sim, des::Network& net) {
      Attempt a;
      for (const RepairMode step : {m, RepairMode::kFromScratch}) {
        const auto& pins = step == RepairMode::kInPlace ? kept : fixed;
        a.r = delegation::AllocationResult{};
        a.r.status = delegation::AllocationStatus::kNoAllocation;
        a.dropped_deadline = false;
        if (result_.deadline_ns)
          a.r = fn(sim, net, with_deadline, pins, t_rel, team, ops, *s_.cost_model, cfg);
        if (a.r.status != delegation::AllocationStatus::kAllocated) {
          a.dropped_deadline = result_.deadline_ns.has_value();
          a.r = fn(sim, net, rt, pins, t_rel, team, ops, *s_.cost_model, cfg);
        }
        if (a.r.status == delegation::AllocationStatus::kAllocated ||
            step == RepairMode::kFromScratch)
          break;
        a.fell_back = true;
      }
      return a;
    };
    const RepairMode mode = opt_.repair.value_or(s_.execution.repair);
    rec.mode = mode;
    Attempt chosen = attempt(mode, sim_, net_);
    r = chosen.r;
    rec.fell_back = chosen.fell_back;
    const bool dropped_deadline = chosen.dropped_deadline;
    const bool allocated = r.status == delegation::AllocationStatus::kAllocated;
    // The problem the answer solved: the remaining TST (with the deadline unless dropped) and
    // the pins of the approach that answered.
    const tst::Tst& solved = dropped_deadline || !result_.deadline_ns ? rt : with_deadline;
    const auto& pins = mode == RepairMode::kInPlace && !chosen.fell_back ? kept : fixed;
    if (allocated) rec.makespan_s = seconds(r.makespan_ns);
    // What the other approach would have given: computed aside on a loss-free copy of the
    // allocation's network (the protocol's answer does not depend on losses), never flown.
    if (opt_.repair_counterfactual && allocated) {
      if (chosen.fell_back) {
        rec.other_makespan_s = rec.makespan_s;  // from-scratch is what answered
      } else {
        des::Simulator aside;
        des::LinkModel link = cfg.link;
        link.loss = link.duplication = link.reorder = 0.0;
        des::Network aside_net(aside, des::RandomStream::derive(opt_.seed, "repair-aside"), link);
        const RepairMode other =
            mode == RepairMode::kInPlace ? RepairMode::kFromScratch : RepairMode::kInPlace;
        const Attempt o = attempt(other, aside, aside_net);
        if (o.r.status == delegation::AllocationStatus::kAllocated &&
            o.dropped_deadline == dropped_deadline)
          rec.other_makespan_s = seconds(o.r.makespan_ns);
      }
    }
    // The optimum of the remaining problem (unpinned: either approach's answer is one of its
    // allocations), by the independent brute force, when the problem is small.
    if (allocated && opt_.regret_max_nodes > 0 &&
        static_cast<int>(todo.size()) <= opt_.regret_max_nodes) {
      const verify::Problem whole = repair_problem(solved, fixed, rel(now()), team, *s_.cost_model);
      verify::BruteForceOptions bo;
      bo.max_steps = opt_.regret_max_steps;
      const verify::BruteForceResult best = verify::brute_force(whole, bo);
      if (best.feasible()) {
        rec.optimum_s = seconds(best.best_makespan_ns);
        rec.regret_s = *rec.makespan_s - *rec.optimum_s;
      }
    }
    // The independent verifier checks the repair against the problem it posed; a repair that
    // finds none says why.
    if (opt_.verify) {
      const verify::Problem problem =
          repair_problem(solved, pins, rel(now()), team, *s_.cost_model);
      if (!r.schedule.empty()) {
        const verify::Verdict v = verify::verify(problem, answer_of(r));
        rec.verified = v.ok();
        if (!v.ok()) rec.verification = v.text;
        if (!v.ok() && result_.verification_failure.empty())
          result_.verification_failure = "repair after " + failed_name + ": " + v.text;
      }
      if (r.status == delegation::AllocationStatus::kNoAllocation) {
        const verify::Explanation e =
            verify::explain_no_allocation(problem, failure_hint(r, *problem.tst));
        rec.reason = verify::to_json(e, *problem.tst);
        rec.text += "no allocation: " + e.text + "; ";
      }
    }
    if (opt_.trace) net_.set_trace(opt_.trace);
    // Re-attach our receivers (the protocol resets the endpoints it used).
    attach_receivers();
    rec.status = repair_status(r.status);
    if (r.status == delegation::AllocationStatus::kAllocated) {
      if (dropped_deadline) rec.text = "deadline dropped: no allocation meets it; ";
      for (NodeId n : todo) {
        auto it = r.allocation.find(n);
        if (it == r.allocation.end()) continue;
        rec.reallocated.emplace_back(tst_.node(n).name, it->second);
        if (status(n) == NodeStatus::kFailed) {
          result_.record.note_repair(n, rel(now()), "re-allocated to " + it->second);
          set_st(n, NodeStatus::kPending, rel(now()));
        }
      }
      // Everyone in contact learns what the protocol carried: the nodes done so far. Those out
      // of contact hear it from the first platform in contact, as execution messages re-sent
      // until their radio is back.
      for (const auto& p : contact)
        for (const auto& [n, f] : fixed)
          if (status(n) == NodeStatus::kSucceeded) {
            learn(*agents_[p], n, true, t0_ + f.start_ns);
            learn(*agents_[p], n, false, t0_ + f.end_ns);
          }
      for (const auto& p : cut_off)
        for (const auto& [n, f] : fixed)
          if (status(n) == NodeStatus::kSucceeded && owner_[n] != p) {
            for (const bool start : {true, false}) {
              const std::string text = std::string(start ? "started " : "done ") +
                                       tst_.node(n).name + " " +
                                       std::to_string(t0_ + (start ? f.start_ns : f.end_ns));
              sends_.push_back(std::make_unique<PendingSend>(PendingSend{p, text, 0, false}));
              send_exec(contact.front(), sends_.back().get());
            }
          }
      apply_plan(r, false);
    }
  } else {
    rec.status = todo.empty()      ? RepairStatus::kNothingLeft
                 : live.empty()    ? RepairStatus::kNoLivePlatform
                 : contact.empty() ? RepairStatus::kNoPlatformInRadioContact
                                   : RepairStatus::kNothingLeft;
  }
  for (const auto& p : cut_off) {
    std::string mine;
    for (const auto& [n, f] : fixed)
      if ((f.platform == p ||
           std::find(f.members.begin(), f.members.end(), p) != f.members.end()) &&
          status(n) == NodeStatus::kPending)
        mine += (mine.empty() ? "" : " ") + tst_.node(n).name;
    rec.text += p + " out of radio contact" + (mine.empty() ? "" : ", keeps " + mine) + "; ";
  }
  if (rec.status != RepairStatus::kAllocated) {
    for (NodeId n : todo) {
      const std::string reason = "not re-allocated after the failure of " + failed_name + " (" +
                                 std::string(to_string(rec.status)) + ")";
      reasons_[n] = reason;
      rec.impossible.emplace_back(tst_.node(n).name, reason);
      if (status(n) == NodeStatus::kFailed) {
        result_.record.note_error(n, rel(now()), reason);
        continue;
      }
      set_st(n, NodeStatus::kAborted, rel(now()), reason);
      if (log_)
        log_->line(now(), "node_end",
                   {{"node", tst_.node(n).name},
                    {"platform", owner_.count(n) ? owner_[n] : std::string()},
                    {"status", "aborted"},
                    {"text", reason}});
    }
    for (const auto& [name, ag] : agents_) {
      ag->queue.clear();
      if (ag->alive && ag->phase != Phase::kAction) ag->phase = Phase::kDone;
    }
  }
  rec.text += why + ": " + std::to_string(rec.reallocated.size()) + " node(s) re-allocated, " +
              std::to_string(rec.impossible.size()) + " cannot be done";
  if (failed != tst::kNoNode) result_.record.note_repair(failed, rel(now()), rec.text);
  if (log_) {
    nlohmann::ordered_json re = nlohmann::ordered_json::array(),
                           im = nlohmann::ordered_json::array();
    for (const auto& [n, p] : rec.reallocated) re.push_back({{"node", n}, {"platform", p}});
    for (const auto& [n, why2] : rec.impossible) im.push_back({{"node", n}, {"reason", why2}});
    log_->line(now(), "repair",
               {{"failed_node", failed_name},
                {"status", to_string(rec.status)},
                {"reallocated", re},
                {"lost_boxes", rec.lost_boxes},
                {"impossible", im},
                {"text", rec.text},
                {"verified", rec.verified ? nlohmann::ordered_json(*rec.verified) : nullptr},
                {"mode", to_string(rec.mode)},
                {"makespan_s", opt_seconds(rec.makespan_s)},
                {"other_makespan_s", opt_seconds(rec.other_makespan_s)},
                {"optimum_s", opt_seconds(rec.optimum_s)},
                {"regret_s", opt_seconds(rec.regret_s)}});
    log_event("repair", "repair after " + failed_name + ": " + rec.text);
  }
  result_.repairs.push_back(std::move(rec));
}

}  // namespace tstsim::scenarios::execution
