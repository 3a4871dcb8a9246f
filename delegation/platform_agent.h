#pragma once
// One platform's agent of the delegation protocol, in four roles whose member functions live in
// files of their own: the search (allocator_role.cpp, backjump.cpp), the contractor
// (contractor_role.cpp), the timeline (timeline.cpp) and the constraint store with its part of
// the distributed consistency check (distributed_check.cpp). Messages and requests are
// dispatched in platform_agent.cpp. Internal to delegation/.
//
// Each PlatformAgent owns: its timeline, its constraint store (the constraints whose target
// variable it owns, plus its timeline's constraints), the lower-bound labels of its variables,
// the search decisions of the nodes it allocates (it is in charge of their parent) and the
// position iterators of the primitive nodes it took. Agents never touch each other's members
// and share only the read-only Problem: everything else crosses the network as wire::Msg bytes.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "delegation/allocator.h"
#include "delegation/coalition.h"
#include "delegation/constraint_store.h"
#include "delegation/distributed_check.h"
#include "delegation/payload.h"
#include "delegation/problem.h"
#include "delegation/protocol.h"
#include "delegation/rpc_agent.h"
#include "des/random.h"
#include "vehicles/cost/cost_model.h"

namespace tstsim::delegation::detail {

/// One platform's agent.
class PlatformAgent final : public RpcAgent {
 public:
  PlatformAgent(Runtime& rt, int pid, const TeamMember& member);

  // Instrumentation for the check hook and the final report (never used by other agents).
  void collect_active(const wire::Token& view, std::vector<Stored>& out) const;
  [[nodiscard]] std::int64_t label(int var) const { return check_.label(var); }
  [[nodiscard]] const TeamMember& member() const { return member_; }
  /// Checks this platform's part proved inconsistent through an anchor.
  [[nodiscard]] std::uint64_t anchor_proofs() const { return check_.anchor_proofs(); }

 protected:
  void handle_request(int from, wire::Msg&& m) override;
  void handle_now(int from, wire::Msg&& m) override;
  [[nodiscard]] bool is_request(const wire::Msg& m) const override;
  void on_unreachable(int peer) override;

 private:
  struct Decision {
    std::vector<int> cands;
    std::size_t next = 0;
    int current = -1;
    std::size_t team_seen = 0;  ///< members of tok_.team the candidates were drawn from
  };
  struct PrimState {
    std::vector<int> positions;
    std::size_t next = 0;
  };
  struct ChainInfo {
    std::int64_t travel = 0, dur = 0;
    vehicles::PlatformState after;
  };
  /// What walk_chain gives rebuild_chain: the chain's edges, each connected entry's estimate,
  /// the end state (none for an empty timeline) and the home time.
  struct ChainWalk {
    std::vector<TConstraint> edges;
    std::vector<ChainInfo> info;
    std::optional<vehicles::PlatformState> end_state;
    std::int64_t home = 0;
  };
  struct PathStep {
    int var;
    std::int64_t w;  // lower bound from the previous step
  };
  /// The last insertion of a primitive node and its check (what undo_insert may undo).
  struct LastInsert {
    int node = -1;
    std::uint32_t check = 0;   ///< its check's id
    std::uint32_t base = 0;    ///< the check whose starting labels it started from
    bool from_scratch = true;  ///< that check started from scratch
    bool ok = false;           ///< that check was consistent
  };
  struct ChainPath {
    std::vector<PathStep> steps;
    std::vector<std::pair<int, std::int64_t>> max_edges;  // (index, max duration)
  };

  /// A control message carrying the search token.
  [[nodiscard]] wire::Msg with_token(wire::Perf perf, std::uint8_t sub, int node);
  /// Adopts the token of a message, keeping what this agent knows of unreachable platforms.
  void adopt(const wire::Token& t);
  /// Merges this agent's unreachable peers into the token and the token's into the agent's.
  void sync_unreachable();
  /// A reply carried no token (its sender is unreachable): the token here may be stale.
  void token_reply_lost();
  /// Takes the token back from the reply to a call: adopts it, or (no token: the peer is
  /// unreachable) marks the token here as possibly stale.
  void take_token_back(const wire::Msg& reply);
  /// Whether a platform taking part in this round (team member or node holder) is
  /// unreachable: the round cannot go on.
  [[nodiscard]] bool lost();
  /// When lost(): abandons the round (abandon(), unless it is stale) and returns true.
  bool stop_if_lost();
  /// The token's round was abandoned (by someone else): this search step must stop.
  [[nodiscard]] bool stale() const;
  /// Releases every node on every reachable platform, telling them who is unreachable, and
  /// hands the token back to the mission operator, which starts a new round without them.
  void abandon();

