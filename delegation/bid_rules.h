#pragma once
// Which bid a platform sends in a node auction (docs/delegation.md, "Bids"):
//  - kMarginal (the paper's rule; `tstsim table1` and the case-study scenarios pin it): the
//    increase of the bidder's own completion estimate when the node is inserted at its best
//    timeline position;
//  - kMakespan: the bidder's completion estimate after the insertion (absolute, so an idle
//    platform no longer bids its whole route against a busy one's small increment), plus a
//    quarter of the marginal increase to break near ties toward the platform that spends less;
//  - kScarce: kMakespan plus the bidder's expected share of the primitive nodes still to be
//    auctioned (later in pre-order) that it is capable of, each node's duration on the bidder
//    divided by the number of available team platforms capable of it: a platform holding a
//    capability few others have bids high for work others could do;
//  - kNetwork: the mission makespan after a trial insertion of the node at the bidder's first
//    consistent timeline position, propagated through the whole constraint network by a
//    distributed consistency check that is then rolled back (network_bid.cpp): a synchronized
//    partner delayed on another platform is seen. The trial's messages (cfp, check, schedule
//    requests, retractions) count in the protocol's totals; ties break on the marginal bid;
//  - kTrial: kNetwork, and the contractor orders its timeline positions by trial insertions too
//    (trial_positions.cpp): each position is inserted, checked over the whole network, priced by
//    the mission makespan (then by the contractor's own completion label, which includes the
//    waits for other platforms) and undone; the positions are then tried in that order. On a
//    node with one capable platform (every MRTA node) this is the only thing that differs;
//  - kOrdered (the default, AllocationConfig::bid): kTrial, and the nodes are auctioned most
//    constrained first: the children of every concurrent node (whose order means nothing) in
//    decreasing number of the TST's tree constraints that reach into their sub-TSTs, ties in
//    the TST's order (most_constrained_first). A synchronized multi-skill task and the ends of
//    precedence pairs are placed before the tasks that can fit around them. Sequence children keep
//    their order; a TST without tree constraints is searched in its own pre-order.

#include <string>
#include <string_view>

#include "tst/tst.h"

namespace tstsim::delegation {

/// The node auction's bid rule (AllocationConfig::bid).
enum class BidRule { kMarginal, kMakespan, kScarce, kNetwork, kTrial, kOrdered };

/// The allocator prices the capable bidders by trial insertions (kNetwork, kTrial, kOrdered).
[[nodiscard]] constexpr bool prices_candidates(BidRule b) {
  return b == BidRule::kNetwork || b == BidRule::kTrial || b == BidRule::kOrdered;
}
/// The contractor orders its timeline positions by trial insertions (kTrial, kOrdered).
[[nodiscard]] constexpr bool prices_positions(BidRule b) {
  return b == BidRule::kTrial || b == BidRule::kOrdered;
}
/// The search auctions the nodes in most_constrained_first's pre-order (kOrdered).
[[nodiscard]] constexpr bool orders_nodes(BidRule b) { return b == BidRule::kOrdered; }

/// "marginal" | "makespan" | "scarce" | "network" | "trial" | "ordered".
[[nodiscard]] std::string_view to_string(BidRule b);
/// "marginal" | "makespan" | "scarce" | "network" | "trial" | "ordered"; throws
/// InputError(where, ...) otherwise.
[[nodiscard]] BidRule bid_rule_from_string(std::string_view text, const std::string& where);

/// A copy of `tst` whose concurrent nodes list their children in decreasing number of tree
/// constraints with an end point in the child's sub-TST (each constraint counted once per
/// child), ties in `tst`'s order; everything else (ids, names, sequence order, constraints) is
/// `tst`'s. Its pre-order is kOrdered's auction order. A concurrent node's children run in any
/// order, so the copy has the same allocations as `tst`.
[[nodiscard]] tst::Tst most_constrained_first(const tst::Tst& tst);

}  // namespace tstsim::delegation
