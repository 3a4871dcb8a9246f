#include "delegation/platform_agent.h"

#include <algorithm>
#include <utility>

#include "common/error.h"
#include "delegation/runtime.h"

namespace tstsim::delegation::detail {

using wire::Msg;
using wire::Perf;
using namespace wire::qualifier;  // NOLINT(google-build-using-namespace): Msg::sub codes

namespace {

/// The allocated nodes of the sub-tree at `root` (pre-order).
std::vector<int> subtree_allocated(const Problem& pb, const wire::Token& t, int root) {
  std::vector<int> out;
  for (int i = root; i < pb.end[root]; ++i)
    if (t.owner[i] >= 0) out.push_back(i);
  return out;
}

}  // namespace

void PlatformAgent::backtrack_from(int k, int failed) {
  ++rt_.stats.backtracks;
  tok_.pruned = true;
  int j = k - 1;
  while (j >= 0 && !rt_.pb.decision(j)) --j;
  if (j < 0) {
    global_failure(failed, k);  // k, the first decision, is exhausted
    return;
  }
  resolve_to(j, failed);
}

void PlatformAgent::dead_end(int k) {
  tok_.pruned = true;
  if (stop_if_lost()) return;
  if (k == 0) {
    global_failure(0, 0);
    return;
  }
  if (!backjumping()) {
    backtrack_from(k, k);
    return;
  }
  search_upwards(k, rt_.pb.parent[k], k);
}

void PlatformAgent::apply_change(Perf perf, const std::vector<int>& nodes) {
  bool timeline_changed = false;
  for (int i : nodes) {
    const bool mine = std::find(tl_.begin(), tl_.end(), i) != tl_.end();
    if (perf == Perf::kRetract) {
      store_.drop_tagged(i);
    } else if (perf == Perf::kDisconnect || perf == Perf::kReconnect) {
      disc_[i] = tok_.disc[i] = perf == Perf::kDisconnect ? 1 : 0;
      timeline_changed |= mine;
    } else {
      TSTSIM_DEMAND(perf == Perf::kRemove);
      store_.drop_tagged(i);
      drop_pending(i);
      disc_[i] = tok_.disc[i] = 0;
      tok_.owner[i] = -1;
      decisions_.erase(i);
      prim_.erase(i);
      coalition_.decisions.erase(i);
      posted_to_.erase(i);
      if (mine) {
        tl_.erase(std::find(tl_.begin(), tl_.end(), i));
        timeline_changed = true;
      }
    }
  }
  if (timeline_changed) (void)rebuild_chain(nullptr);
}

void PlatformAgent::change(Perf perf, const std::vector<int>& nodes) {
  if (nodes.empty()) return;
  // Apply locally.
  Msg m;
  m.perf = perf;
  put_node_change(m, {nodes, {}});
  apply_change(perf, nodes);
  tok_.dirty = true;
  std::vector<std::uint32_t> convs;
  std::vector<int> to(tok_.team.begin(), tok_.team.end());
  for (const std::vector<int>& who : rt_.pb.fixed_members)  // a pinned member outside the team
    for (int p : who)
      if (std::find(to.begin(), to.end(), p) == to.end()) to.push_back(p);
  for (int p : to)
    if (p != pid_) convs.push_back(send_request(p, m));
  (void)wait_replies(convs);
}

bool PlatformAgent::activation(int F) {
  const int a = allocator_of(F);
  if (a == pid_) return activation_trial(F);
  Msg q = with_token(Perf::kActivation, 0, F);
  Msg r = call(a, std::move(q));
  take_token_back(r);
  return r.perf == Perf::kAllocationSucceeded;
}

bool PlatformAgent::activation_trial(int F) {
  if (!rt_.pb.primitive[F]) return take_composite(F, true);
  if (rt_.pb.coalition(F)) return coalition_trial(F);  // coalition.cpp
  for (int c : candidates(F)) {
    if (lost()) return false;  // the search abandons the round
    if (cfp_primitive(c, F, true)) return true;
  }
  return false;
}

void PlatformAgent::search_upwards(int F, int M, int b) {
  const Problem& pb = rt_.pb;
  while (true) {
    TSTSIM_DEMAND(tok_.owner[M] == pid_);
    if (stop_if_lost()) return;
    const std::vector<int> chunk = allocated_in(M + 1, b);
    if (!chunk.empty()) {
      change(Perf::kDisconnect, chunk);
      if (stop_if_lost()) return;
      const bool ok = activation(F);
      if (stop_if_lost()) return;
      if (ok) {
        search_downwards(F, M, b);
        return;
      }
    }
    if (M == 0) {
      global_failure(F, 0);  // everything before F disconnected, and still F fits nowhere
      return;
    }
    const int a = allocator_of(M);
    if (a != pid_) {
      Msg q = with_token(Perf::kBackjumpSearch, kSubSU, pb.parent[M]);
      q.a = F;
      q.b = M;
      if (!send_token(a, q)) (void)stop_if_lost();
      return;
    }
    b = M;
    M = pb.parent[M];
  }
}

void PlatformAgent::search_downwards(int F, int M, int b) {
  const Problem& pb = rt_.pb;
  std::vector<int> branches;
  for (int c : pb.children[M])
    if (c > M && c < b && tok_.owner[c] >= 0) branches.push_back(c);
  TSTSIM_DEMAND(!branches.empty());
  int i = static_cast<int>(branches.size()) - 1;
  {
    std::vector<int> rec;
    for (int j = 0; j < i; ++j)
      for (int x : subtree_allocated(pb, tok_, branches[j])) rec.push_back(x);
    change(Perf::kReconnect, rec);
  }
  while (i >= 1) {
    if (stop_if_lost()) return;
    const bool ok = activation(F);
    if (stop_if_lost()) return;
    if (ok) break;
    change(Perf::kDisconnect, subtree_allocated(pb, tok_, branches[i - 1]));
    if (stop_if_lost()) return;
    --i;
  }
  if (stop_if_lost()) return;
  const int B = branches[i];
  if (pb.primitive[B]) {
    resolve_culprit(B, F, M);
    return;
  }
  if (tok_.owner[B] == pid_) {
    search_downwards_into(F, B);
    return;
  }
  Msg q = with_token(Perf::kBackjumpSearch, kSubSD, B);
  q.a = F;
  if (!send_token(tok_.owner[B], q)) (void)stop_if_lost();
}

void PlatformAgent::search_downwards_into(int F, int T) {
  const Problem& pb = rt_.pb;
  while (true) {
    TSTSIM_DEMAND(tok_.owner[T] == pid_);
    std::vector<int> kids;
    for (int c : pb.children[T])
      if (tok_.owner[c] >= 0) kids.push_back(c);
    int i = static_cast<int>(kids.size()) - 1;
    std::vector<int> rec{T};
    for (int j = 0; j < i; ++j)
      for (int x : subtree_allocated(pb, tok_, kids[j])) rec.push_back(x);
    change(Perf::kReconnect, rec);
    int found = -1;
    while (i >= 0) {
      if (stop_if_lost()) return;
      const bool ok = activation(F);
      if (stop_if_lost()) return;
      if (ok) {
        found = kids[i];
        break;
      }
      if (i == 0) break;
      change(Perf::kDisconnect, subtree_allocated(pb, tok_, kids[i - 1]));
      if (stop_if_lost()) return;
      --i;
    }
    if (found < 0) {  // T alone already rules the failure point out
      resolve_culprit(T, F, T);
      return;
    }
    if (pb.primitive[found]) {
      resolve_culprit(found, F, T);
      return;
    }
    if (tok_.owner[found] != pid_) {
      Msg q = with_token(Perf::kBackjumpSearch, kSubSD, found);
      q.a = F;
      if (!send_token(tok_.owner[found], q)) (void)stop_if_lost();
      return;
    }
    T = found;
  }
}

void PlatformAgent::resolve_culprit(int c, int F, int level) {
  int j = c;
  while (j >= 0 && !rt_.pb.decision(j)) --j;
  if (j < 0) {
    global_failure(F, level);  // no decision to change before the culprit
    return;
  }
  ++rt_.stats.backjumps;
  for (int i = j + 1; i < F; ++i)
    if (rt_.pb.decision(i) && tok_.owner[i] >= 0) ++rt_.stats.skipped;
  resolve_to(j, F);
}

void PlatformAgent::resolve_to(int j, int failed) {
  change(Perf::kRemove, allocated_in(j + 1, rt_.pb.n));
  if (stop_if_lost()) return;
  std::vector<int> rec;
  for (int i = 0; i <= j; ++i)
    if (tok_.owner[i] >= 0 && tok_.disc[i]) rec.push_back(i);
  change(Perf::kReconnect, rec);
  if (stop_if_lost()) return;
  const int a = allocator_of(j);
  Msg q = with_token(Perf::kRejectProposal, kSubResume, j);
  q.a = failed;
  if (a == pid_) {
    // Through the request queue rather than a call, so that the stack unwinds after every
    // backtrack: a long search would otherwise nest one chain of frames per dead end.
    rt_.enqueue_next(id_, id_, std::move(q));
    return;
  }
  if (!send_token(a, q)) (void)stop_if_lost();
}

void PlatformAgent::global_failure(int failed, int level) {
  change(Perf::kRemove, allocated_in(0, rt_.pb.n));
  if (stop_if_lost()) return;  // the proof may rest on a platform that did not answer
  Msg r = with_token(Perf::kRefuse, kSubFinal, 0);
  r.a = failed;
  r.b = level;
  (void)send_token(rt_.mission_operator, r);
}

}  // namespace tstsim::delegation::detail
