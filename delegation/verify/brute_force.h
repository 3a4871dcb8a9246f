#pragma once
// Exhaustive search over every allocation of a verify::Problem: every platform assignment of the
// primitive nodes (for a coalition node every minimal cover within its size bounds, one decision
// appending the node to every member's timeline) x every order of each platform's timeline, on the
// verifier's own network (verify::Network), with its own incremental earliest-time propagation.
// Independent of the agents and of tst::build_tst_network; the oracle for "no allocation" answers
// and optima in the tests, and the explainer's tool for finding which nodes conflict.
//
// Timelines are built by appending only, in a canonical interleaving (each configuration of
// timelines is reached exactly once), so a partial network's constraints are a subset of every
// completion's, whatever the cost model (non-metric travel, state-dependent costs): pruning an
// inconsistent partial allocation is sound. The optimum uses branch and bound on te(root), a
// lower bound of every completion's makespan.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "delegation/verify/network.h"

namespace tstsim::verify {

/// Settings of one exhaustive search.
struct BruteForceOptions {
  Scope scope;                  ///< which part of the problem (default: all of it)
  bool optimum = true;          ///< false: stop at the first allocation found
  std::uint64_t max_steps = 0;  ///< appends tried before giving up (0: no bound)
};

/// What the search found.
struct BruteForceResult {
  enum class Status {
    kFeasible,    ///< an allocation exists (best_* hold the optimum when `optimum`)
    kInfeasible,  ///< none exists: every assignment and order was tried or soundly pruned
    kBudget,      ///< max_steps reached before the search finished
  };
  Status status = Status::kInfeasible;
  std::int64_t best_makespan_ns = 0;  ///< max(completions, te(root)) of the best allocation
  std::map<std::string, std::vector<tst::NodeId>> best_timelines;
  /// Coalition nodes of the best allocation: every member in fleet order (as
  /// verify::Answer::members_of); a coalition node is on each member's timeline.
  std::map<tst::NodeId, std::vector<std::string>> best_members_of;
  std::uint64_t steps = 0;   ///< appends tried
  std::uint64_t leaves = 0;  ///< complete allocations evaluated

  [[nodiscard]] bool feasible() const { return status == Status::kFeasible; }
};

/// Searches every allocation of `problem` (restricted to options.scope).
[[nodiscard]] BruteForceResult brute_force(const Problem& problem,
                                           const BruteForceOptions& options = {});

}  // namespace tstsim::verify
