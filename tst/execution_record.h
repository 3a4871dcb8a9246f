#pragma once
// The execution record of a TST, kept apart from the specification: per node the allocated
// platform, the instantiated parameters and times, status, actual times, errors and repairs.
// After a mission it is the mission history.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "tst/tst.h"

namespace tstsim::tst {

enum class NodeStatus { kPending, kRunning, kSucceeded, kFailed, kAborted, kRepaired };
/// "pending", "running", "succeeded", "failed", "aborted", "repaired".
[[nodiscard]] std::string_view to_string(NodeStatus s);
[[nodiscard]] std::optional<NodeStatus> node_status_from_string(std::string_view text);

/// One entry of a node's history.
struct ExecutionEvent {
  enum class Kind { kAllocated, kStatus, kError, kRepair };
  Kind kind = Kind::kStatus;
  std::int64_t time_ns = 0;  // simulated time
  std::string text;
};

/// What happened to one node.
struct NodeExecution {
  std::string platform;  // empty = not allocated
  std::map<std::string, Param> instantiated;
  std::optional<std::int64_t> planned_ts_ns, planned_te_ns;
  std::optional<std::int64_t> actual_ts_ns, actual_te_ns;
  NodeStatus status = NodeStatus::kPending;
  std::vector<ExecutionEvent> history;
};

/// Per-node execution state, keyed by NodeId (nodes added by repairs are added on first use).
class ExecutionRecord final {
 public:
  ExecutionRecord() = default;
  /// One pending entry per node of `tst`.
  explicit ExecutionRecord(const Tst& tst);

  /// Entry of n (created pending if absent).
  NodeExecution& at(NodeId n);
  [[nodiscard]] const NodeExecution* find(NodeId n) const;
  [[nodiscard]] const std::map<NodeId, NodeExecution>& entries() const { return entries_; }

  void allocate(NodeId n, std::string platform, std::int64_t time_ns);
  void deallocate(NodeId n, std::int64_t time_ns);
  void set_planned(NodeId n, std::int64_t ts_ns, std::int64_t te_ns);
  void instantiate(NodeId n, std::string param, Param value);
  /// Running sets actual_ts; succeeded/failed/aborted set actual_te.
  void set_status(NodeId n, NodeStatus s, std::int64_t time_ns, std::string text = {});
  void note_error(NodeId n, std::int64_t time_ns, std::string text);
  void note_repair(NodeId n, std::int64_t time_ns, std::string text);

  /// {"nodes": [{"id", "name", "platform", "status", "planned_ts_ns", ..., "history": [...]}]}
  /// (names from `tst` when it has the node).
  [[nodiscard]] nlohmann::json to_json(const Tst& tst) const;

 private:
  std::map<NodeId, NodeExecution> entries_;
};

}  // namespace tstsim::tst
