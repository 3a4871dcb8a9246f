#pragma once
// Typed views and builders over the integer payload (wire::Msg::ints) of the protocol messages
// whose payload has a layout; the encoding itself is unchanged (same integers in the same
// order, so message sizes and the trace stay as they were). Internal to delegation/.

#include <cstdint>
#include <vector>

#include "delegation/problem.h"
#include "delegation/protocol.h"

namespace tstsim::delegation::detail {

/// A constraint posted to its store owner: 6 integers (from, to, w, n0, n1, from_owner).
struct PostedConstraint {
  TConstraint c;
  int from_owner = -1;  ///< platform owning c.from (-1: origin)
};

/// A label sent to the owner of its variable: 3 integers (var, lower bound ns, hop count and
/// anchor tag). The third integer packs them as hops * 16 + tag (tag < 16), so a label is at
/// most one byte longer than before tags existed.
struct LabelUpdate {
  int var = kOriginVar;
  std::int64_t lb = 0;
  int hops = 0;
  /// The initiator's anchors (bit i: anchor i, DistributedCheck::kMaxAnchors = 4 at most) that
  /// the chain of raises behind `lb` was propagated out of.
  std::uint32_t tag = 0;
};

/// Payload of values / check-reset: the posted constraints (count in Msg::b), then the labels.
struct CheckPayload {
  std::vector<PostedConstraint> posts;
  std::vector<LabelUpdate> labels;
};
void put_check_payload(wire::Msg& m, const CheckPayload& p);
[[nodiscard]] CheckPayload read_check_payload(const wire::Msg& m);

/// One node's times in a schedule (ns).
struct NodeTimes {
  int node = -1;
  std::int64_t ts = 0, te = 0;
};

/// Payload of inform-schedule (a platform's part of the schedule): (node, ts, te) per node it
/// holds, then its timeline (length in Msg::a); Msg::value = its completion (-1: no action).
struct ScheduleReport {
  std::vector<NodeTimes> times;
  std::vector<int> timeline;
  std::int64_t done = -1;
};
void put_schedule(wire::Msg& m, const ScheduleReport& s);
[[nodiscard]] ScheduleReport read_schedule(const wire::Msg& m);

/// Payload of the final propose to the operator: (owner, ts, te) per node in pre-order, then per
/// platform (pid, completion, timeline length, timeline...).
struct FinalSchedule {
  struct Line {
    int pid = -1;
    std::int64_t done = -1;
    std::vector<int> nodes;
  };
  std::vector<int> owner;
  std::vector<std::int64_t> ts, te;
  std::vector<Line> lines;
};
void put_final_schedule(wire::Msg& m, const FinalSchedule& f);
/// `n`: the number of nodes.
[[nodiscard]] FinalSchedule read_final_schedule(const wire::Msg& m, int n);

/// Payload of retract / disconnect / reconnect / remove: the nodes, then the platforms found
/// unreachable (count in Msg::b; only a remove that abandons a round has any).
struct NodeChange {
  std::vector<int> nodes;
  std::vector<int> unreachable;
};
void put_node_change(wire::Msg& m, const NodeChange& c);
[[nodiscard]] NodeChange read_node_change(const wire::Msg& m);

}  // namespace tstsim::delegation::detail
