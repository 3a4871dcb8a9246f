#include "delegation/platform_agent.h"

#include <algorithm>
#include <iterator>
#include <limits>
#include <utility>

#include "delegation/runtime.h"

namespace tstsim::delegation::detail {

using wire::Msg;
using wire::Perf;
using namespace wire::qualifier;  // NOLINT(google-build-using-namespace): Msg::sub codes

void PlatformAgent::insert_at_position(int k, int pos) {
  int seen = 0;
  auto it = tl_.begin();
  for (; it != tl_.end(); ++it) {
    if (disc_[*it]) continue;
    if (seen == pos) break;
    ++seen;
  }
  tl_.insert(it, k);
}

bool PlatformAgent::walk_chain(ChainPath* path, ChainWalk* walk) {
  const Problem& pb = rt_.pb;
  if (path) *path = ChainPath{};
  if (path) path->steps.push_back({kOriginVar, 0});
  // The state before the next entry: the start, then the last estimate's (not copied: an
  // estimate is computed before est_prefix_ grows, and shrinking it keeps the elements before).
  const vehicles::PlatformState* s = &member_.start;
  int prev = -1;
  bool ok = true;
  // The estimate of the idx-th connected entry depends only on the entries up to it (the start
  // state and the requests are fixed): the unchanged prefix of the last walk is reused.
  std::size_t idx = 0;
  bool same_prefix = true;
  for (int i : tl_) {
    if (disc_[i]) continue;
    same_prefix = same_prefix && idx < est_prefix_.size() && est_prefix_[idx].first == i;
    if (!same_prefix) {
      est_prefix_.resize(idx);
      vehicles::ActionEstimate e = costs_->estimate(*s, i);
      est_prefix_.emplace_back(i, std::move(e));
    }
    const vehicles::ActionEstimate& est = est_prefix_[idx++].second;
    if (!est.ok()) {
      ok = false;
      break;
    }
    const std::int64_t travel = est.travel.duration_ns;
    const std::int64_t dur = est.duration_ns;
    if (prev < 0) {
      if (walk) walk->edges.push_back({tl_ts(i), kOriginVar, -(pb.t0 + travel), i, -1});
      if (path) path->steps.push_back({tl_ts(i), pb.t0 + travel});
    } else {
      if (walk) walk->edges.push_back({tl_ts(i), tl_te(prev), -travel, i, prev});
      if (path) path->steps.push_back({tl_ts(i), travel});
    }
    if (walk) walk->edges.push_back({tl_te(i), tl_ts(i), -dur, i, -1});
    if (path) path->steps.push_back({tl_te(i), dur});
    if (est.max_duration_ns) {
      if (walk) walk->edges.push_back({tl_ts(i), tl_te(i), *est.max_duration_ns, i, -1});
      if (path) path->max_edges.push_back({i, *est.max_duration_ns});
    }
    if (walk) walk->info.push_back({travel, dur, est.after});
    s = &est.after;
    prev = i;
  }
  if (ok && prev >= 0) {
    const vehicles::TravelEstimate tr = costs_->return_home(*s);
    if (tr.status != vehicles::EstimateStatus::kOk) ok = false;
    const std::int64_t home = tr.duration_ns;
    if (walk) walk->edges.push_back({pb.var_done(pid_), tl_te(prev), -home, prev, -1});
    if (path) path->steps.push_back({pb.var_done(pid_), home});
    if (walk) {
      walk->end_state = *s;
      walk->home = home;
    }
  }
  return ok;
}

bool PlatformAgent::chain_path(ChainPath* path) { return walk_chain(path, nullptr); }

bool PlatformAgent::rebuild_chain(ChainPath* path) {
  ChainWalk walk;
  walk.info = std::move(chain_info_);  // reuses its capacity
  walk.info.clear();
  walk.edges.reserve(3 * tl_.size() + 1);
  const bool ok = walk_chain(path, &walk);
  chain_info_ = std::move(walk.info);
  // A failed walk leaves the chain empty (no estimate, no end state); the home time of a failed
  // return is kept as it came.
  chain_home_ = walk.home;
  if (!ok) {
    store_.replace_chain({}, pid_);
    chain_info_.clear();
    chain_end_state_.reset();
    return false;
  }
  chain_end_state_ = std::move(walk.end_state);
  store_.replace_chain(walk.edges, pid_);
  return true;
}

bool PlatformAgent::loosened(const ChainPath& before, const ChainPath& after) {
  // Each old consecutive pair (u, v, w) must be implied by the new path: sum of the new lower
  // bounds from u to v >= w (both in the new path, u before v). Max-duration bounds must not grow.
  // var -> (position, prefix sum) of its last step in `after`, sorted by var.
  struct At {
    int var;
    std::size_t pos;
    std::int64_t sum;
  };
  std::vector<At> at;
  at.reserve(after.steps.size());
  std::int64_t sum = 0;
  for (std::size_t i = 0; i < after.steps.size(); ++i) {
    sum += after.steps[i].w;
    at.push_back({after.steps[i].var, i, sum});
  }
  std::stable_sort(at.begin(), at.end(), [](const At& a, const At& b) { return a.var < b.var; });
  const auto find = [&at](int var) -> const At* {
    const auto it =
        std::upper_bound(at.begin(), at.end(), var, [](int v, const At& a) { return v < a.var; });
    return it == at.begin() || std::prev(it)->var != var ? nullptr : &*std::prev(it);
  };
  for (std::size_t i = 1; i < before.steps.size(); ++i) {
    const At* u = find(before.steps[i - 1].var);
    const At* v = find(before.steps[i].var);
    if (u == nullptr || v == nullptr || u->pos >= v->pos) return true;
    if (v->sum - u->sum < before.steps[i].w) return true;
  }
  for (const auto& [i, mx] : before.max_edges) {
    bool found = false;
    for (const auto& [j, mx2] : after.max_edges)
      if (i == j) found = mx2 <= mx;
    if (!found) return true;
  }
  return false;
}

bool PlatformAgent::refused_by_precedence(int k, const ChainPath& after) {
  const Problem& pb = rt_.pb;
  if (tcs_from_.empty()) {
    tcs_from_.assign(pb.num_vars(), {});
    pred_stamp_.assign(pb.num_vars(), 0);
    for (std::size_t id = 0; id < pb.tcs.size(); ++id)
      if (pb.tcs[id].from != kOriginVar) tcs_from_[pb.tcs[id].from].push_back(static_cast<int>(id));
  }
  // The variables ts(k) has a lower-bound path from, of weight >= 0 (`to - from <= w` with
  // w <= 0 is `from >= to + |w|`), along TST constraints in the network: both nodes allocated
  // and connected (k's own are posted with it), so every solution satisfies them.
  const auto live = [&](int node) {
    return node < 0 || node == k || (tok_.owner[node] >= 0 && !tok_.disc[node] && !disc_[node]);
  };
  if (++pred_epoch_ == 0) {
    std::fill(pred_stamp_.begin(), pred_stamp_.end(), 0);
    pred_epoch_ = 1;
  }
  std::vector<int> stack{pb.var_ts(k)};
  pred_stamp_[pb.var_ts(k)] = pred_epoch_;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (int id : tcs_from_[v]) {
      const TConstraint& c = pb.tcs[id];
      if (c.w > 0 || c.to == kOriginVar || !live(c.n0) || !live(c.n1)) continue;
      if (pred_stamp_[c.to] == pred_epoch_) continue;
      pred_stamp_[c.to] = pred_epoch_;
      stack.push_back(c.to);
    }
  }
  // A coalition node j on this timeline is in the chain as this member's copies of its ts/te,
  // which the member's links make equal to ts(j) / te(j) in every solution (both directions
  // posted when it joined): the walk reads a copy as the node's own variable while j is in the
  // network (allocated, connected). The TST constraints are on the node's variables.
  const auto shared = [&](int v) {
    if (v == kOriginVar || pb.node_of_var(v) >= 0) return v;
    for (int j : tl_)
      if (pb.coalition(j) && live(j) && (v == pb.var_cts(j, pid_) || v == pb.var_cte(j, pid_)))
        return v == pb.var_cts(j, pid_) ? pb.var_ts(j) : pb.var_te(j);
    return v;
  };
  // Along the new chain from ts(k): a predecessor reached with a positive sum of lower bounds
  // (at least k's duration, or a travel) closes a cycle of positive lower-bound weight.
  std::size_t i = 0;
  while (i < after.steps.size() && after.steps[i].var != pb.var_ts(k)) ++i;
  std::int64_t sum = 0;
  for (++i; i < after.steps.size(); ++i) {
    sum += after.steps[i].w;
    const int v = shared(after.steps[i].var);
    if (sum > 0 && v != kOriginVar && pb.node_of_var(v) >= 0 && pred_stamp_[v] == pred_epoch_)
      return true;
  }
  return false;
}

