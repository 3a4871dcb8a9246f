#include "scenarios/execution/result.h"

#include <algorithm>
#include <cmath>

#include "scenarios/execution/time_text.h"

namespace tstsim::scenarios {

using execution::fmt_s;
using execution::opt_seconds;
using execution::seconds;

RepairStatus repair_status(delegation::AllocationStatus s) {
  switch (s) {
    case delegation::AllocationStatus::kAllocated:
      return RepairStatus::kAllocated;
    case delegation::AllocationStatus::kNoAllocation:
      return RepairStatus::kNoAllocation;
    case delegation::AllocationStatus::kSearchLimit:
      return RepairStatus::kSearchLimit;
  }
  return RepairStatus::kNoAllocation;
}

std::string_view to_string(RepairStatus s) {
  switch (s) {
    case RepairStatus::kAllocated:
    case RepairStatus::kNoAllocation:
    case RepairStatus::kSearchLimit:
      break;
    case RepairStatus::kNothingLeft:
      return "nothing-left";
    case RepairStatus::kNoLivePlatform:
      return "no-live-platform";
    case RepairStatus::kNoPlatformInRadioContact:
      return "no-platform-in-radio-contact";
  }
  // The re-allocation's own outcomes keep the delegation status' names.
  return delegation::to_string(
      s == RepairStatus::kAllocated     ? delegation::AllocationStatus::kAllocated
      : s == RepairStatus::kSearchLimit ? delegation::AllocationStatus::kSearchLimit
                                        : delegation::AllocationStatus::kNoAllocation);
}

std::optional<bool> ExecutionResult::met_deadline(std::string* why) const {
  if (!deadline_ns) return std::nullopt;
  std::string reason;
  if (!completed) {
    reason = "the mission did not complete: " + stop_reason;
  } else if (!all_succeeded) {
    std::string failed;
    for (const auto& n : nodes)
      if (n.status != tst::NodeStatus::kSucceeded)
        failed +=
            (failed.empty() ? "" : ", ") + n.name + " " + std::string(tst::to_string(n.status));
    reason = "the mission did not succeed (" + failed + ")";
  } else if (makespan_ns > *deadline_ns) {
    reason = "makespan " + fmt_s(makespan_ns) + " after the deadline " + fmt_s(*deadline_ns);
  }
  if (why) *why = reason;
  return reason.empty();
}

nlohmann::ordered_json ExecutionResult::to_json(bool with_performance) const {
  using oj = nlohmann::ordered_json;
  auto opt_s = [](const std::optional<std::int64_t>& v) -> oj {
    return v ? oj(seconds(*v)) : oj(nullptr);
  };
  oj j;
  j["status"] =
      completed ? (all_succeeded ? "succeeded" : "completed-with-failures") : "incomplete";
  j["makespan_s"] = seconds(makespan_ns);
  j["planned_makespan_s"] = seconds(planned_makespan_ns);
  j["deadline_s"] = deadline_ns ? oj(seconds(*deadline_ns)) : oj(nullptr);
  std::string deadline_why;
  const auto met = met_deadline(&deadline_why);
  j["met_deadline"] = met ? oj(*met) : oj(nullptr);
  if (met && !*met) j["deadline_reason"] = deadline_why;
  if (!completed) j["stopped"] = {{"reason", stop_reason}, {"undone", undone}};
  oj nodes_j = oj::array();
  for (const auto& n : nodes) {
    oj e;
    e["node"] = n.name;
    e["action"] = n.action;
    e["platform"] = n.platform;
    if (!n.members.empty()) e["members"] = n.members;
    e["status"] = std::string(tst::to_string(n.status));
    e["planned_start_s"] = opt_s(n.planned_ts_ns);
    e["planned_end_s"] = opt_s(n.planned_te_ns);
    e["actual_start_s"] = opt_s(n.actual_ts_ns);
    e["actual_end_s"] = opt_s(n.actual_te_ns);
    e["delay_s"] = n.actual_te_ns && n.planned_te_ns
                       ? oj(seconds(*n.actual_te_ns - *n.planned_te_ns))
                       : oj(nullptr);
    if (!n.reason.empty()) e["reason"] = n.reason;
    nodes_j.push_back(e);
  }
  j["nodes"] = nodes_j;
  oj boxes;
  boxes["delivered"] = boxes_delivered;
  boxes["lost"] = boxes_lost;
  oj fin = oj::object();
  for (const auto& [b, w] : box_final) fin[b] = w;
  boxes["final"] = fin;
  j["boxes"] = boxes;
  oj f = oj::array();
  for (const auto& x : faults)
    f.push_back({{"t_s", seconds(x.t_ns)},
                 {"kind", to_string(x.kind)},
                 {"target", x.target},
                 {"text", x.text}});
  j["faults"] = f;
  oj r = oj::array();
  for (const auto& x : repairs) {
    oj re = oj::array(), im = oj::array();
    for (const auto& [n, p] : x.reallocated) re.push_back({{"node", n}, {"platform", p}});
    for (const auto& [n, why] : x.impossible) im.push_back({{"node", n}, {"reason", why}});
    r.push_back({{"t_s", seconds(x.t_ns)},
                 {"failed_node", x.failed_node},
                 {"status", to_string(x.status)},
                 {"reallocated", re},
                 {"impossible", im},
                 {"lost_boxes", x.lost_boxes},
                 {"text", x.text},
                 {"mode", to_string(x.mode)},
                 {"fell_back", x.fell_back},
                 {"makespan_s", opt_seconds(x.makespan_s)},
                 {"other_makespan_s", opt_seconds(x.other_makespan_s)},
                 {"optimum_s", opt_seconds(x.optimum_s)},
                 {"regret_s", opt_seconds(x.regret_s)}});
  }
  j["repairs"] = r;
  j["execution_errors"] = execution_errors;
  oj ce = oj::array();
  for (const auto& e : action_errors)
    ce.push_back({{"type", e.action},
                  {"count", e.count},
                  {"mean_error_pct", e.mean_error_pct},
                  {"max_abs_error_pct", e.max_abs_error_pct}});
  j["cost_model_error"] = ce;
  oj legs_j = oj::array();
  for (const auto& l : legs)
    legs_j.push_back({{"platform", l.platform},
                      {"node", l.node},
                      {"action", l.action},
                      {"load", l.load},
                      {"predicted_s", l.predicted_s},
                      {"predicted_motion_s", l.predicted_motion_s},
                      {"flown_s", l.flown_s},
                      {"settled_s", l.settled_s},
                      {"length_m", l.path_length_m},
                      {"min_clearance_m", l.min_clearance_m}});
  j["legs"] = legs_j;
  j["custody"] = {{"checks", custody_checks}, {"violation", custody_violation}};
  j["execution_messages"] = execution_messages;
  oj phys;
  phys["steps"] = physics_steps;
  phys["sim_time_s"] = physics_sim_s;
  if (with_performance) {
    phys["wall_time_s"] = physics_wall_s;
    phys["realtime_factor"] = physics_wall_s > 0 ? physics_sim_s / physics_wall_s : 0.0;
  }
  j["physics"] = phys;
  return j;
}

void add_repair_verdicts(nlohmann::json& report, const ExecutionResult& e) {
  if (!report.contains("execution") || !report["execution"].contains("repairs")) return;
  auto& repairs = report["execution"]["repairs"];
  for (std::size_t i = 0; i < e.repairs.size() && i < repairs.size(); ++i) {
    const RepairOutcome& r = e.repairs[i];
    repairs[i]["verified"] = r.verified ? nlohmann::json(*r.verified) : nlohmann::json(nullptr);
    if (!r.verification.empty()) repairs[i]["verification"] = r.verification;
    if (!r.reason.is_null()) repairs[i]["reason"] = r.reason;
  }
}

}  // namespace tstsim::scenarios
