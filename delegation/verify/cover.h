#pragma once
// The coalition rules as the independent verifier and the brute force read them
// (docs/tst-format.md, "Coalition nodes"): a set of platforms covers a coalition node when each
// holds the node's own capabilities and together they hold every capability of `covers`; the
// cover is minimal when no member can be dropped with `covers` still held; its size is within
// [min_size, max_size]. Shares no code with delegation/.

#include <string>
#include <vector>

#include "tst/tst.h"
#include "vehicles/cost/platform_model.h"

namespace tstsim::verify {

/// The capabilities of `c.covers` none of `members` holds, in `covers` order.
[[nodiscard]] std::vector<std::string> uncovered(
    const tst::Coalition& c, const std::vector<const vehicles::PlatformModel*>& members);

/// A member that can be dropped with `covers` still held (index into `members`), or -1 when
/// the set is a minimal cover. Assumes the set covers.
[[nodiscard]] int droppable_member(const tst::Coalition& c,
                                   const std::vector<const vehicles::PlatformModel*>& members);

/// Whether `size` is within the coalition's size bounds.
[[nodiscard]] bool size_allowed(const tst::Coalition& c, std::size_t size);

/// Every minimal cover of `c` within its size bounds whose members are among `candidates`
/// (indices into `models`, ascending); each cover lists its indices ascending; covers in
/// lexicographic order.
[[nodiscard]] std::vector<std::vector<int>> minimal_covers(
    const tst::Coalition& c, const std::vector<const vehicles::PlatformModel*>& models,
    const std::vector<int>& candidates);

}  // namespace tstsim::verify
