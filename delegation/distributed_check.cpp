#include "delegation/distributed_check.h"

#include <algorithm>
#include <set>

#include "common/error.h"

namespace tstsim::delegation::detail {

using wire::Msg;
using wire::Perf;
using wire::qualifier::kSubFailedAck;
using wire::qualifier::kSubReset;

DistributedCheck::DistributedCheck(int self, int hop_bound, ConstraintStore& store,
                                   CheckPorts ports)
    : self_(self),
      hop_bound_(hop_bound),
      store_(store),
      ports_(std::move(ports)),
      vars_(store.num_vars()) {}

void DistributedCheck::push(int v) {
  if (!vars_[v].in_queue) {
    vars_[v].in_queue = true;
    queue_.push_back(v);
  }
}

void DistributedCheck::relax_local(int v, std::int64_t cand, int h, std::uint32_t t) {
  Var& x = vars_[v];
  if (cand <= x.lb) return;
  // The chain behind `cand` left anchor v with v's label then, a value at most its label (labels
  // only rise during a check), and comes back above it: the constraints it went along form
  // a cycle of positive weight in lower-bound form, a negative cycle (docs/delegation.md).
  if ((t & anchor_bit(v)) != 0) {
    ++anchor_proofs_;
    fail();
    return;
  }
  ++raises_;
  if (journal_id_ != 0 && x.journal_stamp != cs_.id) {
    x.journal_stamp = cs_.id;
    journal_.push_back({v, x.lb});
  }
  x.lb = cand;
  x.hops = h;
  x.tag = t;
  x.hop_stamp = cs_.id;
  if (h > hop_bound_) {
    fail();
    return;
  }
  push(v);
}

void DistributedCheck::apply_touched() {
  store_.visit_touched([this](const Stored& c) {
    if (!store_.active(c)) return true;
    if (c.to == kOriginVar)
      relax_local(c.from, -c.w, 1, 0);
    else
      push(c.to);
    return !cs_.failed;
  });
  store_.clear_touched();
}

void DistributedCheck::reset_labels() {
  clear_labels();
  for (int v = 0; v < store_.num_vars(); ++v)
    if (store_.has_into(v)) push(v);
  store_.visit_floors([this](const Stored& c) {
    if (store_.active(c)) relax_local(c.from, -c.w, 1, 0);
  });
  store_.clear_touched();
}

void DistributedCheck::propagate() {
  std::size_t head = 0;
  while (head < queue_.size() && !cs_.failed) {
    const int v = queue_[head++];
    vars_[v].in_queue = false;
    const int h = hops(v) + 1;
    const std::uint32_t t = tag(v) | anchor_bit(v);  // the chain now leaves v too
    store_.visit_into(v, [&](const StoredEdge& c) {  // live entries: active() is connected()
      if (!store_.connected(c)) return true;
      const std::int64_t cand = vars_[v].lb - c.w;
      if (c.from == kOriginVar) {
        if (cand > 0) {
          fail();
          return false;
        }
      } else if (c.from_owner == self_) {
        if (cand <= vars_[c.from].lb) return true;  // relax_local's first test, inline
        relax_local(c.from, cand, h, t);
        if (cs_.failed) return false;
      } else {
        auto& slot = out_[c.from_owner];
        auto it = slot.find(c.from);
        if (it == slot.end() || it->second.cand < cand) slot[c.from] = {cand, h, t};
      }
      return true;
    });
  }
  for (int v : queue_) vars_[v].in_queue = false;
  queue_.clear();
}

void DistributedCheck::fail() {
  if (cs_.failed) return;
  cs_.failed = true;
  out_.clear();
  release_watches();
  if (cs_.is_initiator) {
    cs_.done = true;
    return;
  }
  // The initiator learns it directly, with the platforms found unreachable (if that was why).
  std::vector<std::int64_t> why = ports_.unreachable_platforms();
  Msg m;
  m.perf = Perf::kInconsistent;
  m.value = cs_.id;
  m.ints = why;
  if (ports_.send(cs_.initiator, m)) return;
  // The initiator cannot be reached from here: the parent passes the failure on towards it.
  if (cs_.engaged) {
    Msg a;
    a.perf = Perf::kCheckAck;
    a.sub = kSubFailedAck;
    a.value = cs_.id;
    a.ints = std::move(why);
    (void)ports_.send(cs_.parent, a);
  }
}

void DistributedCheck::release_watches() {
  for (const auto& [p, count] : cs_.pending)
    if (count > 0) ports_.watch(p, -1);
  cs_.pending.clear();
}

void DistributedCheck::flush() {
  if (cs_.failed) {
    // Pending posts stay: they are part of the network until their node is retracted or
    // removed (drop_posts), and go out with this platform's next check message.
    out_.clear();
    return;
  }
  std::set<int> dests;
  for (auto& [p, v] : out_) dests.insert(p);
  for (auto& [p, v] : posts_) dests.insert(p);
  bool unsent = false;
  for (int p : dests) {
    Msg m;
    const bool empty = (out_.count(p) == 0 || out_[p].empty()) && posts_.count(p) == 0;
    m.perf = empty ? Perf::kCheckReset : Perf::kValues;
    m.sub = cs_.reset ? kSubReset : 0;
    m.value = cs_.id;
    m.a = cs_.initiator;
    if (cs_.restore != 0) m.node = static_cast<std::int32_t>(cs_.restore);  // b: the posts
    CheckPayload payload;
    auto pp = posts_.find(p);
    if (pp != posts_.end()) payload.posts = pp->second;
    auto ov = out_.find(p);
    if (ov != out_.end())
      for (auto& [var, o] : ov->second) payload.labels.push_back({var, o.cand, o.hops, o.tag});
    put_check_payload(m, payload);
    if (!ports_.send(p, m)) {
      unsent = true;  // p is unreachable; its posts wait with their node
      continue;
    }
    if (pp != posts_.end()) posts_.erase(pp);
    ++cs_.deficit;
    if (++cs_.pending[p] == 1) ports_.watch(p, +1);
  }
  out_.clear();
  if (unsent) fail();
}

void DistributedCheck::begin(std::uint32_t id, int initiator, bool reset, std::uint32_t restore) {
  release_watches();
  // Undoing check `restore` here: its constraints are gone, so the labels go back to what
  // they were at its start (a consistent state of the network as it is again now). A platform
  // whose journal belongs to another check took part neither in `restore` nor in a restore of
  // it since: its labels are still those of that start, and its older journal must not be
  // replayed later (it would lower labels below the earliest times: found by the allocator's
  // oracle test, seed 5).
  if (!reset && restore != 0 && journal_id_ == restore)
    for (const auto& [v, old] : journal_) vars_[v].lb = old;
  journal_.clear();
  // A restoring check starts from the same labels as the one it restores: it keeps that id as
  // the journal's, so a later restore of the same state finds it (also on a platform whose
  // messages of this check were overtaken by that later restore's).
  journal_id_ = reset ? 0 : (restore != 0 ? restore : id);
  cs_ = CheckState{};
  cs_.id = id;
  cs_.initiator = initiator;
  cs_.reset = reset;
  cs_.restore = reset ? 0 : restore;
  cs_.is_initiator = initiator == self_;
  if (reset) reset_labels();
}

void DistributedCheck::initiate(std::uint32_t id, bool reset, std::uint32_t restore,
                                const std::vector<int>& holders, const std::vector<int>& anchors) {
  begin(id, self_, reset, restore);
  int bit = 0;
  for (int v : anchors) {
    if (bit == kMaxAnchors) break;  // the rest is left to the hop bound
    if (v == kOriginVar || vars_[v].anchor_stamp == id) continue;
    vars_[v].anchor_stamp = id;
    vars_[v].anchor_bit = static_cast<std::uint8_t>(1U << bit++);
  }
  apply_touched();
  propagate();
  if ((reset || cs_.restore != 0) && !cs_.failed)
    for (int p : holders) out_[p];  // every holder restarts from scratch, or undoes `restore`
  flush();
  if (cs_.deficit == 0) cs_.done = true;
}

void DistributedCheck::on_values(int from, const Msg& m) {
  const auto id = static_cast<std::uint32_t>(m.value);
  if (id > cs_.id)
    begin(id, m.a, (m.sub & kSubReset) != 0, m.node > 0 ? static_cast<std::uint32_t>(m.node) : 0U);
  // Posted constraints are stored whatever the check: a stale message of an abandoned check,
  // or a check that already failed here. They stay until their node is retracted or removed,
  // which the poster says after this message on the same (in-order) link.
  const CheckPayload payload = read_check_payload(m);
  for (const PostedConstraint& x : payload.posts) (void)store_.add(x.c, x.from_owner);
  if (id < cs_.id || cs_.failed) return;  // a stale message, or a check that failed here
  const bool first = !cs_.engaged && !cs_.is_initiator;
  if (first) {
    cs_.engaged = true;
    cs_.parent = from;
  }
  apply_touched();
  for (const LabelUpdate& l : payload.labels) {
    if (cs_.failed) break;
    relax_local(l.var, l.lb, l.hops, l.tag);
  }
  propagate();
  flush();
  if (!first && !cs_.failed) {
    Msg a;
    a.perf = Perf::kCheckAck;
    a.value = cs_.id;
    if (!ports_.send(from, a)) fail();
  }
  maybe_release();
}

void DistributedCheck::on_ack(int from, const Msg& m) {
  if (static_cast<std::uint32_t>(m.value) != cs_.id) return;
  for (auto p : m.ints) ports_.peer_unreachable(static_cast<int>(p));  // a failed part's reason
  if (cs_.failed) return;
  // One acknowledgement per message of this check sent to `from` (exactly-once delivery and
  // check ids never reused in a run).
  auto it = cs_.pending.find(from);
  TSTSIM_DEMAND(it != cs_.pending.end() && it->second > 0);
  if (--it->second == 0) {
    cs_.pending.erase(it);
    ports_.watch(from, -1);
  }
  --cs_.deficit;
  TSTSIM_DEMAND(cs_.deficit >= 0);
  if (m.sub == kSubFailedAck) {  // `from` could not tell the initiator itself
    fail();
    return;
  }
  if (cs_.is_initiator) {
    if (cs_.deficit == 0) cs_.done = true;
    return;
  }
  maybe_release();
}

void DistributedCheck::on_inconsistent(const Msg& m) {
  if (cs_.is_initiator && m.value == cs_.id && !cs_.done) {
    cs_.failed = true;
    cs_.done = true;
    release_watches();
  }
}

void DistributedCheck::on_peer_lost(int peer) {
  if (!cs_.done && !cs_.failed && (cs_.is_initiator || cs_.engaged)) {
    const auto it = cs_.pending.find(peer);
    if ((it != cs_.pending.end() && it->second > 0) || (cs_.engaged && cs_.parent == peer) ||
        cs_.initiator == peer)
      fail();
  }
}

void DistributedCheck::maybe_release() {
  if (cs_.failed || cs_.is_initiator || !cs_.engaged || cs_.deficit != 0) return;
  cs_.engaged = false;
  Msg a;
  a.perf = Perf::kCheckAck;
  a.value = cs_.id;
  if (!ports_.send(cs_.parent, a)) fail();
}

std::set<int> DistributedCheck::drop_posts(int node) {
  std::set<int> dropped;
  for (auto it = posts_.begin(); it != posts_.end();) {
    auto& v = it->second;
    const std::size_t before = v.size();
    v.erase(std::remove_if(
                v.begin(), v.end(),
                [node](const PostedConstraint& p) { return p.c.n0 == node || p.c.n1 == node; }),
            v.end());
    if (v.size() != before) dropped.insert(it->first);
    it = v.empty() ? posts_.erase(it) : std::next(it);
  }
  return dropped;
}

}  // namespace tstsim::delegation::detail
