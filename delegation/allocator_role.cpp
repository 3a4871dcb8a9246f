#include "delegation/platform_agent.h"

#include <algorithm>
#include <utility>

#include "common/error.h"
#include "delegation/runtime.h"

namespace tstsim::delegation::detail {

using wire::Msg;
using wire::Perf;
using namespace wire::qualifier;  // NOLINT(google-build-using-namespace): Msg::sub codes

std::vector<int> PlatformAgent::candidates(int k) { return candidates(k, tok_.team); }

std::vector<Msg> PlatformAgent::ask_team(Perf perf, int k, const std::vector<std::int16_t>& team,
                                         bool ask, std::vector<int>& asked) {
  std::vector<std::uint32_t> convs;
  for (int p : team) {
    if (p == pid_ || unreachable(p) || !ask) continue;
    Msg q;
    q.perf = perf;
    q.node = k;
    q.blob = rt_.pb.blob[k];
    convs.push_back(send_request(p, q));
    asked.push_back(p);
  }
  return wait_replies(convs);
}

std::vector<int> PlatformAgent::candidates(int k, const std::vector<std::int16_t>& team) {
  const Problem& pb = rt_.pb;
  std::vector<int> out;
  if (pb.fixed_pid[k] >= 0) {
    if (unreachable(pb.fixed_pid[k])) return {};
    return {pb.fixed_pid[k]};
  }
  const bool composite = !pb.primitive[k];
  if (rt_.cfg.strategy == Strategy::kRandom) {
    std::vector<int> asked;
    auto replies = ask_team(Perf::kQueryIf, k, team, !composite, asked);
    for (int p : team) {
      if (p == pid_) {
        if (capable(k)) out.push_back(p);
        continue;
      }
      if (unreachable(p)) continue;
      if (composite) {
        out.push_back(p);
        continue;
      }
      const auto pos = std::find(asked.begin(), asked.end(), p) - asked.begin();
      if (pos < static_cast<std::ptrdiff_t>(asked.size()) && replies[pos].perf == Perf::kConfirm)
        out.push_back(p);
    }
    for (std::size_t i = out.size(); i > 1; --i) {
      const auto j =
          static_cast<std::size_t>(rng_.uniform_int(0, static_cast<std::int64_t>(i) - 1));
      std::swap(out[i - 1], out[j]);
    }
  } else if (composite) {
    // Composite nodes cost nothing for everyone: the allocator keeps them when it can.
    for (int p : team)
      if (p == pid_) out.push_back(p);
    for (int p : team)
      if (p != pid_ && !unreachable(p)) out.push_back(p);
  } else {
    std::vector<int> asked;
    auto replies = ask_team(Perf::kCfpBid, k, team, true, asked);
    std::vector<std::pair<std::int64_t, int>> bids;  // (bid, team position)
    for (std::size_t t = 0; t < team.size(); ++t) {
      const int p = team[t];
      if (p == pid_) {
        if (!capable(k)) continue;
        const std::optional<std::int64_t> bid = this->bid(k);
        if (!bid) continue;
        bids.push_back({*bid, static_cast<int>(t)});
        continue;
      }
      const auto pos = std::find(asked.begin(), asked.end(), p) - asked.begin();
      if (pos < static_cast<std::ptrdiff_t>(asked.size()) && replies[pos].perf == Perf::kBid)
        bids.push_back({replies[pos].value, static_cast<int>(t)});
    }
    std::sort(bids.begin(), bids.end());
    if (prices_candidates(rt_.cfg.bid)) {
      rank_by_network(k, team, bids);  // trial insertions: waits for the bidders' prices
    } else if (rt_.cfg.on_bid) {
      for (const auto& [value, t] : bids)
        rt_.cfg.on_bid({pb.order[k], pb.platform_name[team[t]], value, std::nullopt});
    }
    for (auto& b : bids) out.push_back(team[b.second]);
  }
  apply_pick(k, out);  // look-ahead (lookahead.cpp): a won group bid's platform first
  // Replay hint (re-allocation after a reject): the previous choice first.
  const int h = tok_.hint_pid[k];
  if (h >= 0) {
    auto it = std::find(out.begin(), out.end(), h);
    if (it != out.end()) std::rotate(out.begin(), it, it + 1);
  }
  return out;
}

bool PlatformAgent::cfp_primitive(int c, int k, bool trial) {
  if (c == pid_) {
    PrimState s;
    const bool ok = contract_primitive(k, trial, s);
    if (ok && !trial) prim_[k] = std::move(s);
    return ok;
  }
  Msg q = with_token(Perf::kCfp, trial ? kSubTrial : kSubFresh, k);
  q.blob = rt_.pb.blob[k];
  Msg r = call(c, std::move(q));
  take_token_back(r);
  return r.perf == Perf::kPropose;
}

bool PlatformAgent::try_candidates(int k) {
  // A call for proposals waits for its reply, and messages delivered meanwhile may remove the
  // node (an abandoned round): the decision is looked up again after every call, never held.
  while (true) {
    auto it = decisions_.find(k);
    if (it == decisions_.end()) return false;  // removed while waiting: the round is gone
    Decision& d = it->second;
    if (d.next >= d.cands.size() || lost()) {  // lost: the caller abandons the round
      d.current = -1;
      return false;
    }
    const int c = d.cands[d.next++];
    const bool ok = cfp_primitive(c, k, false);
    it = decisions_.find(k);
    if (it == decisions_.end()) return false;
    if (ok) {
      it->second.current = c;
      return true;
    }
  }
}

void PlatformAgent::forward(int k) {
  const Problem& pb = rt_.pb;
  while (true) {
    TSTSIM_DEMAND(k < pb.n && allocator_of(k) == pid_);
    if (stop_if_lost()) return;
    // Look-ahead trials put a whole sub-TST on one platform: not with coalition nodes.
    if (rt_.cfg.lookahead && !pb.has_coalitions() && k > 0 &&
        k == pb.parent[k] + 1) {  // the first child of T
      const int T = pb.parent[k];
      const bool kept = lookahead(T);  // lookahead.cpp
      if (stop_if_lost()) return;
      if (kept) {  // node by node won: T's sub-TST is allocated
        if (!advance(pb.end[T], T, &k)) return;
        continue;
      }
    }
    if (pb.primitive[k] && pb.coalition(k)) {  // coalition.cpp: one decision per tuple
      if (!coalition_forward(k)) {
        coalition_.decisions.erase(k);
        if (stop_if_lost()) return;
        dead_end(k);
        return;
      }
      if (!advance(k + 1, pb.parent[k], &k)) return;
      continue;
    }
    if (pb.primitive[k]) {
      std::vector<int> cands = candidates(k);  // may wait for bids
      Decision& d = decisions_[k];
      d = Decision{};
      d.cands = std::move(cands);
      d.team_seen = tok_.team.size();
      if (!try_candidates(k)) {
        decisions_.erase(k);
        if (stop_if_lost()) return;
        dead_end(k);
        return;
      }
      if (!advance(k + 1, pb.parent[k], &k)) return;
      continue;
    }
    const std::vector<int> cands = candidates(k);
    if (stop_if_lost()) return;
    if (cands.empty()) {
      dead_end(k);
      return;
    }
    const int c = cands.front();
    if (c == pid_) {
      if (!take_composite(k, false)) {
        if (stop_if_lost()) return;
        dead_end(k);
        return;
      }
      ++k;  // its first child; I am in charge of it
      continue;
    }
    Msg q = with_token(Perf::kCfp, kSubComposite, k);
    q.blob = pb.blob[k];
    if (!send_token(c, q)) (void)stop_if_lost();
    return;
  }
}

bool PlatformAgent::advance(int next, int T, int* out) {
  const Problem& pb = rt_.pb;
  while (true) {
    if (next == pb.end[T]) {
      if (T == 0) {
        finish();
        return false;
      }
      const int a = allocator_of(T);
      if (a == pid_) {
        T = pb.parent[T];
        continue;
      }
      if (stop_if_lost()) return false;
      Msg p = with_token(Perf::kPropose, kSubUp, T);
      if (!send_token(a, p)) (void)stop_if_lost();
      return false;
    }
    *out = next;
    return true;
  }
}

void PlatformAgent::extend_candidates(int k) {
  // Members who joined after the candidates were drawn (a borrowed platform): they bid now and
  // are tried after the remaining ones. Bidding waits for replies, so the decision is looked up
  // again afterwards.
  auto it = decisions_.find(k);
  if (it == decisions_.end()) return;
  if (tok_.team.size() <= it->second.team_seen || rt_.pb.fixed_pid[k] >= 0) return;
  const std::vector<std::int16_t> joined(
      tok_.team.begin() + static_cast<std::ptrdiff_t>(it->second.team_seen), tok_.team.end());
  const std::size_t seen = tok_.team.size();
  const std::vector<int> more = candidates(k, joined);
  it = decisions_.find(k);
  if (it == decisions_.end()) return;
  Decision& d = it->second;
  d.team_seen = seen;
  for (int c : more)
    if (std::find(d.cands.begin(), d.cands.end(), c) == d.cands.end()) d.cands.push_back(c);
}

void PlatformAgent::on_repair_request(const Msg& m) {
  // The operator rejected the proposal after adding constraints (or borrowing platforms): the
  // allocation stays in place and the depth-first search resumes from its last decision, as in
  // paper §6.2 ("the last allocated node must therefore be re-allocated").
  const Problem& pb = rt_.pb;
  tok_.team.clear();
  for (auto p : m.ints) tok_.team.push_back(static_cast<std::int16_t>(p));
  tok_.dirty = true;
  if (stop_if_lost()) return;
  const bool ok = run_check();
  if (stop_if_lost()) return;
  if (ok) {  // still consistent: the same allocation is proposed again
    finish();
    return;
  }
  int last = -1;
  for (int i = pb.n - 1; i >= 0 && last < 0; --i)
    if (pb.decision(i) && tok_.owner[i] >= 0) last = i;
  if (last < 0) {
    global_failure(0, 0);
    return;
  }
  const int a = allocator_of(last);
  if (a == pid_) {
    retry(last, true, last);
    return;
  }
  Msg q = with_token(Perf::kRejectProposal, kSubRepairAt, last);
  if (!send_token(a, q)) (void)stop_if_lost();
}

void PlatformAgent::retry(int k, bool leaf, int failed) {
  const Problem& pb = rt_.pb;
  TSTSIM_DEMAND(pb.decision(k));
  bool ok = false;
  if (pb.coalition(k)) {
    // The next (cover, member positions) tuple of the coalition node, as one decision.
    ok = coalition_fill(k, true);
    if (stop_if_lost()) return;
    if (!ok) coalition_.decisions.erase(k);
  } else {
    auto it = decisions_.find(k);
    TSTSIM_DEMAND(it != decisions_.end());
    const int current = it->second.current;
    if (current == pid_) {
      auto ps = prim_.find(k);
      TSTSIM_DEMAND(ps != prim_.end());
      undo_insert(k);
      ok = contract_primitive(k, false, ps->second);
      if (!ok) prim_.erase(k);
    } else {
      Msg q = with_token(Perf::kRejectProposal, kSubRetry, k);
      Msg r = call(current, std::move(q));
      take_token_back(r);
      ok = r.perf == Perf::kPropose;
    }
    if (stop_if_lost()) return;
    if (!ok) {
      extend_candidates(k);
      ok = try_candidates(k);
    }
    if (stop_if_lost()) return;
    if (!ok) decisions_.erase(k);
  }
  if (!ok) {
    if (leaf)
      dead_end(k);
    else
      backtrack_from(k, failed);
    return;
  }
  int next = 0;
  if (advance(k + 1, pb.parent[k], &next)) forward(next);
}

void PlatformAgent::finish() {
  const Problem& pb = rt_.pb;
  // Collect the instantiated schedule from every platform holding nodes.
  std::set<int> holders;
  for (int i = 0; i < pb.n; ++i)
    if (tok_.owner[i] >= 0) holders.insert(tok_.owner[i]);
  if (pb.has_coalitions()) {  // a coalition's members hold the node in their timelines
    for (int p : tok_.team)
      if (!unreachable(p)) holders.insert(p);
    for (const std::vector<int>& who : pb.fixed_members)  // pinned, in the team or not
      for (int p : who)
        if (!unreachable(p)) holders.insert(p);
  }
  std::vector<std::uint32_t> convs;
  std::vector<int> asked;
  for (int p : holders) {
    if (p == pid_) continue;
    Msg q;
    q.perf = Perf::kRequestSchedule;
    convs.push_back(send_request(p, q));
    asked.push_back(p);
  }
  auto replies = wait_replies(convs);
  if (stop_if_lost()) return;  // a holder did not answer: its nodes cannot be kept
  Msg out;
  out.perf = Perf::kPropose;
  out.sub = kSubFinal;
  out.node = 0;
  FinalSchedule f;
  f.owner.assign(tok_.owner.begin(), tok_.owner.end());
  f.ts.assign(pb.n, 0);
  f.te.assign(pb.n, 0);
  auto absorb = [&](int p, const ScheduleReport& r) {
    if (pb.has_coalitions() && r.times.empty() && r.timeline.empty()) return;  // asked, holds none
    for (const NodeTimes& t : r.times) {
      f.ts[t.node] = t.ts;
      f.te[t.node] = t.te;
    }
    f.lines.push_back({p, r.done, r.timeline});
  };
  absorb(pid_, schedule_report());
  for (std::size_t a = 0; a < asked.size(); ++a) absorb(asked[a], read_schedule(replies[a]));
  std::sort(f.lines.begin(), f.lines.end(),
            [](const auto& x, const auto& y) { return x.pid < y.pid; });
  put_final_schedule(out, f);
  sync_unreachable();
  out.has_token = true;
  out.token = tok_;
  (void)send_token(rt_.mission_operator, out);
}

}  // namespace tstsim::delegation::detail
