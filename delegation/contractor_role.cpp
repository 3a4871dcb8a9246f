#include "delegation/platform_agent.h"

#include <algorithm>
#include <iterator>
#include <limits>
#include <utility>

#include "common/error.h"
#include "delegation/runtime.h"

namespace tstsim::delegation::detail {

using wire::Msg;
using wire::Perf;
using namespace wire::qualifier;  // NOLINT(google-build-using-namespace): Msg::sub codes

std::vector<int> PlatformAgent::connected_timeline() const {
  std::vector<int> out;
  for (int i : tl_)
    if (!disc_[i]) out.push_back(i);
  return out;
}

std::vector<int> PlatformAgent::order_positions(int k, bool priced, bool* kept) {
  if (kept) *kept = false;
  const int m = static_cast<int>(connected_timeline().size());
  std::vector<std::pair<std::int64_t, int>> scored;
  if (rt_.cfg.strategy == Strategy::kRandom) {
    for (int p = m; p >= 0; --p) scored.push_back({0, p});
  } else {
    const std::vector<std::optional<std::int64_t>> est = completion_estimates(k);
    for (int p = 0; p <= m; ++p) {
      const std::optional<std::int64_t>& c = est[static_cast<std::size_t>(p)];
      scored.push_back({c ? *c : std::numeric_limits<std::int64_t>::max(), -p});
    }
    std::sort(scored.begin(), scored.end());
    for (auto& s : scored) s.second = -s.second;
  }
  std::vector<int> out;
  for (auto& s : scored) out.push_back(s.second);
  // With an improve budget, only the first allocation prices its positions: the branch and
  // bound after it keeps the estimate order (a trial per position would spend its budget).
  if (priced && prices_positions(rt_.cfg.bid) && rt_.cfg.strategy != Strategy::kRandom &&
      !improving())
    out = priced_positions(k, out, kept);  // trial_positions.cpp
  if (tok_.hint_pid[k] == pid_) {
    auto it = std::find(out.begin(), out.end(), static_cast<int>(tok_.hint_pos[k]));
    if (it != out.end() && it != out.begin()) {
      if (kept && *kept) undo_insert(k);  // the kept trial is not the position tried first
      if (kept) *kept = false;
      std::rotate(out.begin(), it, it + 1);
    }
  }
  return out;
}

bool PlatformAgent::contract_primitive(int k, bool trial, PrimState& s) {
  if (s.positions.empty() && s.next == 0) {
    if (rt_.pb.fixed_pid[k] >= 0 && rt_.pb.fixed_times[k]) {
      s.positions = {-1};  // pinned in time (done or running): no timeline entry
    } else {
      if (!capable(k)) return false;
      bool kept = false;
      // A trial (activation) takes any position, unpriced.
      s.positions = order_positions(k, !trial, trial ? nullptr : &kept);
      if (kept) {  // the first position's trial insertion is in place and consistent
        s.next = 1;
        return true;
      }
    }
  }
  while (s.next < s.positions.size()) {
    if (lost()) return false;  // the round cannot go on: refuse, the token says why
    const int p = s.positions[s.next++];
    if (try_insert(k, p)) {
      if (trial) undo_insert(k);
      return true;
    }
  }
  return false;
}

void PlatformAgent::acquire(int k) {
  // Labels of variables I did not own may be stale (from an earlier allocation that was
  // undone while I was not part of a check from scratch): start them at 0, a valid bound.
  bool holder = false;
  for (int i = 0; i < rt_.pb.n; ++i) holder |= tok_.owner[i] == pid_;
  // A coalition member holds its copies of the node's ts/te without owning the node (and every
  // team platform takes part in every check from scratch of a mission with coalitions).
  for (int j : tl_) holder |= rt_.pb.coalition(j);
  if (!holder) check_.clear_labels();
  check_.clear_label(rt_.pb.var_ts(k));
  check_.clear_label(rt_.pb.var_te(k));
  tok_.owner[k] = static_cast<std::int16_t>(pid_);
  tok_.disc[k] = 0;
  disc_[k] = 0;
}

bool PlatformAgent::limit_reached() {
  // The token numbers the checks of the whole run (every check takes the next id).
  const bool budget =
      rt_.improve.spent(rt_.cfg.improve, rt_.messages_sent(), rt_.sim.now(), tok_.next_check - 1);
  if (!budget && (rt_.cfg.max_checks == 0 || tok_.next_check - 1 < rt_.cfg.max_checks))
    return false;
  tok_.limit = true;
  return true;
}

bool PlatformAgent::try_insert(int k, int pos) {
  if (limit_reached()) return false;
  acquire(k);
  bool loose = false;
  if (pos >= 0) {
    // The path of the timeline as it is (rebuild_chain(&after) replaces whatever chain the store
    // holds, so this one need not be stored first).
    ChainPath before, after;
    const bool before_ok = chain_path(&before);
    if (before_ok && rt_.cfg.quick_trials && !rt_.cfg.audit_prerefusals) {
      const QuickTrial q = quick_trial(k, pos, before);
      if (q != QuickTrial::kUnknown) {
        // What the walk below and put_back leave: the chain as it was, touched again.
        if (q == QuickTrial::kRefused) ++rt_.stats.prerefused;
        ++rt_.stats.quick_trials;
        store_.touch_chain();
        tok_.owner[k] = -1;
        return false;
      }
    }
    // k goes in at connected index pos: the estimates from there on are taken out, so that
    // putting the timeline back without k needs none of them again (an entry's estimate
    // depends only on the entries before it).
    const std::size_t cut = std::min(static_cast<std::size_t>(pos), est_prefix_.size());
    std::vector<std::pair<int, vehicles::ActionEstimate>> tail(
        std::make_move_iterator(est_prefix_.begin() + static_cast<std::ptrdiff_t>(cut)),
        std::make_move_iterator(est_prefix_.end()));
    est_prefix_.resize(cut);
    insert_at_position(k, pos);
    const auto put_back = [&] {
      tl_.erase(std::find(tl_.begin(), tl_.end(), k));
      TSTSIM_DEMAND(est_prefix_.size() >= cut);  // the walk with k kept the entries before it
      est_prefix_.resize(cut);
      for (auto& e : tail) est_prefix_.push_back(std::move(e));
      (void)rebuild_chain(nullptr);
      tok_.owner[k] = -1;
    };
    if (!rebuild_chain(&after)) {
      put_back();
      return false;
    }
    if (refused_by_precedence(k, after)) {
      ++rt_.stats.prerefused;
      if (!rt_.cfg.audit_prerefusals) {
        put_back();
        return false;
      }
      rt_.audit_prerefused = true;  // the check runs: a test asserts it fails
    }
    loose = loosened(before, after);
    if (before.steps.size() > 1)
      ++(loose ? rt_.stats.replaced_not_implied : rt_.stats.replaced_implied);
  }
  post_constraints(k);
  if (loose) tok_.dirty = true;
  // The check about to run starts from the labels check `base` started from.
  const std::uint32_t base = !tok_.dirty && tok_.restore != 0 ? tok_.restore : tok_.next_check;
  last_insert_ = {k, tok_.next_check, base, tok_.dirty, false};
  last_insert_.ok = run_check(anchors_of(k));
  if (last_insert_.ok) return true;
  undo_insert(k);
  return false;
}

void PlatformAgent::undo_insert(int k) {
  retract(k);
  auto it = std::find(tl_.begin(), tl_.end(), k);
  if (it != tl_.end()) {
    tl_.erase(it);
    (void)rebuild_chain(nullptr);
  }
  tok_.owner[k] = -1;
  // Nothing but k's insertion changed the network since its check began (no other check ran,
  // the token is as that check left it): the network is again the one that check began with,
  // whose labels were then exact (it did not start from scratch), so the next check goes
  // back to them instead of starting from scratch (docs/delegation.md, consistency check).
  const LastInsert li = last_insert_;
  const bool undone =
      li.node == k && !li.from_scratch && tok_.next_check == li.check + 1 && tok_.dirty == !li.ok;
  last_insert_ = LastInsert{};
  tok_.dirty = !undone;
  tok_.restore = undone ? li.base : 0;
}

bool PlatformAgent::take_composite(int k, bool trial) {
  if (limit_reached()) return false;
  acquire(k);
  post_constraints(k);
  const bool ok = run_check(anchors_of(k));
  if (!ok || trial) undo_composite(k);
  return ok;
}

void PlatformAgent::undo_composite(int k) {
  retract(k);
  tok_.owner[k] = -1;
  tok_.dirty = true;
}

void PlatformAgent::post_constraint(int k, const TConstraint& c) {
  for (int other : {c.n0, c.n1})
    if (other >= 0 && tok_.owner[other] < 0) return;  // posted when `other` is allocated
  const int store_pid = c.to == kOriginVar ? owner_of_var(c.from) : owner_of_var(c.to);
  const int from_owner = owner_of_var(c.from);
  TSTSIM_DEMAND(store_pid >= 0);
  if (store_pid == pid_) {
    (void)store_.add(c, from_owner);
  } else {
    // Sent with my next check message (every holder takes part in a check from scratch).
    check_.post(store_pid, c, from_owner);
    posted_to_[k].insert(store_pid);
  }
}

void PlatformAgent::post_constraints(int k) {
  const Problem& pb = rt_.pb;
  for (int id : pb.tcs_of[k]) post_constraint(k, pb.tcs[id]);
  for (int id : extra_of_[k]) post_constraint(k, extra_[id]);
  if (k == 0) store_root_deadline();
}

void PlatformAgent::adopt_posted(const TConstraint& c) {
  const int k = std::max(c.n0, c.n1);
  if (k < 0) return;
  for (int node : {c.n0, c.n1})
    if (node >= 0 && tok_.owner[node] < 0) return;  // posted when `node` is allocated
  const int store_pid = c.to == kOriginVar ? owner_of_var(c.from) : owner_of_var(c.to);
  TSTSIM_DEMAND(store_pid >= 0);
  if (store_pid == pid_) (void)store_.add(c, owner_of_var(c.from));
  if (tok_.owner[k] == pid_ && store_pid != pid_) posted_to_[k].insert(store_pid);
}

void PlatformAgent::store_root_deadline() {
  // te(root) <= D, stored by the root's owner and tagged with the root (dropped with it).
  if (root_deadline_sid_ >= 0) store_.kill(root_deadline_sid_);
  root_deadline_sid_ = -1;
  if (!deadline_ || tok_.owner[0] != pid_) return;
  root_deadline_sid_ = store_.add({kOriginVar, rt_.pb.var_te(0), *deadline_, 0, -1}, -1);
}

void PlatformAgent::drop_pending(int node) { (void)check_.drop_posts(node); }

void PlatformAgent::retract(int k) {
  store_.drop_tagged(k);
  // k's posts still waiting for a platform never reached its store (its check failed before
  // sending them): while improving, no retract goes there (docs/delegation.md, Improve).
  const std::set<int> unsent = check_.drop_posts(k);
  auto it = posted_to_.find(k);
  if (it == posted_to_.end()) return;
  std::vector<std::uint32_t> convs;
  for (int p : it->second) {
    if (improving() && unsent.count(p) != 0) continue;
    Msg m;
    m.perf = Perf::kRetract;
    m.node = k;
    put_node_change(m, {{k}, {}});
    convs.push_back(send_request(p, m));
  }
  posted_to_.erase(it);
  (void)wait_replies(convs);
}

}  // namespace tstsim::delegation::detail
