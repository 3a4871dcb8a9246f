#include "delegation/coalition.h"

#include <algorithm>
#include <tuple>

#include "common/error.h"

namespace tstsim::delegation {

std::uint64_t cover_skills(const tst::Coalition& coalition, const vehicles::PlatformModel& model) {
  TSTSIM_DEMAND(coalition.covers.size() <= 64);
  std::uint64_t mask = 0;
  for (std::size_t i = 0; i < coalition.covers.size(); ++i)
    if (model.has(coalition.covers[i])) mask |= std::uint64_t{1} << i;
  return mask;
}

std::vector<std::vector<int>> minimal_covers(const std::vector<CoalitionBid>& bids_in,
                                             int num_covers, int min_size, int max_size) {
  TSTSIM_DEMAND(num_covers >= 0 && num_covers <= 64);
  const std::uint64_t all =
      num_covers == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << num_covers) - 1;
  std::vector<CoalitionBid> bids = bids_in;
  std::sort(bids.begin(), bids.end(),
            [](const CoalitionBid& x, const CoalitionBid& y) { return x.pid < y.pid; });
  const int m = static_cast<int>(bids.size());
  // A minimal cover has at most one member per capability (each holds one the others lack).
  int largest = std::max(1, num_covers);
  if (max_size > 0) largest = std::min(largest, max_size);
  largest = std::min(largest, m);
  struct Found {
    std::int64_t worst, sum;
    std::vector<int> pids;
  };
  std::vector<Found> found;
  std::vector<int> pick;
  // Depth-first over index combinations in increasing order.
  auto visit = [&](auto&& self, int from) -> void {
    const int size = static_cast<int>(pick.size());
    if (size >= std::max(1, min_size)) {
      std::uint64_t held = 0;
      for (int i : pick) held |= bids[i].skills;
      if ((held & all) == all) {
        bool minimal = true;
        for (int drop = 0; drop < size && minimal; ++drop) {
          if (size == 1) break;  // a cover has a member
          std::uint64_t rest = 0;
          for (int j = 0; j < size; ++j)
            if (j != drop) rest |= bids[pick[j]].skills;
          if ((rest & all) == all) minimal = false;
        }
        if (minimal) {
          Found f{0, 0, {}};
          for (int i : pick) {
            f.worst = std::max(f.worst, bids[i].bid);
            f.sum += bids[i].bid;
            f.pids.push_back(bids[i].pid);
          }
          found.push_back(std::move(f));
        }
        return;  // a superset of a cover is not minimal
      }
    }
    if (size == largest) return;
    for (int i = from; i < m; ++i) {
      pick.push_back(i);
      self(self, i + 1);
      pick.pop_back();
    }
  };
  visit(visit, 0);
  std::stable_sort(found.begin(), found.end(), [](const Found& x, const Found& y) {
    return std::tie(x.worst, x.sum) < std::tie(y.worst, y.sum) ||
           (std::tie(x.worst, x.sum) == std::tie(y.worst, y.sum) &&
            (x.pids.size() < y.pids.size() || (x.pids.size() == y.pids.size() && x.pids < y.pids)));
  });
  std::vector<std::vector<int>> out;
  for (Found& f : found) out.push_back(std::move(f.pids));
  return out;
}

std::vector<tst::NodeId> allocation_order(const tst::Tst& tst, bool coalitions_first) {
  std::vector<tst::NodeId> order = tst.preorder();
  const bool coalitions =
      coalitions_first && std::any_of(order.begin(), order.end(), [&](tst::NodeId id) {
        return tst.node(id).coalition.has_value();
      });
  if (!coalitions) return order;
  // 0 for an ordinary child, minus the number of capabilities to cover for a coalition action.
  const auto rank = [&](tst::NodeId id) {
    const tst::Node& n = tst.node(id);
    return n.kind == tst::NodeKind::kAction && n.coalition
               ? -static_cast<int>(n.coalition->covers.size()) - 1
               : 0;
  };
  order.clear();
  auto visit = [&](auto&& self, tst::NodeId id) -> void {
    order.push_back(id);
    const tst::Node& n = tst.node(id);
    std::vector<tst::NodeId> children = n.children;
    if (n.kind == tst::NodeKind::kConcurrent)
      std::stable_sort(children.begin(), children.end(),
                       [&](tst::NodeId a, tst::NodeId b) { return rank(a) < rank(b); });
    for (tst::NodeId c : children) self(self, c);
  };
  visit(visit, tst.root());
  return order;
}

}  // namespace tstsim::delegation