  // --- search (allocator role)
  void forward(int k);
  bool advance(int next, int T, int* out);
  std::vector<int> candidates(int k);
  std::vector<int> candidates(int k, const std::vector<std::int16_t>& among);
  void extend_candidates(int k);
  /// Sends `perf` about node k (with its sub-TST) to every reachable team member but this one
  /// (nobody when !ask), noting them in `asked`, and waits for their replies (in that order).
  std::vector<wire::Msg> ask_team(wire::Perf perf, int k, const std::vector<std::int16_t>& team,
                                  bool ask, std::vector<int>& asked);
  bool try_candidates(int k);
  bool cfp_primitive(int c, int k, bool trial);
  /// Next alternative of decision k; when none is left: a dead end (Search Upwards) if `leaf`
  /// (nothing below k was explored), else a chronological step back. `failed`: the failure
  /// point of the dead end that led here (reported when the search ends without allocation).
  void retry(int k, bool leaf, int failed);
  /// The operator's reject-after-adding-constraints (kSubRepair): re-allocates in place from the
  /// last decision (allocator_role.cpp). Not execution's repair (scenarios/, ExecutionOptions).
  void on_repair_request(const wire::Msg& m);
  void backtrack_from(int k, int failed);
  void dead_end(int k);
  /// Search Upwards from the failure point F: with the branches of M before b disconnected,
  /// asks for an activation of F; on success Search Downwards at M, otherwise one level up (at
  /// M's allocator), until the root proves that F fits nowhere.
  void search_upwards(int F, int M, int b);
  /// Search Downwards at M: reconnects M's branches before b one by one (last first) until F's
  /// activation fails, and follows the branch that made it fail (the culprit) downwards.
  void search_downwards(int F, int M, int b);
  /// Search Downwards inside the composite T this platform holds (see search_downwards).
  void search_downwards_into(int F, int T);
  bool activation(int F);
  bool activation_trial(int F);
  void resolve_culprit(int c, int F, int level);
  void resolve_to(int j, int failed);
  /// No allocation exists: `failed` could not be allocated, proven at the level of `level`.
  void global_failure(int failed, int level);
  void finish();
  [[nodiscard]] int allocator_of(int k) const;
  std::vector<int> allocated_in(int lo, int hi) const;
  /// Disconnect / reconnect / remove (or retract) nodes here, and tell every team member.
  void change(wire::Perf perf, const std::vector<int>& nodes);
  /// The local effect of a change message.
  void apply_change(wire::Perf perf, const std::vector<int>& nodes);

  // --- contractor role
  bool contract_primitive(int k, bool trial, PrimState& s);
  /// The search limit (max_checks) is reached: the token says so from now on.
  bool limit_reached();
  bool take_composite(int k, bool trial);
  void undo_composite(int k);
  bool try_insert(int k, int pos);
  void acquire(int k);
  void undo_insert(int k);
  /// The connected timeline positions of primitive node k in the order they are tried: by the
  /// completion estimate (random: append first), with kTrial and `priced` by trial insertions
  /// (rank_positions_by_trial); a replay hint's position first. With `kept` (kTrial, the real
  /// cfp): *kept is set when the first position's trial insertion was kept (k is inserted
  /// there and checked consistent, as try_insert leaves it).
  std::vector<int> order_positions(int k, bool priced = true, bool* kept = nullptr);
  void post_constraints(int k);
  void post_constraint(int k, const TConstraint& c);
  /// An operator constraint added during an in-place repair: stored here if this platform is
  /// its store owner; recorded as posted (for the retract) if it owns the later node.
  void adopt_posted(const TConstraint& c);
  /// (Re)stores te(root) <= deadline when this platform owns the root.
  void store_root_deadline();
  /// Drops the posts waiting to go out that depend on `node`.
  void drop_pending(int node);
  void retract(int k);
  [[nodiscard]] bool capable(int k) const;

