#pragma once
// One platform's part of the distributed consistency check: a distributed Bellman-Ford over the
// platforms' constraint stores (lower-bound labels of the variables each platform owns, raised
// along `to - from <= w` and sent to the owner of `from`), with Dijkstra-Scholten termination
// detection (every check message is acknowledged; a platform acknowledges its parent once its
// own messages are all acknowledged). A label raised along more than `hop_bound` constraints
// means a negative cycle; so does an upper bound `to <= w` below a label, and so does a raise
// that comes back to an anchor (a variable of the initiator's new node) it was propagated out
// of, which proves a cycle within a lap (docs/delegation.md). A failure goes to the initiator
// directly. The class sends only through CheckPorts, so it runs the same inside a
// PlatformAgent and in a unit test. Internal to delegation/.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "delegation/constraint_store.h"
#include "delegation/payload.h"
#include "delegation/problem.h"
#include "delegation/protocol.h"

namespace tstsim::delegation::detail {

/// How a DistributedCheck reaches the world around it (its platform agent).
struct CheckPorts {
  /// Sends one check message to platform `to`; false when nothing was sent (unreachable).
  std::function<bool(int to, const wire::Msg& m)> send;
  /// The check awaits acknowledgements from `peer` (+1) or no longer (-1).
  std::function<void(int peer, int delta)> watch;
  /// The platforms known to be unreachable (the reason a part failed, told to the initiator).
  std::function<std::vector<std::int64_t>()> unreachable_platforms;
  /// Another platform reported `peer` unreachable.
  std::function<void(int peer)> peer_unreachable;
};

/// A platform's labels and its part of the current check (one check at a time; ids grow).
class DistributedCheck {
 public:
  /// `self`: this platform's id; `store` must outlive the check.
  DistributedCheck(int self, int hop_bound, ConstraintStore& store, CheckPorts ports);

  /// Starts check `id` here as its initiator: propagates what was touched (all labels from
  /// scratch when `reset`, and then every platform in `holders` restarts too) and sends the
  /// raised labels. `restore` (not with `reset`; 0: none) names the previous check whose
  /// constraints have all been removed since: every platform that took part in it first lowers
  /// the labels it raised back to their values at its start (every platform in `holders` is
  /// told). `anchors` (variables this platform owns, at most kMaxAnchors used; typically the
  /// new node's start and end) are watched for a raise that comes back to them: a proof of a
  /// negative cycle without waiting for the hop bound. The check has ended when done().
  void initiate(std::uint32_t id, bool reset, std::uint32_t restore,
                const std::vector<int>& holders, const std::vector<int>& anchors = {});
  /// How many anchors a check tags (the tag is 4 bits on the wire, LabelUpdate).
  static constexpr int kMaxAnchors = 4;
  /// Whether a check message `m` belongs to a newer check than the current one.
  [[nodiscard]] bool newer(const wire::Msg& m) const {
    return static_cast<std::uint32_t>(m.value) > cs_.id;
  }
  /// A kValues / kCheckReset message from platform `from`: stores the constraints it posts,
  /// raises labels, passes them on and acknowledges.
  void on_values(int from, const wire::Msg& m);
  /// A kCheckAck from `from`.
  void on_ack(int from, const wire::Msg& m);
  /// A kInconsistent report reached this platform (the initiator's check fails if it is
  /// this one's).
  void on_inconsistent(const wire::Msg& m);
  /// `peer` turned unreachable: a check that awaits it (or reports to it) fails here.
  void on_peer_lost(int peer);
  /// Stops watching the peers this check awaits acknowledgements from.
  void release_watches();

  /// Queues constraint `c` (`owner`: owner of c.from) to go to platform `pid`'s store with
  /// this platform's next check message to it.
  void post(int pid, const TConstraint& c, int owner) { posts_[pid].push_back({c, owner}); }
  /// Drops the posts waiting to go out that depend on `node`; returns the platforms some were
  /// dropped for (a flush sends all of a platform's posts at once: those never got any).
  std::set<int> drop_posts(int node);