PlatformAgent::QuickTrial PlatformAgent::quick_trial(int k, int pos, const ChainPath& before) {
  const Problem& pb = rt_.pb;
  if (!costs_->energy_blind() || before.steps.size() < 2) return QuickTrial::kUnknown;
  // The connected entries and their estimates, as the walk of `before` left them.
  std::size_t m = 0;
  for (int i : tl_) {
    if (disc_[i]) continue;
    if (m >= est_prefix_.size() || est_prefix_[m].first != i || !est_prefix_[m].second.ok())
      return QuickTrial::kUnknown;
    ++m;
  }
  const std::size_t at = std::min(static_cast<std::size_t>(pos), m);
  const vehicles::PlatformState& s0 = at == 0 ? member_.start : est_prefix_[at - 1].second.after;
  const vehicles::ActionEstimate ek = costs_->estimate(s0, k);
  if (!ek.ok()) return QuickTrial::kWalkFails;
  std::optional<vehicles::ActionEstimate> next;
  std::int64_t home = 0;
  if (at < m) {
    next = costs_->estimate(ek.after, est_prefix_[at].first);
    if (!next->ok()) return QuickTrial::kWalkFails;
    if (!vehicles::same_but_energy(next->after, est_prefix_[at].second.after))
      return QuickTrial::kUnknown;
    home = before.steps.back().w;  // from the same last state, energy aside
  } else {
    const vehicles::TravelEstimate tr = costs_->return_home(ek.after);
    if (tr.status != vehicles::EstimateStatus::kOk) return QuickTrial::kWalkFails;
    home = tr.duration_ns;
  }
  // The path walk_chain would give (its steps and max edges, in its order).
  ChainPath after;
  after.steps.reserve(before.steps.size() + 2);
  after.steps.push_back({kOriginVar, 0});
  const auto step = [&](int i, const vehicles::ActionEstimate& e) {
    const std::int64_t travel = e.travel.duration_ns;
    after.steps.push_back({tl_ts(i), after.steps.size() == 1 ? pb.t0 + travel : travel});
    after.steps.push_back({tl_te(i), e.duration_ns});
    if (e.max_duration_ns) after.max_edges.push_back({i, *e.max_duration_ns});
  };
  for (std::size_t j = 0; j < at; ++j) step(est_prefix_[j].first, est_prefix_[j].second);
  step(k, ek);
  if (next) step(est_prefix_[at].first, *next);
  for (std::size_t j = at + 1; j < m; ++j) step(est_prefix_[j].first, est_prefix_[j].second);
  after.steps.push_back({pb.var_done(pid_), home});
  insert_at_position(k, pos);
  const bool refused = refused_by_precedence(k, after);
  tl_.erase(std::find(tl_.begin(), tl_.end(), k));
  return refused ? QuickTrial::kRefused : QuickTrial::kUnknown;
}

