#pragma once
// Coalition nodes (docs/delegation.md "Coalition nodes"): the covering sets a coalition node's
// allocator tries, in the order it tries them, and an agent's coalition state. The agents' part
// (bids, joins, the tuple enumeration, undo) is in coalition.cpp, as member functions of
// PlatformAgent.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "tst/tst.h"
#include "vehicles/cost/platform_model.h"

namespace tstsim::delegation {

/// One capable platform's answer to a coalition node's auction.
struct CoalitionBid {
  int pid = -1;              ///< platform id (fleet order)
  std::int64_t bid = 0;      ///< its marginal cost of joining (ns)
  std::uint64_t skills = 0;  ///< bit i: it holds covers[i]
};

namespace detail {

/// A coalition node's decision at its allocator: the covers in the order they are tried, the
/// current one, and how many of its members (in fleet order) hold the node now.
struct CoalitionDecision {
  std::vector<std::vector<int>> covers;
  std::size_t cover = 0;
  std::size_t joined = 0;
  std::vector<int> at;  ///< the joined members' positions (-1: not known)
  /// Per cover (in `covers` order; missing or empty: none): each member's position to try
  /// first, that of the tuple its pricing found best (PlatformAgent::price_covers).
  std::vector<std::vector<int>> prefer;
};

/// A platform agent's coalition state (one member of PlatformAgent): the decisions of the
/// coalition nodes it allocates, by pre-order index. A member's position iterator for a
/// coalition node it joined is the primitive one (PlatformAgent::prim_).
struct CoalitionAgentState {
  std::map<int, CoalitionDecision> decisions;
};

}  // namespace detail

/// Bit i set when `model` holds `coalition.covers[i]` (at most 64 covers).
[[nodiscard]] std::uint64_t cover_skills(const tst::Coalition& coalition,
                                         const vehicles::PlatformModel& model);

/// Every minimal cover among `bids`: a non-empty set of bidders that together hold every one
/// of `num_covers` capabilities, none of which can be dropped with them still held, of size
/// within [min_size, max_size] (max_size 0: no maximum). Each cover lists platform ids in fleet
/// order (its first is the leader). Order: smallest largest bid first (the makespan increase
/// the members' bids foresee), then smallest sum of bids, fewer members, then fleet order.
[[nodiscard]] std::vector<std::vector<int>> minimal_covers(const std::vector<CoalitionBid>& bids,
                                                           int num_covers, int min_size,
                                                           int max_size);

/// Which auction orders the ordered bid rule tries in a mission with coalition nodes
/// (AllocationConfig::coalition_order, docs/delegation.md "Coalition nodes first").
enum class CoalitionOrder {
  /// Both orders below, one search after the other, the better answer kept (the smaller
  /// makespan; the first on a tie, or when the first finds no allocation: then the second does
  /// not run).
  kPortfolio,
  kCoalitionsFirst,  ///< allocation_order(most_constrained_first(tst), true) alone
  kTreeOrder,        ///< most_constrained_first(tst)'s pre-order alone
};

/// The order in which the search allocates the nodes of `tst` (the problem's indices): the
/// pre-order, except with `coalitions_first` in a mission with coalition nodes, where the
/// children of every concurrent node are taken with its coalition actions first, those with
/// more `covers` capabilities first, then the others, each group in the TST's order (stable).
/// A concurrent node leaves its children's order free, so this changes which node is auctioned
/// when, not what an allocation is (the search still enumerates every alternative): the most
/// constrained nodes, several platforms at once, are priced while the timelines are still
/// open, and the single-skill nodes fill in around them. The allocator asks for it with the
/// auction strategy under a bid rule that prices by trials (network, trial, ordered: priced
/// covers; under ordered the TST given is most_constrained_first's, bid_rules.h, whose order is
/// kept among equals); sequence nodes and missions without coalition nodes keep the paper's
/// pre-order.
[[nodiscard]] std::vector<tst::NodeId> allocation_order(const tst::Tst& tst, bool coalitions_first);

}  // namespace tstsim::delegation
