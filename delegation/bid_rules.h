#pragma once
// Which bid a platform sends in a node auction (docs/delegation.md, "Bids"):
//  - kMarginal (the paper's rule, the default): the increase of the bidder's own completion
//    estimate when the node is inserted at its best timeline position;
//  - kMakespan: the bidder's completion estimate after the insertion (absolute, so an idle
//    platform no longer bids its whole route against a busy one's small increment), plus a
//    quarter of the marginal increase to break near ties toward the platform that spends less;
//  - kScarce: kMakespan plus the bidder's expected share of the primitive nodes still to be
//    auctioned (later in pre-order) that it is capable of, each node's duration on the bidder
//    divided by the number of available team platforms capable of it: a platform holding a
//    capability few others have bids high for work others could do.

#include <string>
#include <string_view>

namespace tstsim::delegation {

/// The node auction's bid rule (AllocationConfig::bid).
enum class BidRule { kMarginal, kMakespan, kScarce };

/// "marginal" | "makespan" | "scarce".
[[nodiscard]] std::string_view to_string(BidRule b);
/// "marginal" | "makespan" | "scarce"; throws InputError(where, ...) otherwise.
[[nodiscard]] BidRule bid_rule_from_string(std::string_view text, const std::string& where);

}  // namespace tstsim::delegation
