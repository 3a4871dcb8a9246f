// Look-ahead bids for sub-TSTs (AllocationConfig::lookahead, docs/delegation.md "Look-ahead
// bids"), the paper's open extension: a platform bids for a whole sub-TST it can do alone (a
// carrier group: load, fly the carrier, deliver; a sequence of deliveries).
//
// At the first child of a qualifying composite T, the platform in charge of T (its allocator
// in the auction) asks every team platform for a whole-group price: the platform inserts every
// node of T's sub-TST into its timeline (each primitive at the first consistent position, in
// pre-order, each insertion checked by the distributed consistency check), reads the mission
// makespan from every holder's labels, and undoes it all, as the network bid's trial does for
// one node. It then allocates the sub-TST node by node as the search would (auction order, the
// first consistent candidate of each node) and reads the makespan after that. Node by node at
// most as long: that allocation is kept (it is the search's own, decisions and position
// iterators included). The group strictly shorter: the node-by-node allocation is removed, and
// every primitive of T gets the group's platform first among its candidates.
//
// The look-ahead only reorders candidates: every capable platform stays a candidate of every
// node, and every position stays an alternative, so the search space, its completeness and the
// exhaustive strategy's optimum are those of the search without it.
#include <algorithm>
#include <utility>

#include "common/error.h"
#include "delegation/platform_agent.h"
#include "delegation/runtime.h"

namespace tstsim::delegation::detail {

using wire::Msg;
using wire::Perf;
using namespace wire::qualifier;  // NOLINT(google-build-using-namespace): Msg::sub codes

namespace {

/// A sub-TST with more primitives than this is allocated node by node only (each group trial
/// costs one check per primitive on every capable platform).
constexpr int kLookaheadMaxPrimitives = 12;

}  // namespace

void PlatformAgent::apply_pick(int k, std::vector<int>& cands) const {
  const auto pick = picks_.find(k);
  if (pick == picks_.end()) return;
  const auto it = std::find(cands.begin(), cands.end(), pick->second.first);
  if (it != cands.end()) std::rotate(cands.begin(), it, it + 1);
}

bool PlatformAgent::lookahead(int T) {
  const Problem& pb = rt_.pb;
  // Picks of an enclosing group stay (its choice holds inside); this sub-TST's own are redone.
  for (int i = T + 1; i < pb.end[T]; ++i) {
    const auto pick = picks_.find(i);
    if (pick != picks_.end() && pick->second.second < T) return false;
  }
  for (int i = T + 1; i < pb.end[T]; ++i) picks_.erase(i);

  // Which sub-TSTs qualify: 2 to kLookaheadMaxPrimitives primitives, nothing allocated, pinned
  // or hinted (a replay after a reject follows its hints), under the auction's order.
  if (rt_.cfg.strategy == Strategy::kRandom || tok_.limit) return false;
  if (std::find(tok_.team.begin(), tok_.team.end(), pid_) == tok_.team.end()) return false;
  int primitives = 0;
  for (int i = T + 1; i < pb.end[T]; ++i) {
    if (tok_.owner[i] >= 0 || pb.fixed_pid[i] >= 0 || tok_.hint_pid[i] >= 0) return false;
    primitives += pb.primitive[i] ? 1 : 0;
  }
  if (primitives < 2 || primitives > kLookaheadMaxPrimitives) return false;

  // The whole-group bids, in team order (ties: the first).
  std::optional<std::int64_t> best;
  int best_pid = -1;
  for (const int p : std::vector<std::int16_t>(tok_.team)) {
    if (unreachable(p)) continue;
    const std::optional<std::int64_t> price = group_price(p, T);
    if (lost() || tok_.limit) return false;  // the caller stops, or the search ends as usual
    if (price && (!best || *price < *best)) {
      best = price;
      best_pid = p;
    }
  }
  if (!best) return false;  // nobody can take it all: node by node, as without look-ahead
  ++rt_.stats.lookahead_groups;

  const std::optional<std::int64_t> single = node_by_node_trial(T);
  if (lost()) return false;
  if (single && *single <= *best) return true;  // node by node: kept
  if (single) change(Perf::kRemove, allocated_in(T + 1, pb.end[T]));
  for (int i = T + 1; i < pb.end[T]; ++i)
    if (pb.primitive[i]) picks_[i] = {best_pid, T};
  ++rt_.stats.lookahead_taken;
  return false;
}

std::optional<std::int64_t> PlatformAgent::group_price(int c, int T) {
  if (c == pid_) return group_trial(T);
  return priced_cfp(c, kSubGroup, T);
}

std::optional<std::int64_t> PlatformAgent::group_trial(int T) {
  const Problem& pb = rt_.pb;
  std::vector<int> taken;  // pre-order
  bool ok = true;
  for (int i = T + 1; i < pb.end[T] && ok; ++i) {
    if (lost() || limit_reached()) {
      ok = false;
      break;
    }
    if (!pb.primitive[i]) {
      // Checked at once, as take_composite does: undoing a later insertion restores the labels
      // its own check began with (undo_insert), which must already hold these constraints.
      acquire(i);
      post_constraints(i);
      taken.push_back(i);
      ok = run_check();
      continue;
    }
    ok = false;
    if (!capable(i)) break;
    for (const int pos : order_positions(i)) {
      if (try_insert(i, pos)) {
        ok = true;
        break;
      }
      if (tok_.limit || lost()) break;
    }
    if (ok) taken.push_back(i);
  }
  std::optional<std::int64_t> price;
  if (ok) price = mission_makespan();
  for (auto it = taken.rbegin(); it != taken.rend(); ++it) {
    if (pb.primitive[*it])
      undo_insert(*it);
    else
      undo_composite(*it);
  }
  return price;
}

std::optional<std::int64_t> PlatformAgent::node_by_node_trial(int T) {
  const Problem& pb = rt_.pb;
  bool ok = true;
  for (int i = T + 1; i < pb.end[T] && ok; ++i) {
    if (lost()) return std::nullopt;  // the caller abandons the round
    if (!pb.primitive[i]) {
      // The auction's allocator keeps a composite (candidates(): itself first).
      ok = take_composite(i, false);
      continue;
    }
    std::vector<int> cands = candidates(i);  // may wait for bids
    Decision& d = decisions_[i];
    d = Decision{};
    d.cands = std::move(cands);
    d.team_seen = tok_.team.size();
    ok = try_candidates(i);
    if (!ok) decisions_.erase(i);
  }
  if (lost()) return std::nullopt;
  std::optional<std::int64_t> makespan;
  if (ok) makespan = mission_makespan();
  if (!makespan) change(Perf::kRemove, allocated_in(T + 1, pb.end[T]));
  return makespan;
}

}  // namespace tstsim::delegation::detail
