#pragma once
// The constraint network a TST defines: for each node the time points ts, te (STN variables)
// and the TST's own constraints, each tagged Owner::tst(node):
//  - ts >= 0 for every node (mission start = origin);
//  - te - ts >= 0 for every node;
//  - containment: parent.ts <= child.ts, child.te <= parent.te;
//  - sequence order: child[k].te <= child[k+1].ts;
//  - time bounds (ts/te min/max), node constraints, tree constraints.
// Platforms then add their own constraints (Owner::platform) on the same variables.

#include <optional>
#include <string>
#include <vector>

#include "tst/stn.h"
#include "tst/tst.h"

namespace tstsim::tst {

/// STN variables of one node.
struct NodeVars {
  VarId ts = -1;
  VarId te = -1;
};

/// Where a generated constraint came from (to locate errors and explain witnesses).
struct ConstraintOrigin {
  enum class Kind { kStructure, kTimeBounds, kNodeConstraint, kTreeConstraint };
  Kind kind = Kind::kStructure;
  NodeId node = kNoNode;  // owning node (kStructure: the child / the later sibling)
  int index = -1;         // node constraint index or tree constraint id
};

/// Result of build_tst_network.
struct TstNetwork {
  /// Indexed by NodeId; {-1, -1} for ids without a live node.
  std::vector<NodeVars> vars;
  /// Constraint ids added to the Stn, in order, with their origin (parallel vectors).
  std::vector<ConstraintId> constraints;
  std::vector<ConstraintOrigin> origins;

  [[nodiscard]] VarId var(const TimeRef& r) const {
    return r.is_origin() ? kOrigin
                         : (r.point == TimePoint::kStart ? vars.at(r.node).ts : vars.at(r.node).te);
  }
  [[nodiscard]] const NodeVars& of(NodeId n) const { return vars.at(n); }
  /// Origin of a constraint id added by the build, or nullptr. O(log n).
  [[nodiscard]] const ConstraintOrigin* origin_of(ConstraintId id) const;
};

struct NetworkOptions {
  /// Include ts/te bounds, node constraints and tree constraints with their bounds.
  bool include_bounds = true;
  /// Minimum duration te - ts of every action/goal leaf (ns); 0 = none.
  std::int64_t min_leaf_duration_ns = 0;
};

/// Adds variables "NAME.ts", "NAME.te" for every node and the TST's constraints to `stn`.
TstNetwork build_tst_network(const Tst& tst, Stn& stn, const NetworkOptions& options = {});

/// Removes every TST-owned constraint touching a variable of `nodes` (e.g. the subtree a
/// repair replaces, taken before Tst::replace_branch); returns how many.
std::size_t remove_branch_constraints(const TstNetwork& net, const std::vector<NodeId>& nodes,
                                      Stn& stn);

/// Adds only the constraints of the subtree rooted at `branch` (variables must exist in
/// `net`; new nodes of the subtree get new variables), e.g. after repair replaced a branch.
/// Includes containment in the parent, sequence order with both neighbours, and every tree
/// constraint with an end inside the subtree.
void add_branch_constraints(const Tst& tst, NodeId branch, Stn& stn, TstNetwork& net);

/// A cycle of precedence through the structure: the ordering relations alone (tree
/// constraints that force an order, containment, sequence order, every leaf taking time)
/// are contradictory. `constraints` are the TST constraints on the cycle.
struct PrecedenceCycle {
  std::vector<ConstraintOrigin> constraints;
  std::string text;  // readable description of the cycle
};
/// Finds a precedence cycle, if any. A precedence cycle is an input error; a mere temporal
/// inconsistency (windows too tight) is a normal outcome.
[[nodiscard]] std::optional<PrecedenceCycle> find_precedence_cycle(const Tst& tst);

/// Summary of the TST's own network: counts and consistency.
struct TstSummary {
  std::size_t nodes = 0;
  std::size_t constraints = 0;  // STN constraints generated
  bool consistent = true;
  bool fully_expanded = true;
  std::string witness;  // describe_witness text when inconsistent
};
[[nodiscard]] TstSummary summarize(const Tst& tst);

}  // namespace tstsim::tst
