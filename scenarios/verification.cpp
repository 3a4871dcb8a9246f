#include "scenarios/verification.h"

#include "scenarios/runner.h"

namespace tstsim::scenarios {
namespace {

using Kind = delegation::OperatorScriptStep::Kind;

std::string operator_of(const delegation::TeamMember& m) {
  return m.operator_name.empty() ? m.model.operator_name : m.operator_name;
}

}  // namespace

OperatorInForce operator_in_force(const std::vector<delegation::TeamMember>& team,
                                  const std::vector<delegation::OperatorSpec>& ops,
                                  const std::string& mission_operator) {
  OperatorInForce out;
  const delegation::OperatorSpec* op = nullptr;
  for (const auto& o : ops)
    if (o.name == mission_operator) op = &o;
  if (!op && mission_operator.empty() && !ops.empty()) op = &ops.front();
  const std::string name = op ? op->name : mission_operator;
  std::map<std::string, std::set<std::string>> owned;  // operator -> platforms it may lend
  for (const auto& m : team) {
    owned[operator_of(m)].insert(m.model.name);
    if (m.available && operator_of(m) == name) out.team.insert(m.model.name);
  }
  if (!op) return out;
  const auto& script = op->script;
  std::size_t end = script.size();
  for (std::size_t k = 0; k < script.size(); ++k)
    if (script[k].kind == Kind::kApprove) {
      end = k;
      break;
    }
  std::size_t last_reject = end;  // none
  for (std::size_t k = 0; k < end; ++k)
    if (script[k].kind == Kind::kReject) last_reject = k;
  if (last_reject == end) return out;  // nothing was in force while searching
  owned[name].clear();                 // the mission operator lends nothing to itself
  for (std::size_t k = 0; k < last_reject; ++k) {
    const auto& s = script[k];
    switch (s.kind) {
      case Kind::kAddDeadline:
        out.deadline_ns = s.deadline_ns;
        break;
      case Kind::kAddConstraint:
        out.added.push_back({s.constraint, s.text});
        break;
      case Kind::kBorrow: {
        bool available = false;
        for (const auto& m : team)
          available = available || (m.model.name == s.platform && m.available);
        if (available && owned[s.from].erase(s.platform)) out.team.insert(s.platform);
        break;
      }
      case Kind::kWithdraw:
        out.team.erase(s.platform);
        break;
      case Kind::kApprove:
      case Kind::kReject:
        break;
    }
  }
  return out;
}

verify::Problem allocation_problem(const Scenario& s,
                                   const std::vector<delegation::TeamMember>& team,
                                   const OperatorInForce& in_force) {
  verify::Problem p;
  p.tst = &s.tst;
  p.cost = s.cost_model.get();
  for (const auto& m : team)
    p.team.push_back({m.model, m.start, m.available && in_force.team.count(m.model.name) > 0});
  p.deadline_ns = in_force.deadline_ns;
  p.added = in_force.added;
  return p;
}

verify::Problem repair_problem(const tst::Tst& tst,
                               const std::map<tst::NodeId, delegation::FixedNode>& fixed,
                               std::int64_t now_ns, const std::vector<delegation::TeamMember>& team,
                               const vehicles::CostModel& cost) {
  verify::Problem p;
  p.tst = &tst;
  p.cost = &cost;
  for (const auto& m : team) p.team.push_back({m.model, m.start, m.available});
  for (const auto& [n, f] : fixed)
    p.pinned[n] = {f.platform, f.times, f.start_ns, f.end_ns, f.members};
  p.now_ns = now_ns;
  return p;
}

verify::Answer answer_of(const delegation::AllocationResult& r) {
  verify::Answer a;
  a.platform_of = r.allocation;
  a.members_of = r.members;  // coalition nodes
  a.timelines = r.timelines;
  for (const auto& s : r.schedule) a.times[s.node] = {s.start_ns, s.end_ns};
  a.completion_ns = r.platform_completion_ns;
  a.makespan_ns = r.makespan_ns;
  return a;
}

verify::FailureHint failure_hint(const delegation::AllocationResult& r, const tst::Tst& tst) {
  return failure_hint_of(r, tst);
}

Verification check_allocation(const Scenario& s, const delegation::AllocationResult& r,
                              bool verify) {
  Verification v;
  const std::vector<delegation::TeamMember> team = make_team(s);
  const OperatorInForce in_force = operator_in_force(team, make_operators(s), s.mission_operator);
  const verify::Problem p = allocation_problem(s, team, in_force);
  if (verify) {
    v.ran = true;
    if (!r.schedule.empty()) v.verdict = verify::verify(p, answer_of(r));
  }
  if (r.status == delegation::AllocationStatus::kNoAllocation)
    v.reason = verify::explain_no_allocation(p, failure_hint(r, s.tst));
  return v;
}

void add_to_report(nlohmann::json& report, const Verification& v, const tst::Tst& tst) {
  report["verified"] = v.ran && v.verdict.ok();
  if (v.failed()) report["verification"] = v.verdict.text;
  if (v.reason) report["reason"] = verify::to_json(*v.reason, tst);
}

}  // namespace tstsim::scenarios