  [[nodiscard]] std::int64_t label(int var) const { return vars_[var].lb; }
  /// Lowers a label back to 0 (a variable whose node was taken afresh).
  void clear_label(int var) { vars_[var].lb = 0; }
  /// Lowers every label back to 0 (0 is a valid lower bound of every variable).
  void clear_labels() {
    for (Var& x : vars_) x.lb = 0;
  }
  [[nodiscard]] bool done() const { return cs_.done; }
  [[nodiscard]] bool failed() const { return cs_.failed; }
  /// Checks this platform proved inconsistent by a raise coming back to an anchor.
  [[nodiscard]] std::uint64_t anchor_proofs() const { return anchor_proofs_; }
  /// Relaxations (label raises) this platform made, over every check.
  [[nodiscard]] std::uint64_t raises() const { return raises_; }

 private:
  struct CheckState {
    std::uint32_t id = 0;
    int initiator = -1;
    bool reset = false;
    std::uint32_t restore = 0;  // the check whose label changes were undone at the start
    bool engaged = false;
    int parent = -1;
    int deficit = 0;
    bool failed = false;
    bool done = false;
    bool is_initiator = false;
    std::map<int, int> pending;  // peer -> my messages of this check it has not acknowledged
  };

  void begin(std::uint32_t id, int initiator, bool reset, std::uint32_t restore);
  void reset_labels();
  void apply_touched();
  void push(int v);
  void relax_local(int v, std::int64_t cand, int hops, std::uint32_t tag);
  void propagate();
  void fail();
  void flush();
  void maybe_release();
  [[nodiscard]] int hops(int v) const { return vars_[v].hop_stamp == cs_.id ? vars_[v].hops : 0; }
  /// The anchors the chain behind v's label passed through (0: not raised in this check).
  [[nodiscard]] std::uint32_t tag(int v) const {
    return vars_[v].hop_stamp == cs_.id ? vars_[v].tag : 0;
  }
  /// v's own anchor bit in the current check (0: not an anchor).
  [[nodiscard]] std::uint32_t anchor_bit(int v) const {
    return vars_[v].anchor_stamp == cs_.id ? vars_[v].anchor_bit : 0;
  }

  int self_;
  int hop_bound_;
  ConstraintStore& store_;
  CheckPorts ports_;
  // One variable's state, in one place (a propagation reads and writes most of it together).
  struct Var {
    std::int64_t lb = 0;              // its lower-bound label
    int hops = 0;                     // valid where hop_stamp is the check's id
    std::uint32_t tag = 0;            // valid where hop_stamp is the check's id
    std::uint32_t hop_stamp = 0;      // the check that last raised the label
    std::uint32_t anchor_stamp = 0;   // the check whose anchor the variable is
    std::uint32_t journal_stamp = 0;  // the check whose journal holds its first raise
    std::uint8_t anchor_bit = 0;
    bool in_queue = false;
  };
  std::vector<Var> vars_;
  std::uint64_t anchor_proofs_ = 0;
  std::uint64_t raises_ = 0;
  // The labels' values before the current check raised them (one entry per variable, first
  // raise only; not kept for a check from scratch): what a later restore of it lowers them to.
  std::vector<std::pair<int, std::int64_t>> journal_;
  std::uint32_t journal_id_ = 0;  // the check journal_ belongs to (0: none)
  std::vector<int> queue_;
  struct Out {
    std::int64_t cand = 0;
    int hops = 0;
    std::uint32_t tag = 0;
  };
  std::map<int, std::map<int, Out>> out_;               // pid -> var -> best candidate
  std::map<int, std::vector<PostedConstraint>> posts_;  // pid -> waiting posts
  CheckState cs_;
};

}  // namespace tstsim::delegation::detail
