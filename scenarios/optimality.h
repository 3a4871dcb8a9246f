#pragma once
// How far an allocation is from the optimum, for the report and the summary: the independent
// lower bound (delegation/verify/lower_bound.h) on the scenario's problem with the team at the
// end of the run (operator constraints left out: the bound stays valid), the gap of the
// allocation's makespan to it, and whether the branch and bound (exhaustive strategy or
// --improve) finished on an instance whose search is complete (then the allocation is optimal).
// Computed only when the run asked for it (exhaustive strategy or --improve), on problems of at
// most kMaxLowerBoundActions primitive actions (the bound's estimates grow quadratically).

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "delegation/allocator.h"
#include "delegation/guarantee.h"
#include "scenarios/scenario.h"

namespace tstsim::scenarios {

inline constexpr std::size_t kMaxLowerBoundActions = 300;

/// The allocation's optimality figures.
struct Optimality {
  bool computed = false;  ///< the run asked for them
  /// The best proven lower bound on the optimum: the makespan itself when `optimal` (the
  /// finished branch and bound is the proof), else the relaxation bound.
  std::optional<std::int64_t> lower_bound_ns;
  std::optional<std::int64_t> relaxation_bound_ns;  ///< search-free bound (lower_bound.h)
  std::optional<double> gap_pct;  ///< (makespan - lower bound) / lower bound * 100, when allocated
  bool optimal = false;           ///< the branch and bound finished and the guarantee is complete
};

[[nodiscard]] Optimality optimality_of(const Scenario& s, const delegation::AllocationResult& r,
                                       const delegation::Guarantee& g);
/// Adds lower_bound_s, relaxation_bound_s, optimality_gap_pct and optimal (when computed) to a
/// report.
void add_optimality(nlohmann::json& report, const Optimality& o);
/// "optimality lower bound 250.0 s, gap 3.2 %, optimal (branch and bound finished)\n", or "".
[[nodiscard]] std::string optimality_line(const Optimality& o);

}  // namespace tstsim::scenarios
