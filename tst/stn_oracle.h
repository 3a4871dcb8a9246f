#pragma once
// The reference STN checker every faster or distributed algorithm is tested against: plain
// Floyd-Warshall for consistency and earliest/latest, textbook Bellman-Ford (virtual source,
// n passes, walk back the predecessors) for the witness. O(n^3): for small test networks only.

#include "tst/stn.h"

namespace tstsim::tst {

/// Checks the active constraints of `stn` from scratch. Same semantics as Stn::check().
[[nodiscard]] StnResult oracle_check(const Stn& stn);

/// True when `witness` is a non-empty closed walk of active-or-recorded constraints of `stn`
/// (c[i].to == c[i+1].from, last.to == first.from) with negative total weight.
[[nodiscard]] bool is_negative_cycle(const Stn& stn, const std::vector<ConstraintId>& witness);

}  // namespace tstsim::tst