  // --- timeline
  /// Inserts k before the pos-th connected (not disconnected) entry of the timeline; at the end
  /// when there are no more than pos of them.
  void insert_at_position(int k, int pos);
  /// Replaces the timeline's chain constraints in the store by those of the timeline as it is
  /// (and chain_info_, chain_end_state_, chain_home_); `path`: its path. False (no chain) when
  /// an estimate fails.
  bool rebuild_chain(ChainPath* path);
  /// The path rebuild_chain would give, touching neither the store nor the chain state.
  bool chain_path(ChainPath* path);
  /// The walk both run: estimates (the unchanged prefix of est_prefix_ reused), the path and,
  /// with `walk`, the chain's edges, entries, end state and home time.
  bool walk_chain(ChainPath* path, ChainWalk* walk);
  [[nodiscard]] static bool loosened(const ChainPath& before, const ChainPath& after);
  /// Whether the timeline `after` (k inserted) closes a positive cycle that needs no check:
  /// some entry after k must precede k by the TST's own constraints among allocated,
  /// connected nodes (a path of lower bounds >= 0 into ts(k)), while the new chain puts that
  /// entry after ts(k) by a positive sum of lower bounds. Every solution would satisfy both,
  /// so the check would find the network inconsistent (docs/delegation.md, consistency check).
  [[nodiscard]] bool refused_by_precedence(int k, const ChainPath& after);
  /// What try_insert(k, pos)'s walk of the new timeline would end in, decided without it.
  enum class QuickTrial {
    kUnknown,    ///< cannot tell here (or the position passes): walk it
    kWalkFails,  ///< an estimate of the new timeline fails
    kRefused,    ///< refused_by_precedence
  };
  /// Decides a trial from the timeline's estimates in place (est_prefix_, as the walk of
  /// `before` left them, which succeeded) and two new ones, k's and its successor's: with an
  /// energy-blind cost model whose successor ends in the state it ended in before, every later
  /// estimate is the old one but for energy, which the path does not read.
  QuickTrial quick_trial(int k, int pos, const ChainPath& before);
  [[nodiscard]] std::int64_t completion_estimate(int k, int pos, bool* feasible);
  /// completion_estimate(k, pos) for every connected position pos (0..entries), nullopt where
  /// infeasible; in time linear in the timeline (k >= 0).
  [[nodiscard]] std::vector<std::optional<std::int64_t>> completion_estimates(int k);
  /// The smallest completion estimate with primitive node k inserted at a connected timeline
  /// position; nullopt when no position is feasible.
  [[nodiscard]] std::optional<std::int64_t> best_completion(int k);
  /// The node auction's bid for primitive node k: the increase of the completion estimate at the
  /// best connected timeline position; nullopt when no position is feasible.
  [[nodiscard]] std::optional<std::int64_t> marginal_cost(int k);
  /// The bid for primitive node k under AllocationConfig::bid (bid_rules.cpp); nullopt when no
  /// position is feasible.
  [[nodiscard]] std::optional<std::int64_t> bid(int k);
  /// kScarce: this platform's expected share of the primitive nodes after k (bid_rules.h).
  [[nodiscard]] std::int64_t future_share(int k);

  // --- network bid (network_bid.cpp)
  /// kNetwork, allocator side: reorders the capable bidders (bid, team position) of primitive
  /// node k by the mission makespan after each one's trial insertion (bids without a
  /// consistent trial last, ties on the bid); every bidder stays a candidate. A single bidder
  /// is not priced.
  void rank_by_network(int k, const std::vector<std::int16_t>& team,
                       std::vector<std::pair<std::int64_t, int>>& bids);
  /// The trial price of candidate c (this platform or a cfp with kSubPrice to c).
  [[nodiscard]] std::optional<std::int64_t> network_price(int c, int k);
  /// A priced trial on another platform c: a cfp with `qualifier` (kSubPrice, kSubGroup) for
  /// node k and the search token; c's propose carries the price, a refuse gives nullopt.
  [[nodiscard]] std::optional<std::int64_t> priced_cfp(int c, std::uint8_t qualifier, int k);
  /// Contractor side: inserts k at its positions in order, and at the first consistent one
  /// reads the mission makespan from every holder's labels, then undoes the insertion.
  [[nodiscard]] std::optional<std::int64_t> trial_makespan(int k);
  /// An improve budget's branch and bound is under way (the first proposal has reached the
  /// operator): kTrial prices positions and candidates only before it.
  [[nodiscard]] bool improving() const;
  /// Dead ends are resolved by backjumping (Search Upwards / Downwards): the configured mode,
  /// except in an improve budget's branch and bound, which backtracks chronologically (cheaper
  /// per dead end under a tight makespan bound; docs/delegation.md "Improve").
  [[nodiscard]] bool backjumping() const;
  /// Positions of primitive node k ranked by trial insertions (BidRule::kTrial).
  struct RankedPositions {
    std::vector<int> order;                     ///< every position of `estimate_order`, best first
    std::optional<std::int64_t> best_makespan;  ///< the first position's price; none: no trial
    /// With `keep`: the first position's trial was the last one priced and is kept (k stays
    /// inserted there, its check consistent), so the real cfp does not insert and check it again.
    bool kept = false;
  };
  /// A ranking made by a priced trial (a network bid's cfp with kSubPrice), for the real cfp of
  /// the same node on the same network (the allocator's other pricing trials in between are all
  /// undone): reused instead of pricing every position again (trial_positions.cpp).
  struct RankingKey {
    int node = -1;
    std::uint32_t round = 0;
    std::vector<std::int16_t> owner;
    std::vector<std::uint8_t> disc;
    std::vector<int> timeline;
    std::size_t extras = 0;
    std::optional<std::int64_t> deadline;
    bool operator==(const RankingKey&) const = default;
  };
  struct PricedRanking {
    RankingKey key;          ///< node and network it was priced on
    std::vector<int> order;  ///< the ranked positions
  };
  /// kTrial, the real cfp's positions of k: the ranking of the priced trial just made on this
  /// network if there is one (consumed), else rank_positions_by_trial with `keep` when `kept`.
  [[nodiscard]] std::vector<int> priced_positions(int k, const std::vector<int>& estimate_order,
                                                  bool* kept);
  /// The node and network key of a ranking of node k made now.
  [[nodiscard]] RankingKey ranking_key(int k) const;
  /// kTrial, contractor side (trial_positions.cpp): inserts k at each position of
  /// `estimate_order`, checks, reads the mission makespan and undoes the insertion; the
  /// consistent positions come first by (makespan, this platform's completion label, place in
  /// `estimate_order`), then the inconsistent ones and those not priced (a search limit or a
  /// lost round stops the pricing) in `estimate_order`. A single position is not priced.
  /// With `keep`: when the best position is the last one priced, its insertion is kept
  /// (RankedPositions::kept).
  [[nodiscard]] RankedPositions rank_positions_by_trial(int k,
                                                        const std::vector<int>& estimate_order,
                                                        bool keep = false);
  /// After a consistent check: the latest of every holder's completion and the root's end.
  [[nodiscard]] std::optional<std::int64_t> mission_makespan();
  [[nodiscard]] std::vector<int> connected_timeline() const;

