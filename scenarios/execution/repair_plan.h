#pragma once
// What a repair decides, as pure functions of the mission's state (no physics, no network):
// which nodes cannot be done any more and why, which nodes stay fixed (done, running, or held by
// a platform out of radio contact), which are re-allocated, and what is left of the TST. The
// executor (repair.cpp) gathers the state, calls these, and runs the re-allocation on their
// answer; tests/scenarios/execution/repair_plan_test.cpp checks them on hand-built TSTs.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "delegation/allocator.h"
#include "tst/execution_record.h"
#include "tst/tst.h"
#include "vehicles/cost/platform_model.h"

namespace tstsim::scenarios {

/// Node statuses (a node missing is pending).
using NodeStatuses = std::map<tst::NodeId, tst::NodeStatus>;

/// The status of `n` in `s` (pending when absent).
[[nodiscard]] tst::NodeStatus status_of(const NodeStatuses& s, tst::NodeId n);

/// What a repair knows when it decides what is impossible.
struct RepairSituation {
  /// Boxes and carriers lost (with the platform that held them), each with why ("lost with P2").
  std::map<std::string, std::string> lost_boxes, lost_carriers;
  /// Primitive nodes whose platform (for a coalition node: a member, every member alive) is
  /// alive but out of radio contact: they stay with it.
  std::set<tst::NodeId> cut_off;
  /// The platforms in radio contact that may take nodes (borrowed, not owned).
  std::vector<const vehicles::PlatformModel*> contact;
  /// Some live platform is out of contact (only changes the reason's wording).
  bool some_out_of_contact = false;
};

/// The primitive nodes not done, not running and not aborted that cannot be done any more, with
/// the reason: a box or carrier they move is lost (fly-carrier only for a carrier); no platform
/// in contact has the capabilities (unless the node is cut off, then it stays with its
/// platform); or, in a sequence, the node comes after a child holding such a node or an aborted
/// one. Ordered by node id.
[[nodiscard]] std::map<tst::NodeId, std::string> impossible_nodes(const tst::Tst& tst,
                                                                  const NodeStatuses& status,
                                                                  const RepairSituation& s);

/// When a primitive node ran, since the execution start (ns).
struct ActualTimes {
  std::optional<std::int64_t> start_ns, end_ns;
};

/// What the re-allocation keeps and what it is asked.
struct RepairPins {
  /// Pinned nodes: succeeded ones (their platform and actual times), running ones (started at
  /// their actual start, ending no earlier than now or their predicted end), cut-off ones (their
  /// platform only, times free).
  std::map<tst::NodeId, delegation::FixedNode> fixed;
  /// To re-allocate, in pre-order.
  std::vector<tst::NodeId> todo;
  /// Aborted or impossible: removed from the TST, in pre-order.
  std::vector<tst::NodeId> dropped;
};

/// Coalition node -> its members in team order (the leader, its owner, first).
using NodeMembers = std::map<tst::NodeId, std::vector<std::string>>;

/// Sorts the primitive nodes of `tst` for a repair at `now_ns` (since the execution start).
/// `status` is after the impossible nodes were aborted; `owner` is each node's current platform,
/// `predicted_ns` the cost model's duration of each running node (a coalition node's: its
/// slowest member's). A done or running coalition node (in `members`) is pinned with all its
/// members; a cut-off one (in `cut_off`: a member out of radio contact) to all its members,
/// times free.
[[nodiscard]] RepairPins pin_nodes(const tst::Tst& tst, const NodeStatuses& status,
                                   const std::map<tst::NodeId, ActualTimes>& actual,
                                   const std::map<tst::NodeId, std::string>& owner,
                                   const std::map<tst::NodeId, std::int64_t>& predicted_ns,
                                   std::int64_t now_ns, const std::set<tst::NodeId>& cut_off,
                                   const std::map<tst::NodeId, std::string>& impossible,
                                   const NodeMembers& members = {});

/// What is left of `tst` for the re-allocation: without the `dropped` subtrees, and without the
/// composites that are left with no children (the root is kept).
[[nodiscard]] tst::Tst remaining_tst(const tst::Tst& tst, const std::vector<tst::NodeId>& dropped);

/// The pins of an in-place repair: `fixed`, plus every node of `todo` but `failed` whose owner
/// is in `contact` (platform kept, times free). A coalition node (in `members`) keeps its
/// members when every one of them is in contact, and is auctioned otherwise. Only the failed
/// node and the nodes of platforms lost or cut off are auctioned.
[[nodiscard]] std::map<tst::NodeId, delegation::FixedNode> in_place_pins(
    const std::map<tst::NodeId, delegation::FixedNode>& fixed, const std::vector<tst::NodeId>& todo,
    const std::map<tst::NodeId, std::string>& owner, const std::vector<std::string>& contact,
    tst::NodeId failed, const NodeMembers& members = {});

}  // namespace tstsim::scenarios
