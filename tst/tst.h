#pragma once
// Task Specification Tree: the mission specification (immutable description, apart from the
// execution record). Nodes are sequence (S), concurrent (C), primitive action (leaf with an
// action type) or goal (leaf still to be planned). Every node has the time parameters ts, te
// (ns since mission start), action parameters (places, areas, boxes, speed, ...) each given or
// open, node constraints over its own ts/te, and the tree has tree constraints between any
// nodes' time points. Implicit structural constraints (containment, sequence order) are added
// by build_tst_network (tst/tst_network.h).

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tstsim::tst {

/// Node index; stable for the lifetime of a Tst (removal leaves a hole), saved as "id".
using NodeId = int;
inline constexpr NodeId kNoNode = -1;
/// Largest node id accepted (keeps the id-indexed storage small).
inline constexpr NodeId kMaxNodeId = 1'000'000;

enum class NodeKind { kSequence, kConcurrent, kAction, kGoal };
/// "sequence", "concurrent", "action", "goal".
[[nodiscard]] std::string_view to_string(NodeKind kind);
/// Accepts the names above and the short forms "S", "C".
[[nodiscard]] std::optional<NodeKind> node_kind_from_string(std::string_view text);

/// A point in the world frame (m).
struct Point2 {
  double x = 0, y = 0;
  bool operator==(const Point2&) const = default;
};

/// A non-temporal node parameter: open (to be instantiated by the allocation) or given.
struct Param {
  enum class Kind { kOpen, kNumber, kText, kPoint, kPolygon, kRange };
  Kind kind = Kind::kOpen;
  double number = 0;            // kNumber (SI units: m, m/s, kg)
  std::string text;             // kText (place, box, carrier names)
  std::vector<double> point;    // kPoint: [x, y] or [x, y, z] (m)
  std::vector<Point2> polygon;  // kPolygon (m)
  double min = 0, max = 0;      // kRange, inclusive bounds

  [[nodiscard]] static Param open() { return {}; }
  [[nodiscard]] static Param of_number(double v);
  [[nodiscard]] static Param of_text(std::string v);
  [[nodiscard]] static Param of_point(std::vector<double> v);
  [[nodiscard]] static Param of_polygon(std::vector<Point2> v);
  [[nodiscard]] static Param of_range(double lo, double hi);
  [[nodiscard]] bool is_open() const { return kind == Kind::kOpen; }
  bool operator==(const Param&) const = default;
};

/// Bounds of a time parameter (ns since mission start); a given value has min == max.
struct TimeBounds {
  std::optional<std::int64_t> min, max;
  [[nodiscard]] bool is_open() const { return !min && !max; }
  bool operator==(const TimeBounds&) const = default;
};

enum class TimePoint { kStart, kEnd };

/// A time point of a node ("N2.ts"), or the origin (node == kNoNode).
struct TimeRef {
  NodeId node = kNoNode;
  TimePoint point = TimePoint::kStart;
  [[nodiscard]] static TimeRef origin() { return {}; }
  [[nodiscard]] static TimeRef ts(NodeId n) { return {n, TimePoint::kStart}; }
  [[nodiscard]] static TimeRef te(NodeId n) { return {n, TimePoint::kEnd}; }
  [[nodiscard]] bool is_origin() const { return node == kNoNode; }
  bool operator==(const TimeRef&) const = default;
};

enum class Relation { kLessEq, kGreaterEq, kEqual };

/// Temporal constraint `plus - minus REL bound_ns`. With minus at the origin it bounds one
/// time point ("ts >= 10s"); with bound 0 and <= it is a precedence ("N2.te <= N4.ts").
struct TemporalConstraint {
  TimeRef plus;
  TimeRef minus;
  Relation rel = Relation::kLessEq;
  std::int64_t bound_ns = 0;

  /// a <= b (a precedes or equals b): a - b <= 0.
  [[nodiscard]] static TemporalConstraint precedence(TimeRef a, TimeRef b);
  /// a == b.
  [[nodiscard]] static TemporalConstraint same_time(TimeRef a, TimeRef b);
  /// b - a <= gap_ns (b happens at most gap after a).
  [[nodiscard]] static TemporalConstraint max_gap(TimeRef a, TimeRef b, std::int64_t gap_ns);
  bool operator==(const TemporalConstraint&) const = default;
};
/// Canonical form of the same constraint: the origin never on the `plus` side (origin - b <= c
/// becomes b >= -c), and a pure order between two points written a <= b (not b >= a).
[[nodiscard]] TemporalConstraint normalized(TemporalConstraint c);

/// A coalition requirement of an action node (docs/tst-format.md, "Coalition nodes"): the node
/// is done jointly by a set of platforms (its members), each holding the node's own capabilities
/// (explicit `capabilities`, else the action type's), together holding every capability in
/// `covers`. The set is a minimal cover (no member can be dropped with `covers` still held) and
/// its size is within [min_size, max_size]. All members share the node's one ts and one te.
struct Coalition {
  /// Capabilities the members together hold (non-empty, no duplicates).
  std::vector<std::string> covers;
  /// Fewest members (>= 1).
  int min_size = 1;
  /// Most members; 0: no maximum.
  int max_size = 0;
  bool operator==(const Coalition&) const = default;
};

/// One node of the tree.
struct Node {
  NodeId id = kNoNode;
  std::string name;  // unique, [A-Za-z_][A-Za-z0-9_]*, "N3" by default
  NodeKind kind = NodeKind::kAction;
  /// Action type of a primitive action ("fly-to", "scan-area", ...); goal type/description of
  /// a goal node; empty for composite nodes.
  std::string action;
  NodeId parent = kNoNode;
  std::vector<NodeId> children;  // in order (sequence order for kSequence)
  TimeBounds ts, te;
  std::map<std::string, Param> params;
  /// Explicit required capabilities; empty = derived from the action type.
  std::vector<std::string> capabilities;
  /// Node constraints; they may reference only this node's ts/te and the origin.
  std::vector<TemporalConstraint> constraints;
  /// Coalition requirement (action nodes only); absent: one platform does the node.
  std::optional<Coalition> coalition;

  [[nodiscard]] bool is_leaf() const { return children.empty(); }
  [[nodiscard]] bool is_composite() const {
    return kind == NodeKind::kSequence || kind == NodeKind::kConcurrent;
  }
  bool operator==(const Node&) const = default;
};

/// Capabilities required by an action type: fly-to -> {fly}, scan-area -> {fly, scan},
/// load-box -> {fly, carry-box}, fly-carrier -> {fly, fly-carrier}, unload-deliver ->
/// {fly, carry-box}, deliver-box -> {fly, carry-box}. Empty for unknown types.
[[nodiscard]] std::vector<std::string> default_capabilities(std::string_view action_type);
/// True for the action types above.
[[nodiscard]] bool is_known_action_type(std::string_view action_type);
/// A node name: letters, digits and '_', not empty, not starting with a digit.
[[nodiscard]] bool is_valid_node_name(std::string_view name);

/// Id of a tree constraint (stable; removal leaves a hole).
using TreeConstraintId = int;

/// The tree. Editing keeps the structure rules; violations throw tstsim::InputError with
/// where = "tst node NAME" (the JSON loader reports file + JSON pointer instead).
class Tst final {
 public:
  Tst() = default;
  Tst(const Tst&) = default;
  Tst& operator=(const Tst&) = default;
  Tst(Tst&&) noexcept = default;
  Tst& operator=(Tst&&) noexcept = default;

  /// Creates the root (the tree must not have one yet). Empty name -> "N<id>".
  NodeId add_root(NodeKind kind, std::string action = {}, std::string name = {});
  /// Adds a node under a composite `parent`, at `position` among its children (default: last).
  NodeId add_node(NodeId parent, NodeKind kind, std::string action = {}, std::string name = {},
                  std::optional<std::size_t> position = {});
  /// Shorthand for add_node(parent, NodeKind::kAction, action_type, name).
  NodeId add_action(NodeId parent, std::string action_type, std::string name = {});
  /// Adds a node with an explicit id (used by the loader); throws on a duplicate id.
  NodeId add_node_with_id(NodeId id, NodeId parent, NodeKind kind, std::string action,
                          std::string name);

  /// Removes a node and its whole subtree, and every tree constraint referring to any of them.
  void remove_subtree(NodeId n);
  /// Replaces the subtree rooted at `old_root` by a copy of `branch` (its root takes the same
  /// place among the parent's children; branch tree constraints come along, remapped). Branch
  /// node names are kept when free, else renamed "N<id>". Returns the new subtree root.
  NodeId replace_branch(NodeId old_root, const Tst& branch);

  [[nodiscard]] bool contains(NodeId n) const;
  [[nodiscard]] const Node& node(NodeId n) const;
  [[nodiscard]] Node& node(NodeId n);
  [[nodiscard]] std::optional<NodeId> find(std::string_view name) const;
  [[nodiscard]] NodeId root() const { return root_; }
  [[nodiscard]] bool empty() const { return root_ == kNoNode; }
  /// Number of (live) nodes.
  [[nodiscard]] std::size_t size() const { return count_; }
  /// Live node ids, ascending.
  [[nodiscard]] std::vector<NodeId> node_ids() const;
  /// Subtree of n in depth-first pre-order (n first).
  [[nodiscard]] std::vector<NodeId> subtree(NodeId n) const;
  /// All nodes in depth-first pre-order from the root (the allocation order).
  [[nodiscard]] std::vector<NodeId> preorder() const;
  /// True when a is a proper ancestor of b.
  [[nodiscard]] bool is_ancestor(NodeId a, NodeId b) const;
  /// No goal nodes left.
  [[nodiscard]] bool fully_expanded() const;
  /// Required capabilities of a node: its explicit list, else default_capabilities(action);
  /// empty for composite nodes.
  [[nodiscard]] std::vector<std::string> required_capabilities(NodeId n) const;

  void set_param(NodeId n, std::string name, Param value);
  void set_time_bounds(NodeId n, TimePoint point, TimeBounds bounds);
  void rename(NodeId n, std::string name);

  /// Node constraint over n's own ts/te (and the origin).
  void add_node_constraint(NodeId n, TemporalConstraint c);
  /// Removes node constraint number `index` of n.
  void remove_node_constraint(NodeId n, std::size_t index);
  /// Structural equality (same ids, names, kinds, parameters, constraints).
  bool operator==(const Tst& other) const;

  /// Tree constraint between any nodes' time points.
  TreeConstraintId add_tree_constraint(TemporalConstraint c);
  bool remove_tree_constraint(TreeConstraintId id);
  [[nodiscard]] const std::map<TreeConstraintId, TemporalConstraint>& tree_constraints() const {
    return tree_constraints_;
  }
  /// Mission deadline: root.te <= deadline_ns (a tree constraint; returns its id).
  TreeConstraintId add_deadline(std::int64_t deadline_ns);

  /// Parses "N2.te <= N4.ts", "N4.ts - N2.te <= 60s", "te - ts <= 30min", "ts >= 10s",
  /// "N1.ts == N2.ts" (unqualified ts/te refer to `context`). Throws InputError(where, ...)
  /// on syntax errors or unknown node names.
  [[nodiscard]] TemporalConstraint parse_constraint(std::string_view text, NodeId context,
                                                    const std::string& where) const;
  /// Canonical text of a constraint (parse_constraint(format_constraint(c)) == c). Refs to
  /// `context` are written unqualified.
  [[nodiscard]] std::string format_constraint(const TemporalConstraint& c,
                                              NodeId context = kNoNode) const;
  /// "N2.ts", "origin".
  [[nodiscard]] std::string format_ref(const TimeRef& r) const;

  /// Checks every structure rule (one root, composite nodes have children, action/goal nodes
  /// are leaves with a type, known action type or explicit capabilities, a coalition only on an
  /// action node with non-empty, distinct covers and 1 <= min <= max (or max 0), bounds
  /// ordered, no negative duration, no precedence cycle through the structure). Throws
  /// InputError.
  void validate() const;
  /// Locates an error for validate(): (node or kNoNode for a tree constraint, field name such
  /// as "kind", "children", "constraints", "ts", index within the field or -1) -> where.
  using Locator = std::function<std::string(NodeId node, std::string_view field, int index)>;
  void validate(const Locator& where) const;

 private:
  NodeId new_id();
  void check_name_free(const std::string& name, const std::string& where) const;

  std::vector<std::optional<Node>> nodes_;  // index = NodeId
  std::map<std::string, NodeId, std::less<>> by_name_;
  std::map<TreeConstraintId, TemporalConstraint> tree_constraints_;
  TreeConstraintId next_tree_constraint_ = 0;
  NodeId root_ = kNoNode;
  std::size_t count_ = 0;
};

}  // namespace tstsim::tst
