#include "delegation/bid_rules.h"

#include <algorithm>
#include <limits>
#include <map>

#include "common/error.h"
#include "delegation/platform_agent.h"
#include "delegation/runtime.h"

namespace tstsim::delegation {

std::string_view to_string(BidRule b) {
  switch (b) {
    case BidRule::kMarginal:
      return "marginal";
    case BidRule::kMakespan:
      return "makespan";
    case BidRule::kScarce:
      return "scarce";
    case BidRule::kNetwork:
      return "network";
    case BidRule::kTrial:
      return "trial";
    case BidRule::kOrdered:
      return "ordered";
  }
  return "?";
}

BidRule bid_rule_from_string(std::string_view text, const std::string& where) {
  if (text == "marginal") return BidRule::kMarginal;
  if (text == "makespan") return BidRule::kMakespan;
  if (text == "scarce") return BidRule::kScarce;
  if (text == "network") return BidRule::kNetwork;
  if (text == "trial") return BidRule::kTrial;
  if (text == "ordered") return BidRule::kOrdered;
  throw InputError(where, "unknown bid rule '" + std::string(text) +
                              "' (expected marginal, makespan, scarce, network, trial or ordered)");
}

tst::Tst most_constrained_first(const tst::Tst& tst) {
  tst::Tst out = tst;
  if (tst.empty()) return out;
  // constraints[n]: tree constraints with an end point in n's sub-TST. Each end point counts
  // the constraint for itself and its ancestors; `last` keeps a constraint with both end points
  // in one sub-TST from counting twice there.
  std::map<tst::NodeId, int> constraints;
  std::map<tst::NodeId, tst::TreeConstraintId> last;
  for (const auto& [id, c] : tst.tree_constraints())
    for (const tst::TimeRef& ref : {c.plus, c.minus})
      for (tst::NodeId n = ref.node; n != tst::kNoNode && tst.contains(n); n = tst.node(n).parent) {
        auto [it, fresh] = last.try_emplace(n, id);
        if (!fresh && it->second == id) break;  // counted here and above by the other end
        it->second = id;
        ++constraints[n];
      }
  const auto count = [&](tst::NodeId n) {
    const auto it = constraints.find(n);
    return it == constraints.end() ? 0 : it->second;
  };
  for (const tst::NodeId n : tst.preorder()) {
    tst::Node& node = out.node(n);
    if (node.kind != tst::NodeKind::kConcurrent) continue;
    std::stable_sort(node.children.begin(), node.children.end(),
                     [&](tst::NodeId a, tst::NodeId b) { return count(a) > count(b); });
  }
  return out;
}

namespace detail {

std::optional<std::int64_t> PlatformAgent::bid(int k) {
  // kNetwork, kTrial: the bidder answers its marginal cost (capable, a feasible position, the
  // tie break); the allocator then prices the bidders by trial insertions (network_bid.cpp).
  if (rt_.cfg.bid == BidRule::kMarginal || prices_candidates(rt_.cfg.bid)) return marginal_cost(k);
  const std::optional<std::int64_t> best = best_completion(k);
  if (!best) return std::nullopt;
  bool f = false;
  const std::int64_t now = completion_estimate(-1, 0, &f);
  std::int64_t out = *best + (*best - now) / 4;
  if (rt_.cfg.bid == BidRule::kScarce) out += future_share(k);
  return out;
}

std::int64_t PlatformAgent::future_share(int k) {
  // Primitive nodes after k in pre-order are auctioned later (the allocation goes in pre-order);
  // nodes pinned to a platform are not auctioned.
  const Problem& pb = rt_.pb;
  const vehicles::PlatformState& from = chain_end_state_ ? *chain_end_state_ : member_.start;
  std::int64_t share = 0;
  for (int j = k + 1; j < pb.n; ++j) {
    if (!pb.primitive[j] || pb.fixed_pid[j] >= 0 || !capable(j)) continue;
    int capable_count = 0;
    for (const auto& p : rt_.platforms)
      if (p->member_.available && p->capable(j)) ++capable_count;
    const vehicles::ActionEstimate e = rt_.cost.estimate(member_.model, from, pb.request[j]);
    if (!e.ok() || capable_count == 0) continue;
    share += e.duration_ns / capable_count;
  }
  return share;
}

}  // namespace detail
}  // namespace tstsim::delegation
