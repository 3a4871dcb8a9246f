#pragma once
// A lower bound on the optimal makespan of a verify::Problem, computed without any search (the
// allocator's or brute force's): it reads only the TST model, the platform models and the cost
// model. The bound is the largest of
//  (a) the critical path: the earliest te(root) of the TST's own network (structure, time
//      bounds, node and tree constraints, operator constraints in force; deadlines only cap and
//      are left out) with every primitive action lasting its shortest duration on any capable
//      platform;
//  (b) for each platform, the sum of the shortest durations of the actions only it can do (its
//      timeline is sequential);
//  (c) an assignment relaxation: for each capability (and for all actions), the total shortest
//      work of the actions needing it divided by the number of platforms that have it.
// An action's shortest duration on a platform is the minimum of CostModel::estimate's
// duration_ns over the platform's start state and the states after each other action estimated
// from its start. Travel and return home are left out (they only add). See docs/delegation.md,
// "Lower bound".

#include <cstdint>
#include <optional>

#include "delegation/verify/network.h"

namespace tstsim::verify {

/// The bound and its three parts (ns).
struct LowerBound {
  std::int64_t bound_ns = 0;          ///< max of the three
  std::int64_t critical_path_ns = 0;  ///< (a)
  std::int64_t sole_platform_ns = 0;  ///< (b)
  std::int64_t assignment_ns = 0;     ///< (c)
};

/// The lower bound of a first allocation's problem. nullopt when it does not apply: a repair
/// (pinned nodes or now_ns > 0), an action no available platform can do, or a TST network
/// that is inconsistent with the shortest durations (then no allocation exists either).
[[nodiscard]] std::optional<LowerBound> lower_bound(const Problem& problem);

}  // namespace tstsim::verify