std::int64_t PlatformAgent::completion_estimate(int k, int pos, bool* feasible) {
  // Forward simulation of the timeline with node k inserted at connected position pos (k < 0:
  // as it is): each action starts when the platform got there and its current lower bound
  // allows. The inserted action and the repositioning after it are estimated afresh, the other
  // steps reuse the current timeline's estimates (the bid is a heuristic; the trial is exact).
  const Problem& pb = rt_.pb;
  *feasible = false;
  const std::vector<int> line = connected_timeline();
  if (chain_info_.size() != line.size() && !rebuild_chain(nullptr)) return 0;
  const std::size_t m = line.size();
  std::int64_t t = pb.t0;
  auto step = [&](std::size_t i, std::int64_t travel, std::int64_t dur) {
    t = std::max(t + travel, check_.label(tl_ts(line[i])));
    t = std::max(t + dur, check_.label(tl_te(line[i])));
  };
  for (std::size_t i = 0; i <= m; ++i) {
    if (k >= 0 && static_cast<int>(i) == pos) {
      const vehicles::PlatformState& before = i == 0 ? member_.start : chain_info_[i - 1].after;
      const vehicles::ActionEstimate e = costs_->estimate(before, k);
      if (!e.ok()) return 0;
      t += e.travel.duration_ns + e.duration_ns;
      std::int64_t home = 0;
      if (i < m) {
        const vehicles::ActionEstimate nx = costs_->estimate(e.after, line[i]);
        if (!nx.ok()) return 0;
        step(i, nx.travel.duration_ns, nx.duration_ns);
        for (std::size_t j = i + 1; j < m; ++j) step(j, chain_info_[j].travel, chain_info_[j].dur);
        home = chain_home_;
      } else {
        const vehicles::TravelEstimate tr = costs_->return_home(e.after);
        if (tr.status != vehicles::EstimateStatus::kOk) return 0;
        home = tr.duration_ns;
      }
      *feasible = true;
      return t + home;
    }
    if (i == m) break;
    step(i, chain_info_[i].travel, chain_info_[i].dur);
  }
  *feasible = true;
  return m == 0 ? pb.t0 : t + chain_home_;
}

