// Coalition nodes in execution: one node in several members' timelines (issue 13). Every member
// flies to the node's start place on its own; the node starts when the last member is there and
// every member may start it (its own knowledge of the predecessors), and ends when every
// member's part is done (a member done first holds, hovering). The leader (the first member in
// team order) does the node's cargo operations; the others fly its flights beside it (at its
// speed with the load it carries then, when slower than their own). A member
// that fails, or is lost during the node, fails the node for all: the others stop where they
// are and the repair re-allocates, as for a node of one platform.
#include <algorithm>

#include "scenarios/execution/executor.h"
#include "vehicles/cost/action_models.h"

namespace tstsim::scenarios::execution {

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
