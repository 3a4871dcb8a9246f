#pragma once
// Wiring of a scenario into the allocation stage: the team, the operators and the settings
// delegation::allocate_mission needs, and the outputs a user gets (report.json, gantt.svg, the
// summary table on stdout).

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "delegation/allocator.h"
#include "delegation/guarantee.h"
#include "delegation/verify/explain.h"
#include "scenarios/report/gantt.h"
#include "scenarios/scenario.h"

namespace tstsim::scenarios {

/// Command-line overrides of the scenario's own settings.
struct AllocateOverrides {
  std::optional<std::string> strategy;
  std::optional<std::string> backtracking;
  std::optional<std::string> bid;      ///< --bid
  std::optional<std::string> improve;  ///< --improve
  std::optional<bool> lookahead;       ///< --lookahead
  std::optional<std::uint64_t> seed;
};

/// Team members (fleet + start states) as delegation sees them.
[[nodiscard]] std::vector<delegation::TeamMember> make_team(const Scenario& s);
/// Operators and their scripts.
[[nodiscard]] std::vector<delegation::OperatorSpec> make_operators(const Scenario& s);
/// Allocation settings from the scenario and the overrides (InputError on bad values).
[[nodiscard]] delegation::AllocationConfig make_config(const Scenario& s,
                                                       const AllocateOverrides& o);

/// Run the allocation stage of a scenario.
[[nodiscard]] delegation::AllocationResult run_allocation(const Scenario& s,
                                                          const delegation::AllocationConfig& c);

/// report.json of the allocation stage: scenario, seed, strategy, allocation, schedule,
/// makespan_s, messages, backjumps, protocol_time_s, cpu_time_s, proposals, ..., guarantee
/// ("complete" or {level, reason}: delegation/guarantee.h) and travel_closure.
/// `g`: the answer's guarantee when already computed (answer_guarantee), else computed here.
[[nodiscard]] nlohmann::json allocation_report(const Scenario& s,
                                               const delegation::AllocationResult& r,
                                               const delegation::Guarantee* g = nullptr);
/// The guarantee the answer `r` carries: the instance's (delegation::analyze_guarantee), and
/// sound only when platforms became unreachable during the search (sub-trees were then searched
/// without them, so "no allocation" and the exhaustive optimum are not proofs).
[[nodiscard]] delegation::Guarantee answer_guarantee(const Scenario& s,
                                                     const delegation::AllocationResult& r);
/// The entries of the cost model's travel closure that differ from the given travel, for the
/// fleet (report key "travel_closure": platform, table, from, to, given_s, closed_s, via).
[[nodiscard]] nlohmann::json travel_closure_json(const Scenario& s);
/// The Gantt chart of the allocation.
[[nodiscard]] GanttChart allocation_gantt(const Scenario& s, const delegation::AllocationResult& r);
/// The readable summary: status, makespan, a table of nodes (node, action, platform, start, end)
/// and the message counts; with `reason`, why no allocation exists (after the status line).
[[nodiscard]] std::string allocation_summary(const Scenario& s,
                                             const delegation::AllocationResult& r,
                                             const verify::Explanation* reason = nullptr,
                                             const delegation::Guarantee* g = nullptr);

/// Write report.json and gantt.svg into `dir` (created if missing), atomically; and trace.log
/// (one protocol message per line) when `trace` is given.
void write_allocation_outputs(const std::string& dir, const nlohmann::json& report,
                              const GanttChart& gantt,
                              const std::vector<std::string>* trace = nullptr);
/// The protocol trace as text: one line per message sent, newline-terminated.
[[nodiscard]] std::string trace_text(const std::vector<std::string>& trace);

}  // namespace tstsim::scenarios
