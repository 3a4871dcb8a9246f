#include "delegation/verify/cover.h"

#include <cstdint>

#include "common/error.h"

namespace tstsim::verify {
namespace {

// Bit k set: the platform holds covers[k].
std::uint64_t mask_of(const tst::Coalition& c, const vehicles::PlatformModel& m) {
  std::uint64_t bits = 0;
  for (std::size_t k = 0; k < c.covers.size(); ++k)
    if (m.has(c.covers[k])) bits |= std::uint64_t{1} << k;
  return bits;
}

std::uint64_t all_of(const tst::Coalition& c) {
  TSTSIM_DEMAND(!c.covers.empty() && c.covers.size() < 64);
  return (std::uint64_t{1} << c.covers.size()) - 1;
}

}  // namespace

std::vector<std::string> uncovered(const tst::Coalition& c,
                                   const std::vector<const vehicles::PlatformModel*>& members) {
  std::vector<std::string> out;
  for (const std::string& cap : c.covers) {
    bool held = false;
    for (const auto* m : members) held = held || m->has(cap);
    if (!held) out.push_back(cap);
  }
  return out;
}

int droppable_member(const tst::Coalition& c,
                     const std::vector<const vehicles::PlatformModel*>& members) {
  const std::uint64_t all = all_of(c);
  for (std::size_t a = 0; a < members.size(); ++a) {
    std::uint64_t others = 0;
    for (std::size_t b = 0; b < members.size(); ++b)
      if (b != a) others |= mask_of(c, *members[b]);
    if (others == all) return static_cast<int>(a);
  }
  return -1;
}

bool size_allowed(const tst::Coalition& c, std::size_t size) {
  return size >= static_cast<std::size_t>(c.min_size) &&
         (c.max_size == 0 || size <= static_cast<std::size_t>(c.max_size));
}

std::vector<std::vector<int>> minimal_covers(
    const tst::Coalition& c, const std::vector<const vehicles::PlatformModel*>& models,
    const std::vector<int>& candidates) {
  const std::uint64_t all = all_of(c);
  std::vector<std::uint64_t> masks;
  for (int k : candidates) masks.push_back(mask_of(c, *models[static_cast<std::size_t>(k)]));
  std::vector<std::vector<int>> out;
  std::vector<std::size_t> chosen;
  // Subsets in lexicographic order; a member of a minimal cover holds some capability of
  // `covers` (else it could be dropped), and a minimal cover has at most |covers| members.
  auto dfs = [&](auto& self, std::size_t from) -> void {
    std::uint64_t held = 0;
    for (std::size_t i : chosen) held |= masks[i];
    if (held == all) {
      bool minimal = true;
      for (std::size_t a = 0; a < chosen.size() && minimal; ++a) {
        std::uint64_t others = 0;
        for (std::size_t b = 0; b < chosen.size(); ++b)
          if (b != a) others |= masks[chosen[b]];
        minimal = others != all;
      }
      if (minimal && size_allowed(c, chosen.size())) {
        std::vector<int> cover;
        for (std::size_t i : chosen) cover.push_back(candidates[i]);
        out.push_back(std::move(cover));
      }
      return;  // a superset of a cover is never minimal
    }
    if (chosen.size() == c.covers.size()) return;
    for (std::size_t i = from; i < masks.size(); ++i) {
      if ((masks[i] & ~held) == 0) continue;  // it would be droppable
      chosen.push_back(i);
      self(self, i + 1);
      chosen.pop_back();
    }
  };
  dfs(dfs, 0);
  return out;
}

}  // namespace tstsim::verify
