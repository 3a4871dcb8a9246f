// Timeline positions ranked by trial insertions (BidRule::kTrial, docs/delegation.md "Bids").
// The completion estimate that orders a contractor's positions by default reads the
// contractor's own timeline and labels only: it does not see that the inserted node has to
// wait for a predecessor on another platform, nor that it delays a successor or a synchronized
// partner there. A trial does: the node is inserted at the position, the distributed check
// propagates its constraints through the whole network, every holder's labels give the mission
// makespan (as the network bid reads it), and the insertion is undone. The positions are then
// tried in the order of those prices; every position stays in the list, so the search, its
// completeness and the exhaustive strategy's optimum are unchanged.
//
// Nothing is checked twice: at the real cfp, the best position's trial is kept as the real
// insertion when it was the last one priced; and a ranking made while the platform was priced
// as a candidate (network bid) is reused by the real cfp of the same node on the same network.
#include <algorithm>
#include <limits>
#include <optional>
#include <tuple>

#include "common/error.h"
#include "delegation/platform_agent.h"
#include "delegation/runtime.h"

namespace tstsim::delegation::detail {

bool PlatformAgent::improving() const { return rt_.cfg.improve.active() && rt_.improve.started; }

bool PlatformAgent::backjumping() const {
  return rt_.cfg.backtracking == Backtracking::kBackjump && !improving();
}

PlatformAgent::RankingKey PlatformAgent::ranking_key(int k) const {
  RankingKey key;
  key.node = k;
  key.round = tok_.round;
  key.owner = tok_.owner;
  key.disc = tok_.disc;
  key.timeline = tl_;
  key.extras = extra_.size();
  key.deadline = deadline_;
  return key;
}

std::vector<int> PlatformAgent::priced_positions(int k, const std::vector<int>& estimate_order,
                                                 bool* kept) {
  std::optional<PricedRanking> cached = std::move(priced_ranking_);
  priced_ranking_.reset();
  if (cached && cached->key == ranking_key(k) && cached->order.size() == estimate_order.size())
    return cached->order;
  const RankedPositions r = rank_positions_by_trial(k, estimate_order, kept != nullptr);
  if (kept) *kept = r.kept;
  return r.order;
}

PlatformAgent::RankedPositions PlatformAgent::rank_positions_by_trial(
    int k, const std::vector<int>& estimate_order, bool keep) {
  RankedPositions out;
  if (estimate_order.size() < 2) {  // nothing to rank against: no trial, no messages
    out.order = estimate_order;
    return out;
  }
  // The completion estimates before any trial (a trial's check raises this platform's labels,
  // and the undo leaves them raised). An estimate is a lower bound on this platform's completion
  // after the insertion (the labels are lower bounds, the steps the cost model's), hence on the
  // mission makespan: a position whose estimate reaches the best makespan found cannot beat it
  // and is not priced (branch and bound over the positions, in estimate order).
  // completion_estimates is completion_estimate(k, pos) of every position in one linear pass.
  const std::vector<std::optional<std::int64_t>> by_pos = completion_estimates(k);
  std::vector<std::optional<std::int64_t>> estimate;
  estimate.reserve(estimate_order.size());
  for (const int pos : estimate_order) {
    TSTSIM_DEMAND(pos >= 0 && static_cast<std::size_t>(pos) < by_pos.size());
    estimate.push_back(by_pos[static_cast<std::size_t>(pos)]);
  }
  // (makespan, own completion label, place in estimate_order) of each consistent position.
  std::vector<std::tuple<std::int64_t, std::int64_t, std::size_t>> priced;
  std::vector<int> rest;  // inconsistent or not priced, in estimate order
  std::optional<std::int64_t> best;
  // The position whose insertion is still in place (with `keep`: the last one priced, not yet
  // undone, so that it can be kept when it ranks first).
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::size_t inserted = kNone;
  const auto undo_pending = [&] {
    if (inserted != kNone) undo_insert(k);
    inserted = kNone;
  };
  for (std::size_t i = 0; i < estimate_order.size(); ++i) {
    const int pos = estimate_order[i];
    const bool cannot_win = best && (!estimate[i] || *estimate[i] >= *best);
    if (cannot_win || lost() || tok_.limit) {
      rest.push_back(pos);
      continue;
    }
    undo_pending();
    if (!try_insert(k, pos)) {
      rest.push_back(pos);
      continue;
    }
    const std::int64_t own = check_.label(rt_.pb.var_done(pid_));
    const std::optional<std::int64_t> makespan = mission_makespan();
    if (keep && makespan) {
      inserted = i;
    } else {
      undo_insert(k);
    }
    if (!makespan) {
      rest.push_back(pos);
      continue;
    }
    priced.push_back({*makespan, own, i});
    best = best ? std::min(*best, *makespan) : *makespan;
  }
  std::sort(priced.begin(), priced.end());
  for (const auto& [makespan, own, i] : priced) out.order.push_back(estimate_order[i]);
  out.order.insert(out.order.end(), rest.begin(), rest.end());
  if (!priced.empty()) out.best_makespan = std::get<0>(priced.front());
  // The last trial is the best position: keep it (the real cfp's first insertion, done).
  out.kept = inserted != kNone && !lost() && std::get<2>(priced.front()) == inserted;
  if (!out.kept) undo_pending();
  return out;
}

}  // namespace tstsim::delegation::detail
