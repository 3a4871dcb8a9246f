#pragma once
// The mission as every agent of the delegation protocol knows it: the TST in pre-order
// indices, the team, the TST's own difference constraints and the agent variable numbering.
// Internal to delegation/: the public entry points are in delegation/allocator.h.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "delegation/allocator.h"
#include "tst/tst.h"
#include "vehicles/cost/cost_model.h"

namespace tstsim::delegation::detail {

/// The origin variable in agent var numbering.
inline constexpr int kOriginVar = -1;

/// A difference constraint `to - from <= w` over agent variables (node indices n0, n1 it
/// involves, -1 for none; vars -1 = origin).
struct TConstraint {
  int from = kOriginVar;
  int to = kOriginVar;
  std::int64_t w = 0;
  int n0 = -1, n1 = -1;
  friend bool operator==(const TConstraint&, const TConstraint&) = default;
};

/// The mission as every agent knows it (the TST the cfp messages carry), in pre-order indices.
struct Problem {
  const tst::Tst* tst = nullptr;
  int n = 0;                       ///< nodes
  int num_platforms = 0;           ///< team members (all, available or not)
  std::vector<tst::NodeId> order;  ///< allocation order (pre-order; make_problem)
  std::vector<int> index_of;       ///< NodeId -> index (-1)
  std::vector<int> parent, end;    ///< parent index (-1 root), end of subtree (exclusive)
  std::vector<std::vector<int>> children;
  std::vector<char> primitive;
  std::vector<std::vector<std::string>> caps;
  std::vector<vehicles::ActionRequest> request;
  std::vector<std::string> name;
  std::vector<std::string> blob;  ///< compact text of the sub-TST, carried by cfp
  // The team and the operators as given (read-only, known to every agent).
  std::vector<std::string> platform_name;
  std::vector<char> platform_available;  ///< not busy with another mission (lendable)
  std::vector<std::string> operator_name;
  std::vector<TConstraint> tcs;  ///< the TST's own constraints
  std::vector<std::vector<int>> tcs_of;
  // Re-allocation: nodes pinned to a platform (-1: free) and times; mission "now".
  std::vector<int> fixed_pid;
  std::vector<char> fixed_times;  ///< pinned node whose times are pinned too (done / running)
  /// A pinned coalition node's members (platform ids in fleet order; fixed_pid is the first);
  /// empty for every other node.
  std::vector<std::vector<int>> fixed_members;
  std::int64_t t0 = 0;
  // Coalition nodes (docs/delegation.md "Coalition nodes"): a slot per coalition node (-1: an
  // ordinary node) and its requirement. Every member p holds its own copy of the node's ts/te
  // (var_cts / var_cte), which its timeline constrains and which links equal the node's. A
  // coalition node pinned in time by a re-allocation has no slot (its leader holds its times;
  // it is on no timeline); one pinned to its members only keeps its slot (its one cover is
  // fixed_members); one pinned to a platform without members has none (that platform alone).
  std::vector<int> coal_slot;
  std::vector<tst::Coalition> coal;  ///< per slot

  [[nodiscard]] int var_ts(int i) const { return 2 * i; }
  [[nodiscard]] int var_te(int i) const { return 2 * i + 1; }
  [[nodiscard]] int var_done(int pid) const { return 2 * n + pid; }
  [[nodiscard]] int num_vars() const {
    return 2 * n + num_platforms + 2 * static_cast<int>(coal.size()) * num_platforms;
  }
  [[nodiscard]] int node_of_var(int v) const { return v >= 0 && v < 2 * n ? v / 2 : -1; }
  [[nodiscard]] bool coalition(int i) const { return coal_slot[i] >= 0; }
  [[nodiscard]] bool has_coalitions() const { return !coal.empty(); }
  /// Member p's copies of coalition node i's ts and te.
  [[nodiscard]] int var_cts(int i, int pid) const {
    return 2 * n + num_platforms + 2 * (coal_slot[i] * num_platforms + pid);
  }
  [[nodiscard]] int var_cte(int i, int pid) const { return var_cts(i, pid) + 1; }
  /// The platform owning a variable that belongs to no node's owner (a completion `done`, a
  /// member's copy); -1 for node variables and the origin.
  [[nodiscard]] int platform_of_var(int v) const {
    if (v < 2 * n) return -1;
    if (v < 2 * n + num_platforms) return v - 2 * n;
    return ((v - 2 * n - num_platforms) / 2) % num_platforms;
  }
  /// A node whose allocation is a real choice: a free primitive action, or one pinned to a
  /// platform but not in time (its timeline position is the choice).
  [[nodiscard]] bool decision(int i) const {
    return primitive[i] && (fixed_pid[i] < 0 || !fixed_times[i]);
  }
};

/// Builds the problem (TST constraints through tst::build_tst_network). Fixed nodes are pinned
/// to their times; free primitive nodes start at or after t0. The nodes are indexed in
/// allocation_order(tst, coalitions_first) (coalition.h: the pre-order, or coalition nodes
/// first under concurrent nodes).
[[nodiscard]] Problem make_problem(const tst::Tst& tst, const std::vector<TeamMember>& team,
                                   const std::vector<OperatorSpec>& operators,
                                   const std::map<tst::NodeId, FixedNode>& fixed, std::int64_t t0,
                                   bool coalitions_first = false);

}  // namespace tstsim::delegation::detail
