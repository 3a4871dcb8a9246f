// PlatformAgent's coalition roles (docs/delegation.md "Coalition nodes"): the allocator's
// auction of a coalition node, its enumeration of (cover, member positions) tuples as one
// decision, and a member's join, next position and undo.
#include "delegation/coalition.h"

#include <algorithm>
#include <limits>
#include <optional>
#include <utility>

#include "common/error.h"
#include "delegation/platform_agent.h"
#include "delegation/runtime.h"

namespace tstsim::delegation::detail {

using wire::Msg;
using wire::Perf;
using namespace wire::qualifier;  // NOLINT(google-build-using-namespace): Msg::sub codes

int PlatformAgent::tl_ts(int i) const {
  return rt_.pb.coalition(i) ? rt_.pb.var_cts(i, pid_) : rt_.pb.var_ts(i);
}

int PlatformAgent::tl_te(int i) const {
  return rt_.pb.coalition(i) ? rt_.pb.var_cte(i, pid_) : rt_.pb.var_te(i);
}

std::int64_t PlatformAgent::coalition_skills(int k) const {
  return static_cast<std::int64_t>(cover_skills(rt_.pb.coal[rt_.pb.coal_slot[k]], member_.model));
}

std::vector<std::vector<int>> PlatformAgent::coalition_covers(int k) {
  const Problem& pb = rt_.pb;
  std::vector<int> asked;
  // Pinned to its members by a repair: they bid, in the team or not (a member out of radio
  // contact is an unavailable member that keeps the node).
  std::vector<std::int16_t> bidders = tok_.team;
  for (int m : pb.fixed_members[k])
    if (std::find(bidders.begin(), bidders.end(), m) == bidders.end())
      bidders.push_back(static_cast<std::int16_t>(m));
  auto replies = ask_team(Perf::kCfpBid, k, bidders, true, asked);
  std::vector<CoalitionBid> bids;
  for (int p : bidders) {
    if (p == pid_) {
      if (!capable(k)) continue;
      const std::optional<std::int64_t> b = bid(k);
      if (b) bids.push_back({p, *b, static_cast<std::uint64_t>(coalition_skills(k))});
      continue;
    }
    const auto pos = std::find(asked.begin(), asked.end(), p) - asked.begin();
    if (pos < static_cast<std::ptrdiff_t>(asked.size()) && replies[pos].perf == Perf::kBid &&
        !replies[pos].ints.empty())
      bids.push_back(
          {p, replies[pos].value, static_cast<std::uint64_t>(replies[pos].ints.front())});
  }
  if (rt_.cfg.on_bid)
    for (const CoalitionBid& b : bids)
      rt_.cfg.on_bid({pb.order[k], pb.platform_name[b.pid], b.bid, std::nullopt});
  const tst::Coalition& c = pb.coal[pb.coal_slot[k]];
  std::vector<std::vector<int>> covers =
      minimal_covers(bids, static_cast<int>(c.covers.size()), c.min_size, c.max_size);
  // Pinned to its members by a repair (FixedNode::members): that cover or none.
  if (!pb.fixed_members[k].empty())
    std::erase_if(covers, [&](const std::vector<int>& cv) { return cv != pb.fixed_members[k]; });
  if (rt_.cfg.strategy == Strategy::kRandom) {
    for (std::size_t i = covers.size(); i > 1; --i) {
      const auto j =
          static_cast<std::size_t>(rng_.uniform_int(0, static_cast<std::int64_t>(i) - 1));
      std::swap(covers[i - 1], covers[j]);
    }
  }
  return covers;
}

bool PlatformAgent::prices_covers() const {
  // The auction's forward search prices its covers; the exhaustive strategy enumerates every
  // tuple anyway, random shuffles, and an improve budget's branch and bound keeps the order.
  return rt_.cfg.strategy == Strategy::kAuction && !improving();
}

bool PlatformAgent::price_covers(int k, std::vector<std::vector<int>>& covers,
                                 std::vector<std::vector<int>>& prefer) {
  // Each cover's first consistent tuple is joined for real (every member at its first
  // consistent position, linked, checked over the whole network), the mission makespan read
  // from every team member's labels, and the tuple undone; the covers are then tried by that
  // makespan (ties and covers with no consistent tuple, or not priced, keep their order). With
  // kTrial the odometer goes on to the cover's next consistent tuples (up to kTuples in all),
  // and each member is asked for its position of the cover's best one first.
  // Only the last trial can be kept (the others were undone to price the next cover), and only
  // when it is its cover's first tuple (the odometer then resumes from it).
  // 2: with the coalition nodes auctioned first (allocation_order) more tuples do not pay on
  // the bench's coalition family (docs/mrta.md: 4 tuples 7.29 %, 746 messages; 2 tuples
  // 6.84 %, 565 messages).
  // Under kOrdered one: the rule searches with two orders (AllocationConfig::coalition_order),
  // and one tuple per cover costs 37 % fewer messages there for 0.2 to 0.3 points of gap
  // (docs/mrta.md "The coalition family", session 11: 4.70 % at 692.9 messages against 4.49 %
  // at 1094.0 on seeds 1-50; 4.00 % at 628.9 against 3.70 % at 1035.9 on seeds 51-100).
  constexpr std::size_t kTuples = 2;
  const std::size_t tuples =
      prices_positions(rt_.cfg.bid) && rt_.cfg.bid != BidRule::kOrdered ? kTuples : 1;
  struct Price {
    std::int64_t makespan;
    std::size_t cover;
    std::vector<int> at;  // each member's position at the best tuple
    bool first;           // the cover's first tuple
  };
  std::vector<Price> priced;
  std::vector<std::size_t> rest;
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::size_t joined = kNone;  // the cover whose tuple is still in place
  bool joined_first = false;
  const auto undo_joined = [&] {
    if (joined == kNone) return;
    const std::vector<int>& cover = covers[joined];
    for (auto m = cover.rbegin(); m != cover.rend(); ++m) member_undo_call(*m, k);
    joined = kNone;
  };
  for (std::size_t i = 0; i < covers.size(); ++i) {
    if (lost() || tok_.limit) {
      rest.push_back(i);
      continue;
    }
    undo_joined();
    CoalitionDecision& s = coalition_.decisions[k];
    s = CoalitionDecision{};
    s.covers = {covers[i]};
    std::optional<Price> best;
    for (std::size_t t = 0; t < tuples && !lost() && !tok_.limit; ++t) {
      const bool ok = coalition_fill(k, t > 0);  // waits for replies
      if (!ok) {  // every member has left (or the round is gone: lost() stops the pricing)
        joined = kNone;
        break;
      }
      joined = i;
      joined_first = t == 0;
      const std::optional<std::int64_t> makespan = mission_makespan();
      const auto it = coalition_.decisions.find(k);
      if (!makespan || it == coalition_.decisions.end()) break;
      if (!best || *makespan < best->makespan) best = Price{*makespan, i, it->second.at, t == 0};
    }
    coalition_.decisions.erase(k);
    if (best)
      priced.push_back(std::move(*best));
    else
      rest.push_back(i);
  }
  std::stable_sort(priced.begin(), priced.end(),
                   [](const Price& x, const Price& y) { return x.makespan < y.makespan; });
  const bool keep = joined != kNone && joined_first && !lost() && !priced.empty() &&
                    priced.front().cover == joined && priced.front().first;
  if (!keep) undo_joined();
  std::vector<std::vector<int>> out;
  prefer.clear();
  for (Price& p : priced) {
    out.push_back(std::move(covers[p.cover]));
    // Always named: an undone trial leaves labels raised, so the members' estimate order
    // after it need not put the priced tuple first.
    prefer.push_back(std::move(p.at));
  }
  for (std::size_t i : rest) out.push_back(std::move(covers[i]));
  covers = std::move(out);
  return keep;
}

bool PlatformAgent::member_call(int c, int k, bool next, int prefer, int* pos) {
  const auto joined_at = [&](const PrimState& s) {
    if (pos) *pos = s.next > 0 ? s.positions[s.next - 1] : -1;
  };
  if (c == pid_) {
    if (!next) {
      PrimState s;
      const bool ok = contract_member(k, s, prefer);
      if (ok) {
        joined_at(s);
        prim_[k] = std::move(s);
      }
      return ok;
    }
    auto ps = prim_.find(k);
    TSTSIM_DEMAND(ps != prim_.end());
    undo_member(k);
    const bool ok = contract_member(k, ps->second);
    if (ok)
      joined_at(ps->second);
    else
      prim_.erase(k);
    return ok;
  }
  Msg q =
      next ? with_token(Perf::kRejectProposal, kSubRetry, k) : with_token(Perf::kCfp, kSubFresh, k);
  if (!next) {
    q.blob = rt_.pb.blob[k];
    q.a = prefer + 1;  // 0: no preferred position
  }
  Msg r = call(c, std::move(q));
  take_token_back(r);
  if (pos) *pos = r.a - 1;
  return r.perf == Perf::kPropose;
}

void PlatformAgent::member_undo_call(int c, int k) {
  if (c == pid_) {
    undo_member(k);
    prim_.erase(k);
    return;
  }
  Msg r = call(c, with_token(Perf::kRejectProposal, kSubUndo, k));
  take_token_back(r);
}

bool PlatformAgent::coalition_fill(int k, bool step) {
  // An odometer over (cover, position of each member): the last member that joined moves to its
  // next position; a member out of positions has undone its join, and the one before it moves;
  // the leader out of positions ends the cover. Calls wait for replies, and messages delivered
  // meanwhile may remove the node: the state is looked up again after every call.
  while (true) {
    auto it = coalition_.decisions.find(k);
    if (it == coalition_.decisions.end()) return false;
    CoalitionDecision& s = it->second;
    if (s.cover >= s.covers.size()) return false;
    const std::vector<int> cover = s.covers[s.cover];
    if (step) {
      if (s.joined == 0) {
        ++s.cover;
        step = false;
        continue;
      }
      if (lost()) return false;
      int pos = -1;
      const bool ok = member_call(cover[s.joined - 1], k, true, -1, &pos);
      it = coalition_.decisions.find(k);
      if (it == coalition_.decisions.end()) return false;
      if (!ok) {
        --it->second.joined;
      } else {
        it->second.at[it->second.joined - 1] = pos;
        step = false;
      }
      continue;
    }
    if (s.joined == cover.size()) return true;
    if (lost()) return false;
    s.at.resize(cover.size(), -1);
    const int prefer = s.cover < s.prefer.size() && s.joined < s.prefer[s.cover].size()
                           ? s.prefer[s.cover][s.joined]
                           : -1;
    int pos = -1;
    const bool ok = member_call(cover[s.joined], k, false, prefer, &pos);
    it = coalition_.decisions.find(k);
    if (it == coalition_.decisions.end()) return false;
    if (ok)
      it->second.at[it->second.joined++] = pos;
    else
      step = true;
  }
}

bool PlatformAgent::coalition_forward(int k, bool priced) {
  std::vector<std::vector<int>> covers = coalition_covers(k);  // waits for bids
  // The kept trial's tuple is the best cover's first consistent one: it is in place.
  std::vector<std::vector<int>> prefer;
  const bool kept = priced && (covers.size() > 1 || prices_positions(rt_.cfg.bid)) &&
                    !covers.empty() && prices_covers() && price_covers(k, covers, prefer);
  CoalitionDecision& s = coalition_.decisions[k];
  s = CoalitionDecision{};
  s.joined = kept ? covers.front().size() : 0;
  s.at.assign(s.joined, -1);
  s.covers = std::move(covers);
  s.prefer = std::move(prefer);
  return kept || coalition_fill(k, false);
}

bool PlatformAgent::coalition_trial(int k) {
  if (!coalition_forward(k, false)) {
    coalition_.decisions.erase(k);
    return false;
  }
  const auto it = coalition_.decisions.find(k);
  TSTSIM_DEMAND(it != coalition_.decisions.end());
  const std::vector<int> cover = it->second.covers[it->second.cover];
  coalition_.decisions.erase(k);
  for (auto m = cover.rbegin(); m != cover.rend(); ++m) member_undo_call(*m, k);
  return true;
}

bool PlatformAgent::contract_member(int k, PrimState& s, int prefer) {
  if (s.positions.empty() && s.next == 0) {
    if (!capable(k)) return false;
    s.positions = order_positions(k, false);
    // The allocator's priced tuple first; every position stays (the odometer is complete).
    const auto it = std::find(s.positions.begin(), s.positions.end(), prefer);
    if (it != s.positions.end()) std::rotate(s.positions.begin(), it, it + 1);
  }
  while (s.next < s.positions.size()) {
    if (lost()) return false;
    if (try_join(k, s.positions[s.next++])) return true;
  }
  return false;
}

bool PlatformAgent::try_join(int k, int pos) {
  const Problem& pb = rt_.pb;
  if (limit_reached()) return false;
  const bool lead = tok_.owner[k] < 0;  // members join in fleet order: the first leads
  if (lead) acquire(k);
  check_.clear_label(pb.var_cts(k, pid_));
  check_.clear_label(pb.var_cte(k, pid_));
  // The member's chain as it is, and with its copies of k's ts/te at `pos`: when the new chain
  // implies every old step (loosened), the join only adds constraints (the chain's, the links,
  // the leader's TST constraints), so the labels stay lower bounds and the check goes on from
  // them, as a primitive insertion's (docs/delegation.md, "Coalition nodes", "The check").
  ChainPath before, after;
  (void)chain_path(&before);
  insert_at_position(k, pos);
  if (!rebuild_chain(&after)) {
    tl_.erase(std::find(tl_.begin(), tl_.end(), k));
    (void)rebuild_chain(nullptr);
    if (lead) tok_.owner[k] = -1;
    return false;
  }
  if (lead) post_constraints(k);
  // The member's copy of ts/te equals the node's (the leader's variables).
  const int leader = tok_.owner[k];
  for (const auto& [main, copy] : {std::pair{pb.var_ts(k), pb.var_cts(k, pid_)},
                                   std::pair{pb.var_te(k), pb.var_cte(k, pid_)}}) {
    const TConstraint to_main{copy, main, 0, k, -1};  // main <= copy, stored by the leader
    const TConstraint to_copy{main, copy, 0, k, -1};  // copy <= main, stored here
    if (leader == pid_)
      (void)store_.add(to_main, pid_);
    else
      check_.post(leader, to_main, pid_);
    (void)store_.add(to_copy, leader);
  }
  if (loosened(before, after)) tok_.dirty = true;  // a step no longer implied: from scratch
  // Every new constraint has an end point at a copy (chain and links) or at k's ts/te (the
  // leader's TST constraints): a new negative cycle passes one of them.
  std::vector<int> anchors{pb.var_cts(k, pid_), pb.var_cte(k, pid_)};
  if (lead) anchors.insert(anchors.end(), {pb.var_ts(k), pb.var_te(k)});
  // As a primitive insertion's (try_insert): an undo right after this check restores.
  const std::uint32_t base = !tok_.dirty && tok_.restore != 0 ? tok_.restore : tok_.next_check;
  last_insert_ = {k, tok_.next_check, base, tok_.dirty, false};
  last_insert_.ok = run_check(anchors);
  if (last_insert_.ok) return true;
  undo_member(k);
  return false;
}

void PlatformAgent::undo_member(int k) {
  const int leader = tok_.owner[k];
  if (leader == pid_) {
    retract(k);  // its TST constraints and every link still stored (the others left first)
  } else {
    kill_member_links(k, pid_);
    drop_pending(k);
    if (leader >= 0 && !unreachable(leader)) {
      Msg m;
      m.perf = Perf::kRetract;
      m.sub = kSubMember;
      m.node = k;
      m.a = pid_;
      put_node_change(m, {{k}, {}});
      (void)wait_replies({send_request(leader, m)});
    }
  }
  auto it = std::find(tl_.begin(), tl_.end(), k);
  if (it != tl_.end()) {
    tl_.erase(it);
    (void)rebuild_chain(nullptr);
  }
  if (leader == pid_) tok_.owner[k] = -1;
  // Nothing but this join changed the network since its check began (that check did not start
  // from scratch, no other check ran): the network is again the one it began with, and the
  // next check goes back to those labels (undo_insert's rule).
  const LastInsert li = last_insert_;
  const bool undone =
      li.node == k && !li.from_scratch && tok_.next_check == li.check + 1 && tok_.dirty == !li.ok;
  last_insert_ = LastInsert{};
  tok_.dirty = !undone;
  tok_.restore = undone ? li.base : 0;
}

void PlatformAgent::kill_member_links(int k, int member) {
  const Problem& pb = rt_.pb;
  const int cts = pb.var_cts(k, member), cte = pb.var_cte(k, member);
  const std::vector<Stored>& all = store_.all();
  for (std::size_t sid = 0; sid < all.size(); ++sid) {
    const Stored& c = all[sid];
    if (c.dead || (c.tag0 != k && c.tag1 != k)) continue;  // (the chain is not in all())
    if (c.from == cts || c.from == cte || c.to == cts || c.to == cte)
      store_.kill(static_cast<int>(sid));
  }
}

}  // namespace tstsim::delegation::detail
