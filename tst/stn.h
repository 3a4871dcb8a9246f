#pragma once
// Simple Temporal Network over integer nanoseconds: variables are time points, a constraint
// (from, to, w) means `to - from <= w`. Variable 0 is the origin (mission time 0). Every
// constraint carries an Owner and a label so that all constraints of one platform, node or
// branch can be removed and re-added (backjumping's "disconnect a sub-network").
//
// Consistency <=> the distance graph (edge from -> to with weight w) has no negative cycle.
// latest(x) = dist(origin -> x), earliest(x) = -dist(x -> origin).

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace tstsim::tst {

using VarId = std::int32_t;
using ConstraintId = std::int32_t;

/// The origin variable: mission start, time 0.
inline constexpr VarId kOrigin = 0;
/// "No bound": latest() of an unbounded variable is +kUnbounded, earliest() -kUnbounded.
inline constexpr std::int64_t kUnbounded = std::numeric_limits<std::int64_t>::max();
/// Largest |weight| accepted by add_constraint (about 11.6 days in ns); keeps path sums exact.
inline constexpr std::int64_t kMaxWeight = 1'000'000'000'000'000;

/// Who put a constraint into the network.
struct Owner {
  enum class Kind { kTst, kPlatform, kOperator };
  Kind kind = Kind::kTst;
  /// Platform name (kPlatform) or operator name (kOperator); empty for kTst.
  std::string name;
  /// TST node the constraint belongs to, or -1.
  int node = -1;

  /// The TST's own constraints (structure, node and tree constraints), optionally of one node.
  [[nodiscard]] static Owner tst(int node_id = -1) { return {Kind::kTst, {}, node_id}; }
  /// Constraints platform `platform` instantiated for node `node_id` (its action model,
  /// timeline order, travel).
  [[nodiscard]] static Owner platform(std::string platform, int node_id = -1) {
    return {Kind::kPlatform, std::move(platform), node_id};
  }
  /// Constraints added by an operator (e.g. a mission deadline).
  [[nodiscard]] static Owner op(std::string op_name = "operator", int node_id = -1) {
    return {Kind::kOperator, std::move(op_name), node_id};
  }
  bool operator==(const Owner&) const = default;
  /// "tst", "tst N3" style text needs node names; this gives "tst", "tst node 3",
  /// "platform P1 node 3", "operator OP1".
  [[nodiscard]] std::string to_string() const;
};

/// One difference constraint `to - from <= weight` (ns).
struct Constraint {
  VarId from = kOrigin;
  VarId to = kOrigin;
  std::int64_t weight = 0;
  Owner owner;
  std::string label;
};

/// Result of a consistency check.
struct StnResult {
  bool consistent = true;
  /// Per variable (index = VarId), only when consistent: earliest and latest times (ns) of the
  /// earliest/latest solution, -kUnbounded / +kUnbounded when unbounded. earliest[0] ==
  /// latest[0] == 0.
  std::vector<std::int64_t> earliest, latest;
  /// When inconsistent: constraints forming a negative cycle, in cycle order
  /// (c[i].to == c[i+1].from, last.to == first.from).
  std::vector<ConstraintId> witness;
};

/// Result of an incremental add-and-check.
struct AddResult {
  bool consistent = true;
  /// Ids given to the added constraints. When inconsistent they were rolled back (inactive) but
  /// their records stay readable through constraint(id), so the witness can name them.
  std::vector<ConstraintId> ids;
  /// When inconsistent: a negative cycle (may include the rejected constraints).
  std::vector<ConstraintId> witness;
};

/// Input of the batch add_and_check.
struct ConstraintSpec {
  VarId from = kOrigin;
  VarId to = kOrigin;
  std::int64_t weight = 0;
  Owner owner;
  std::string label;
};

/// A Simple Temporal Network with full and incremental consistency checking.
/// Copyable (the allocator may snapshot it). Not thread-safe.
class Stn final {
 public:
  /// Creates the network with the origin variable (VarId 0, named "origin").
  Stn();

  /// Adds a time-point variable; returns its id (consecutive from 1).
  VarId add_variable(std::string name);
  [[nodiscard]] std::size_t num_variables() const { return names_.size(); }
  [[nodiscard]] const std::string& variable_name(VarId v) const;

  /// Adds `to - from <= weight` without checking (|weight| <= kMaxWeight). O(1).
  ConstraintId add_constraint(VarId from, VarId to, std::int64_t weight, Owner owner = Owner::tst(),
                              std::string label = {});
  /// Adds `lo <= to - from <= hi` as up to two constraints (a bound equal to +-kUnbounded is
  /// skipped); returns the ids added.
  std::vector<ConstraintId> add_interval(VarId from, VarId to, std::int64_t lo, std::int64_t hi,
                                         const Owner& owner = Owner::tst(),
                                         const std::string& label = {});

  /// Deactivates one constraint; false if it was not active. Never breaks a known solution.
  bool remove_constraint(ConstraintId id);
  /// Deactivates every active constraint for which pred is true; returns how many.
  std::size_t remove_if(const std::function<bool(const Constraint&)>& pred);
  /// Deactivates every active constraint with exactly this owner; returns how many.
  std::size_t remove_owner(const Owner& owner);

  /// The record of any constraint ever added (also removed or rejected ones).
  [[nodiscard]] const Constraint& constraint(ConstraintId id) const;
  [[nodiscard]] bool is_active(ConstraintId id) const;
  /// Number of active constraints.
  [[nodiscard]] std::size_t num_constraints() const { return num_active_; }
  /// Number of ids issued so far (active or not); ids are 0..constraint_capacity()-1.
  [[nodiscard]] std::size_t constraint_capacity() const { return constraints_.size(); }
  /// Ids of the active constraints, ascending.
  [[nodiscard]] std::vector<ConstraintId> active_constraints() const;

  /// Full check from scratch (queue-based Bellman-Ford with a virtual source and amortized
  /// parent-graph cycle detection, then two Dijkstra passes on reduced costs for
  /// earliest/latest). O(n m) worst case, near-linear on typical networks. Does not use or
  /// change the incremental state.
  [[nodiscard]] StnResult check() const;

  /// Incremental: adds `to - from <= weight` if the network stays consistent, else rolls it
  /// back and returns the witness. Costs a Dijkstra over only the variables whose solution
  /// moves (Ramalingam/Cesta-Oddi style); a full check runs first only if the state is
  /// unknown (after plain add_constraint or removals from an inconsistent network). If the
  /// network is already inconsistent, nothing is added and that cycle is the witness.
  AddResult add_and_check(VarId from, VarId to, std::int64_t weight, Owner owner = Owner::tst(),
                          std::string label = {});
  /// Batch version: all or nothing (on inconsistency every constraint of the batch is rolled
  /// back).
  AddResult add_and_check(const std::vector<ConstraintSpec>& batch);

  /// Consistency of the current network, using the incremental state (a full check only when
  /// the state is unknown).
  [[nodiscard]] bool is_consistent();
  /// Like check() but reuses the incremental state: a full check only when it is unknown,
  /// else just the two Dijkstra passes for earliest/latest.
  [[nodiscard]] StnResult solve();

  /// Human-readable witness, one constraint per line: "N2.te - N2.ts <= 30min  [platform P1
  /// node 2: scan duration]" followed by the total weight of the cycle.
  [[nodiscard]] std::string describe_witness(const std::vector<ConstraintId>& witness) const;
  /// One constraint as text: "N4.ts - N2.te <= -90s  [owner: label]".
  [[nodiscard]] std::string describe_constraint(ConstraintId id) const;

 private:
  struct Edge {
    VarId other;
    ConstraintId id;
    std::int64_t weight;  // copy of the constraint's weight, for cache-friendly scans
  };
  void link(ConstraintId id);
  void unlink(ConstraintId id);
  bool compute_potential(std::vector<std::int64_t>& pot, std::vector<ConstraintId>* witness) const;
  bool ensure_potential(std::vector<ConstraintId>* witness);
  bool incremental_insert(ConstraintId id, std::vector<ConstraintId>* witness);
  void fill_bounds(const std::vector<std::int64_t>& potential, StnResult& out) const;

  std::vector<std::string> names_;
  std::vector<Constraint> constraints_;
  std::vector<char> active_;
  std::vector<std::vector<Edge>> out_, in_;
  std::size_t num_active_ = 0;
  // Incremental state: a feasible solution (potential) of the active constraints, when known.
  std::vector<std::int64_t> potential_;
  bool potential_valid_ = true;
  // A negative cycle found while the potential was unknown; valid until one of it is removed.
  std::vector<ConstraintId> known_witness_;
  // Scratch buffers of the incremental search (kept to avoid reallocation).
  std::vector<std::int64_t> scratch_dist_;
  std::vector<ConstraintId> scratch_parent_;
  std::vector<std::uint32_t> scratch_mark_;
  std::uint32_t scratch_stamp_ = 0;
  std::vector<std::pair<std::int64_t, VarId>> scratch_heap_;
  std::vector<VarId> scratch_settled_;
};

}  // namespace tstsim::tst