std::vector<std::optional<std::int64_t>> PlatformAgent::completion_estimates(int k) {
  // completion_estimate(k, pos) for every pos at once. Each step of the forward simulation is
  // t -> max(max(t + travel, L(ts)) + dur, L(te)) = max(t + a, b) with a = travel + dur and
  // b = max(L(ts) + dur, L(te)); such maps compose to the same form (exactly, in integers), so
  // the steps after the inserted entry's successor are one precomputed map per position.
  const Problem& pb = rt_.pb;
  const std::vector<int> line = connected_timeline();
  const std::size_t m = line.size();
  std::vector<std::optional<std::int64_t>> out(m + 1);
  if (chain_info_.size() != line.size() && !rebuild_chain(nullptr)) return out;
  std::vector<std::int64_t> pre(m + 1);  // t before entry i
  std::int64_t t = pb.t0;
  for (std::size_t i = 0; i < m; ++i) {
    pre[i] = t;
    t = std::max(t + chain_info_[i].travel, check_.label(tl_ts(line[i])));
    t = std::max(t + chain_info_[i].dur, check_.label(tl_te(line[i])));
  }
  pre[m] = t;
  // Entries j..m-1 as t -> max(t + sa[j], sb[j]) (sb[m]: no lower bound).
  constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::min();
  std::vector<std::int64_t> sa(m + 1, 0), sb(m + 1, kNone);
  for (std::size_t j = m; j-- > 0;) {
    const std::int64_t dur = chain_info_[j].dur;
    const std::int64_t b =
        std::max(check_.label(tl_ts(line[j])) + dur, check_.label(tl_te(line[j])));
    sa[j] = chain_info_[j].travel + dur + sa[j + 1];
    sb[j] = std::max(b + sa[j + 1], sb[j + 1]);
  }
  for (std::size_t pos = 0; pos <= m; ++pos) {
    const vehicles::PlatformState& before = pos == 0 ? member_.start : chain_info_[pos - 1].after;
    const vehicles::ActionEstimate e = costs_->estimate(before, k);
    if (!e.ok()) continue;
    std::int64_t c = pre[pos] + (e.travel.duration_ns + e.duration_ns);
    if (pos < m) {
      const vehicles::ActionEstimate nx = costs_->estimate(e.after, line[pos]);
      if (!nx.ok()) continue;
      c = std::max(c + nx.travel.duration_ns, check_.label(tl_ts(line[pos])));
      c = std::max(c + nx.duration_ns, check_.label(tl_te(line[pos])));
      c = std::max(c + sa[pos + 1], sb[pos + 1]);
      out[pos] = c + chain_home_;
    } else {
      const vehicles::TravelEstimate tr = costs_->return_home(e.after);
      if (tr.status != vehicles::EstimateStatus::kOk) continue;
      out[pos] = c + tr.duration_ns;
    }
  }
  return out;
}

std::optional<std::int64_t> PlatformAgent::best_completion(int k) {
  std::int64_t best = std::numeric_limits<std::int64_t>::max();
  for (const std::optional<std::int64_t>& c : completion_estimates(k))
    if (c) best = std::min(best, *c);
  if (best == std::numeric_limits<std::int64_t>::max()) return std::nullopt;
  return best;
}

std::optional<std::int64_t> PlatformAgent::marginal_cost(int k) {
  const std::optional<std::int64_t> best = best_completion(k);
  if (!best) return std::nullopt;
  bool f = false;
  return *best - completion_estimate(-1, 0, &f);
}

}  // namespace tstsim::delegation::detail
