#pragma once
// Wire format of the delegation protocol: every message an agent sends is one Msg, serialized to
// bytes (varints, zig-zag for signed values) so the network delays and counts its real size.
// Internal to delegation/ (the agents, allocator.cpp, tests).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace tstsim::delegation::wire {

/// Performatives (FIPA-style names in the trace).
enum class Perf : std::uint8_t {
  // auction (A)
  kCfpBid,     ///< "cfp" of a node auction: the node and the required capabilities
  kBid,        ///< "propose": the marginal cost
  kRefuseBid,  ///< "refuse": not capable or no feasible timeline position
  // delegation (D)
  kQueryIf,         ///< candidate discovery without auction (random strategy)
  kConfirm,         ///< capable
  kDisconfirm,      ///< not capable
  kCfp,             ///< TryAllocateTST: the sub-TST (and the token)
  kPropose,         ///< sub-TST allocated (or trial succeeded)
  kRefuse,          ///< no (more) allocation of the sub-TST
  kAcceptProposal,  ///< operator approves
  kRejectProposal,  ///< next alternative / resume after a backjump / operator rejects
  kActivation,      ///< failure point allocator: try the failure point now
  kAllocationSucceeded,
  kAllocationFailed,
  kBackjumpSearch,  ///< continue Search Upwards / Search Downwards at the receiver
  kRequestSchedule,
  kInformSchedule,
  kRequestBorrow,
  kAgreeBorrow,
  kRefuseBorrow,
  kInformJoin,
  kInformWithdraw,
  // constraint (C)
  kValues,            ///< distributed Bellman-Ford: lower bounds (and posted constraints)
  kCheckReset,        ///< start a check from scratch
  kCheckAck,          ///< Dijkstra-Scholten acknowledgement
  kInconsistent,      ///< negative cycle detected (to the initiator)
  kRetract,           ///< drop the constraints of a node
  kDisconnect,        ///< disconnect branches (backjumping)
  kReconnect,         ///< reconnect branches
  kRemove,            ///< remove allocations permanently
  kChangeAck,         ///< acknowledges retract / disconnect / reconnect / remove / constraints
  kInformConstraint,  ///< operator adds constraints (deadline, node constraints)
  /// Never sent: the reply an agent finds in place of one from a peer its transport gave up
  /// on (or that it learned is unreachable); `a` = that peer.
  kUnreachable,
  kCount
};

/// Qualifiers (Msg::sub): what a performative means in its context.
namespace qualifier {
inline constexpr std::uint8_t kSubFresh = 0;      ///< cfp: allocate; refuse: fresh dead end
inline constexpr std::uint8_t kSubTrial = 1;      ///< cfp: trial for an activation
inline constexpr std::uint8_t kSubComposite = 2;  ///< cfp: composite node (token transfer)
inline constexpr std::uint8_t kSubRetry = 3;      ///< reject-proposal: next alternative (rpc)
inline constexpr std::uint8_t kSubResume = 4;     ///< reject-proposal: resume at this decision
inline constexpr std::uint8_t kSubFinal = 5;      ///< propose/refuse to the operator; reject
inline constexpr std::uint8_t kSubUp = 6;         ///< propose of a completed composite sub-TST
inline constexpr std::uint8_t kSubSU = 7;         ///< backjump-search: Search Upwards
inline constexpr std::uint8_t kSubSD = 8;         ///< backjump-search: Search Downwards
inline constexpr std::uint8_t kSubRepair = 9;     ///< operator reject: repair in place
inline constexpr std::uint8_t kSubRepairAt = 10;  ///< reject-proposal: re-allocate this decision
inline constexpr std::uint8_t kSubAbandon = 11;   ///< refuse to the operator: round abandoned
inline constexpr std::uint8_t kSubPrice = 12;     ///< cfp: trial insertion priced (network bid)
inline constexpr std::uint8_t kSubGroup = 13;     ///< cfp: a whole sub-TST priced (look-ahead)
inline constexpr std::uint8_t kSubUndo = 14;      ///< reject-proposal: leave a coalition (rpc)
inline constexpr std::uint8_t kSubMember = 15;    ///< retract: one member's coalition links
inline constexpr std::uint8_t kSubFailedAck = 1;  ///< check-ack: the sender's part failed
inline constexpr std::uint8_t kSubReset = 1;      ///< values / check-reset: check from scratch
}  // namespace qualifier

/// Trace name of a performative ("cfp", "propose", ...).
[[nodiscard]] std::string_view perf_name(Perf p);
/// "auction", "delegation" or "constraint".
[[nodiscard]] std::string_view perf_category(Perf p);

/// The token of the (sequential) search: travels with every control message and reply.
struct Token {
  std::uint32_t next_check = 1;  ///< id of the next consistency check
  /// The mission operator's round (0, 1, ... each time it starts the search afresh). A search
  /// step of a round that was abandoned is stale: agents ignore it. Encoded only when not 0.
  std::uint32_t round = 0;
  bool dirty = false;  ///< labels may be stale: next check from scratch
  /// Not 0: the constraints check `restore` began with are again the network's, and its label
  /// changes are to be undone by the next check (unless dirty). Encoded only when not 0.
  std::uint32_t restore = 0;
  /// A dead end was met since the round began: some sub-trees were proven empty for the team of
  /// the time (an in-place repair after a team change would not revisit them).
  bool pruned = false;
  /// The search limit (AllocationConfig::max_checks) was reached in this round.
  bool limit = false;
  std::vector<std::int16_t> owner;  ///< per pre-order index: platform id, -1 unallocated
  std::vector<std::uint8_t> disc;   ///< per pre-order index: disconnected
  std::vector<std::int16_t> team;   ///< platform ids in the team, join order
  std::vector<std::int16_t> hint_pid, hint_pos;  ///< replay hints per index (-1: none)
  /// Platforms found unreachable (transport gave up) so far; sorted, no repeats. Encoded only
  /// when not empty, so a loss-free run's messages keep their size.
  std::vector<std::int16_t> unreachable;
};

/// One protocol message.
struct Msg {
  Perf perf = Perf::kCfp;
  std::uint8_t sub = 0;            ///< qualifier (kind of cfp / reject / search step)
  std::uint32_t conv = 0;          ///< conversation id (replies carry the request's)
  std::int32_t node = -1;          ///< pre-order index concerned (-1: none)
  std::int32_t a = 0, b = 0;       ///< small arguments (position, level, pid)
  std::int64_t value = 0;          ///< bid, check id, deadline
  std::vector<std::int64_t> ints;  ///< payload
  std::string blob;                ///< sub-TST text carried by a cfp
  bool has_token = false;
  Token token;
};

[[nodiscard]] std::vector<std::uint8_t> encode(const Msg& m);
/// Decodes what encode produced. Bytes that are not such a message throw InputError (where =
/// "protocol message, byte N"): decoding never reads past the end and never aborts.
[[nodiscard]] Msg decode(const std::vector<std::uint8_t>& bytes);

}  // namespace tstsim::delegation::wire