  // --- look-ahead bids for sub-TSTs (lookahead.cpp)
  /// At the first child of composite T (this platform in charge): when T's sub-TST qualifies,
  /// prices the whole group on every capable platform, allocates it node by node as a trial,
  /// and keeps the better. Returns true when the node-by-node allocation won and is kept (the
  /// sub-TST is allocated); false to go on into T's children, with the group's platform first
  /// in every primitive's candidates when the group won.
  [[nodiscard]] bool lookahead(int T);
  /// Contractor side: inserts every node of T's sub-TST (T excluded) into this platform's
  /// timeline, the primitives at their first consistent positions in pre-order, reads the
  /// mission makespan and undoes it all; nullopt when some node does not fit.
  [[nodiscard]] std::optional<std::int64_t> group_trial(int T);
  /// The whole-group price of candidate c (this platform or a cfp with kSubGroup to c).
  [[nodiscard]] std::optional<std::int64_t> group_price(int c, int T);
  /// Allocates T's sub-TST as the forward search does (auction order, first consistent
  /// candidate, no backtracking) and returns the mission makespan; on a node with no candidate
  /// left, releases what it allocated and returns nullopt.
  [[nodiscard]] std::optional<std::int64_t> node_by_node_trial(int T);
  /// Moves the platform of a won group bid to the front of primitive k's candidates.
  void apply_pick(int k, std::vector<int>& cands) const;

