// The network bid (BidRule::kNetwork, docs/delegation.md "Bids"): the allocator prices each
// capable bidder of a primitive node by a trial insertion at the bidder, checked by the
// distributed consistency check over the whole constraint network and then rolled back, and
// tries the bidders in order of the mission makespan the trial produced. The price sees what a
// bidder's own timeline cannot: a synchronized partner on another platform (x.ts == y.ts)
// delayed by the insertion, and everything after it.
//
// The trial is the one an activation uses (try_insert, then undo_insert): its check, the
// schedule requests that read the holders' labels and the retraction all go over the network
// and count in the protocol's message totals; the undo marks the labels stale, so the next
// check runs from scratch. Pricing only reorders the candidates: every bidder stays one, so the
// search (and its completeness) is the auction's.
#include <algorithm>
#include <limits>
#include <set>
#include <tuple>
#include <utility>

#include "common/error.h"
#include "delegation/platform_agent.h"
#include "delegation/runtime.h"

namespace tstsim::delegation::detail {

using wire::Msg;
using wire::Perf;
using namespace wire::qualifier;  // NOLINT(google-build-using-namespace): Msg::sub codes

void PlatformAgent::rank_by_network(int k, const std::vector<std::int16_t>& team,
                                    std::vector<std::pair<std::int64_t, int>>& bids) {
  constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  // (network makespan, bid, team position), in the auction's bid order first.
  std::vector<std::tuple<std::int64_t, std::int64_t, int>> ranked;
  // A single bidder has nothing to be ranked against: no trial (no messages) for it.
  // With kTrial and an improve budget, only the first allocation prices (as its positions).
  const bool trials = bids.size() > 1 && !(prices_positions(rt_.cfg.bid) && improving());
  for (const auto& [bid, t] : bids) {
    const int c = team[t];
    std::optional<std::int64_t> price;
    if (trials && !lost() && !tok_.limit) price = network_price(c, k);
    ranked.push_back({price.value_or(kNone), bid, t});
    if (rt_.cfg.on_bid) {
      BidObservation o;
      o.node = rt_.pb.order[k];
      o.platform = rt_.pb.platform_name[c];
      o.bid_ns = bid;
      o.network_makespan_ns = price;
      rt_.cfg.on_bid(o);
    }
  }
  std::sort(ranked.begin(), ranked.end());
  bids.clear();
  for (const auto& [price, bid, t] : ranked) bids.push_back({bid, t});
}

std::optional<std::int64_t> PlatformAgent::network_price(int c, int k) {
  if (c == pid_) return trial_makespan(k);
  return priced_cfp(c, kSubPrice, k);
}

std::optional<std::int64_t> PlatformAgent::priced_cfp(int c, std::uint8_t qualifier, int k) {
  Msg q = with_token(Perf::kCfp, qualifier, k);
  q.blob = rt_.pb.blob[k];
  Msg r = call(c, std::move(q));
  take_token_back(r);
  if (r.perf != Perf::kPropose) return std::nullopt;
  return r.value;
}

std::optional<std::int64_t> PlatformAgent::trial_makespan(int k) {
  if (!capable(k)) return std::nullopt;
  if (prices_positions(rt_.cfg.bid)) {
    // kTrial: the price of the best position by trial (the one the real cfp tries first).
    RankingKey key = ranking_key(k);
    const RankedPositions r = rank_positions_by_trial(k, order_positions(k, false));
    // Kept for the real cfp of k on this network, should this platform win it.
    priced_ranking_ = PricedRanking{std::move(key), r.order};
    if (r.best_makespan || r.order.size() != 1) return r.best_makespan;
  }
  // The positions in the order the real cfp tries them: the price is that of the insertion the
  // allocation would make first.
  for (const int pos : order_positions(k)) {
    if (lost()) return std::nullopt;
    if (!try_insert(k, pos)) {
      if (tok_.limit) return std::nullopt;  // the search limit: no price, the search stops
      continue;
    }
    const std::optional<std::int64_t> makespan = mission_makespan();
    undo_insert(k);
    return makespan;
  }
  return std::nullopt;
}

std::optional<std::int64_t> PlatformAgent::mission_makespan() {
  const Problem& pb = rt_.pb;
  std::set<int> holders;
  for (int i = 0; i < pb.n; ++i)
    if (tok_.owner[i] >= 0 && tok_.owner[i] != pid_) holders.insert(tok_.owner[i]);
  if (pb.has_coalitions())  // a coalition's members hold the node but own none of it
    for (const int p : tok_.team)
      if (p != pid_ && !unreachable(p)) holders.insert(p);
  std::vector<std::uint32_t> convs;
  for (const int p : holders) {
    Msg q;
    q.perf = Perf::kRequestSchedule;
    convs.push_back(send_request(p, q));
  }
  const std::vector<Msg> replies = wait_replies(convs);
  // As the operator reads a final proposal: the latest completion of a platform with a
  // timeline, and the root's end.
  std::int64_t makespan = 0;
  auto absorb = [&](const ScheduleReport& s) {
    if (!s.timeline.empty()) makespan = std::max(makespan, s.done);
    for (const NodeTimes& t : s.times)
      if (t.node == 0) makespan = std::max(makespan, t.te);
  };
  absorb(schedule_report());
  for (const Msg& r : replies) {
    if (r.perf != Perf::kInformSchedule) return std::nullopt;  // a holder did not answer
    absorb(read_schedule(r));
  }
  return makespan;
}

}  // namespace tstsim::delegation::detail