  // --- coalition nodes (coalition.cpp)
  /// The variables of timeline entry i here: the node's ts/te, or this member's copies of a
  /// coalition node's.
  [[nodiscard]] int tl_ts(int i) const;
  [[nodiscard]] int tl_te(int i) const;
  /// Bit i set when this platform holds covers[i] of coalition node k.
  [[nodiscard]] std::int64_t coalition_skills(int k) const;
  /// Allocator side: asks the team for bids on coalition node k (the bid and the covers each
  /// holds) and returns the minimal covers in the order they are tried.
  std::vector<std::vector<int>> coalition_covers(int k);
  /// Allocator side: the first consistent (cover, member positions) tuple of coalition node k
  /// from its state in coalition_.decisions (`step`: after the current tuple); false when none is
  /// left.
  bool coalition_fill(int k, bool step);
  /// Whether the covers of a coalition node are priced by trials (price_covers) here.
  [[nodiscard]] bool prices_covers() const;
  /// Allocator side: reorders `covers` of coalition node k by the mission makespan after each
  /// cover's first consistent tuple, joined, checked and undone (a cover as a whole: the node
  /// starts when its last member can be there). Returns true when the best cover's trial was
  /// the last one and is kept (its members hold k at that tuple).
  bool price_covers(int k, std::vector<std::vector<int>>& covers,
                    std::vector<std::vector<int>>& prefer);
  /// Forward search at coalition node k: the auction (`priced`: covers priced by trials when
  /// prices_covers()), then its first consistent tuple.
  bool coalition_forward(int k, bool priced = true);
  /// An activation's trial of coalition node k: some tuple fits; everything is undone.
  bool coalition_trial(int k);
  /// Member c joins coalition node k (`next`: moves to its next position); a local call when
  /// c is this platform.
  /// `prefer`: the position to try first when joining (-1: none); *pos: the position taken.
  bool member_call(int c, int k, bool next, int prefer = -1, int* pos = nullptr);
  /// Member c leaves coalition node k (an activation's trial is over).
  void member_undo_call(int c, int k);
  /// Member side: tries this platform's positions for coalition node k from `s`.
  /// `prefer`: a position tried first when the iterator starts (-1: none).
  bool contract_member(int k, PrimState& s, int prefer = -1);
  /// Member side: inserts coalition node k at connected position pos (the first member also
  /// takes the node and posts its TST constraints), links its copies and checks.
  bool try_join(int k, int pos);
  /// Member side: leaves coalition node k (its links, its timeline entry; the leader its node).
  void undo_member(int k);
  /// Kills the stored links of `member`'s copies of coalition node k.
  void kill_member_links(int k, int member);

  // --- constraint store and distributed check (the check itself: DistributedCheck)
  [[nodiscard]] int owner_of_var(int v) const;
  /// Compacts the store and renumbers the ids kept here.
  void compact();
  /// Runs a consistency check as its initiator (the token's next check id); waits for its end.
  /// `anchors`: variables of the node just taken (mine), where a negative cycle through the
  /// new constraints is proven within a lap (DistributedCheck::initiate).
  bool run_check(const std::vector<int>& anchors = {});
  /// The start and end variables of node k: the anchors of the check after k is taken.
  [[nodiscard]] std::vector<int> anchors_of(int k) const;
  void on_check_message(int from, const wire::Msg& m);
  /// How this platform's DistributedCheck sends, watches peers and learns who is unreachable.
  [[nodiscard]] CheckPorts check_ports();
  /// This platform's part of the schedule (the nodes it holds, its timeline, its completion).
  [[nodiscard]] ScheduleReport schedule_report() const;
  void set_extra(const std::vector<std::int64_t>& ints, std::optional<std::int64_t> deadline);

  int pid_;
  TeamMember member_;
  // member_'s estimates of the problem's requests by node index (the cost model's
  // for_platform: a table model resolves places and durations once).
  std::unique_ptr<vehicles::PlatformCosts> costs_;
  des::RandomStream rng_;
  wire::Token tok_;
  std::vector<char> disc_;  // my view of disconnected nodes
  // Store, labels and this platform's part of the checks.
  ConstraintStore store_;
  DistributedCheck check_;
  std::map<int, std::set<int>> posted_to_;  // node -> remote platforms holding its constraints
  std::vector<TConstraint> extra_;          // operator constraints
  std::vector<std::vector<int>> extra_of_;
  int deadline_sid_ = -1;       // done(me) <= deadline
  int root_deadline_sid_ = -1;  // te(root) <= deadline (when I own the root)
  std::optional<std::int64_t> deadline_;
  // Timeline.
  std::vector<int> tl_;                // node indices in execution order (connected or not)
  std::vector<ChainInfo> chain_info_;  // per connected entry
  // rebuild_chain's estimates by connected entry (node, estimate), valid for their prefix.
  std::vector<std::pair<int, vehicles::ActionEstimate>> est_prefix_;
  LastInsert last_insert_;
  // refused_by_precedence: the TST constraints by their `from` variable (built on first use)
  // and the predecessor marks of the variable search (stamped per search).
  std::vector<std::vector<int>> tcs_from_;
  std::vector<std::uint32_t> pred_stamp_;
  std::uint32_t pred_epoch_ = 0;
  std::optional<vehicles::PlatformState> chain_end_state_;
  std::int64_t chain_home_ = 0;
  // Search.
  std::map<int, Decision> decisions_;
  std::map<int, PrimState> prim_;
  CoalitionAgentState coalition_;  // coalition.h: the coalition decisions I allocate
  std::uint32_t alive_from_ = 0;   // rounds below this one were abandoned
  // Look-ahead: primitive -> (platform of the won group bid, the group's composite).
  std::map<int, std::pair<int, int>> picks_;
  // kTrial: the last priced trial's ranking (network bid), for the real cfp that may follow.
  std::optional<PricedRanking> priced_ranking_;
};

}  // namespace tstsim::delegation::detail
