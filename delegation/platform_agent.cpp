#include "delegation/platform_agent.h"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <utility>

#include "common/error.h"
#include "delegation/runtime.h"

namespace tstsim::delegation::detail {

using wire::Msg;
using wire::Perf;
using namespace wire::qualifier;  // NOLINT(google-build-using-namespace): Msg::sub codes

PlatformAgent::PlatformAgent(Runtime& rt, int pid, const TeamMember& member)
    : RpcAgent(rt, pid, member.model.name),
      pid_(pid),
      member_(member),
      costs_(rt.cost.for_platform(member_.model, rt.pb.request)),
      rng_(des::RandomStream::derive(rt.cfg.seed, "delegation/" + member.model.name)),
      store_(rt.pb.num_vars(), disc_),
      check_(pid, rt.hop_bound, store_, check_ports()) {
  disc_.assign(rt.pb.n, 0);
  extra_of_.assign(rt.pb.n, {});
  tok_.owner.assign(rt.pb.n, -1);
  tok_.disc.assign(rt.pb.n, 0);
  tok_.hint_pid.assign(rt.pb.n, -1);
  tok_.hint_pos.assign(rt.pb.n, -1);
}

bool PlatformAgent::is_request(const Msg& m) const {
  switch (m.perf) {
    case Perf::kCfp:
    case Perf::kPropose:
    case Perf::kRefuse:
    case Perf::kRejectProposal:
    case Perf::kActivation:
    case Perf::kBackjumpSearch:
      return true;
    default:
      return false;
  }
}

Msg PlatformAgent::with_token(Perf perf, std::uint8_t sub, int node) {
  sync_unreachable();
  Msg m;
  m.perf = perf;
  m.sub = sub;
  m.node = node;
  m.has_token = true;
  m.token = tok_;
  return m;
}

void PlatformAgent::adopt(const wire::Token& t) {
  tok_ = t;
  for (int i = 0; i < rt_.pb.n; ++i) disc_[i] = t.disc[i];
  sync_unreachable();
}

void PlatformAgent::sync_unreachable() {
  auto& u = tok_.unreachable;
  for (int p : unreachable_peers())
    if (p < rt_.pb.num_platforms && std::find(u.begin(), u.end(), p) == u.end())
      u.push_back(static_cast<std::int16_t>(p));
  std::sort(u.begin(), u.end());
  for (const std::int16_t p : std::vector<std::int16_t>(u))
    if (p != pid_ && !unreachable(p)) peer_unreachable(p);
}

void PlatformAgent::token_reply_lost() {
  // The peer may have run checks with ids past the token's before it fell silent.
  tok_.next_check += kCheckIdGap;
  sync_unreachable();
}

void PlatformAgent::take_token_back(const Msg& reply) {
  if (reply.has_token)
    adopt(reply.token);
  else
    token_reply_lost();
}

bool PlatformAgent::stale() const { return tok_.round < alive_from_; }

bool PlatformAgent::lost() {
  if (stale()) return true;  // this round was abandoned meanwhile
  sync_unreachable();
  for (const std::int16_t p : tok_.unreachable) {
    if (std::find(tok_.team.begin(), tok_.team.end(), p) != tok_.team.end()) return true;
    if (std::find(tok_.owner.begin(), tok_.owner.end(), p) != tok_.owner.end()) return true;
  }
  return false;
}

bool PlatformAgent::stop_if_lost() {
  if (!lost()) return false;
  if (!stale()) abandon();  // a stale step just stops: someone abandoned its round already
  return true;
}

void PlatformAgent::abandon() {
  // Every node goes, on every platform this one can reach (pinned holders outside the team
  // included), and they learn who is unreachable: from then on nobody listens to those, so
  // nothing they still send can touch the next round.
  const Problem& pb = rt_.pb;
  sync_unreachable();
  std::vector<int> all(pb.n);
  std::iota(all.begin(), all.end(), 0);
  Msg m;
  m.perf = Perf::kRemove;
  put_node_change(m, {all, {tok_.unreachable.begin(), tok_.unreachable.end()}});
  m.value = tok_.round + 1;  // rounds before this one are over
  alive_from_ = std::max(alive_from_, tok_.round + 1);
  apply_change(Perf::kRemove, all);
  tok_.dirty = true;
  std::vector<std::uint32_t> convs;
  for (int p = 0; p < pb.num_platforms; ++p)
    if (p != pid_ && !unreachable(p)) convs.push_back(send_request(p, m));
  (void)wait_replies(convs);
  tok_.next_check += kCheckIdGap;
  (void)send_token(rt_.mission_operator, with_token(Perf::kRefuse, kSubAbandon, 0));
}

void PlatformAgent::on_unreachable(int peer) {
  // A check that awaits the peer (or reports to it) cannot end normally: it fails here.
  check_.on_peer_lost(peer);
  // The search token handed to the peer may not have arrived: this platform takes the search
  // back and abandons the round (queued: it waits for replies).
  if (token_lost(peer)) {
    token_back();
    Msg m;
    m.perf = Perf::kUnreachable;
    m.a = peer;
    m.value = tok_.round;  // the round to abandon (if nothing newer came meanwhile)
    rt_.enqueue(id_, id_, std::move(m));
  }
}

bool PlatformAgent::capable(int k) const {
  for (const auto& c : rt_.pb.caps[k])
    if (!member_.model.has(c)) return false;
  return true;
}

int PlatformAgent::allocator_of(int k) const {
  const int p = rt_.pb.parent[k];
  if (p < 0) return rt_.mission_operator;
  return tok_.owner[p];
}

std::vector<int> PlatformAgent::allocated_in(int lo, int hi) const {
  std::vector<int> out;
  for (int i = std::max(lo, 0); i < std::min(hi, rt_.pb.n); ++i)
    if (tok_.owner[i] >= 0) out.push_back(i);
  return out;
}

int PlatformAgent::owner_of_var(int v) const {
  if (v == kOriginVar) return -1;
  const int node = rt_.pb.node_of_var(v);
  if (node >= 0) return tok_.owner[node];
  return rt_.pb.platform_of_var(v);
}

void PlatformAgent::collect_active(const wire::Token& view, std::vector<Stored>& out) const {
  const auto keep = [&](const Stored& c) {
    if (c.dead) return;
    bool ok = true;
    for (int t : {c.tag0, c.tag1})
      if (t >= 0 && (view.owner[t] < 0 || view.disc[t])) ok = false;
    if (ok) out.push_back(c);
  };
  for (const Stored& c : store_.all()) keep(c);
  for (const Stored& c : store_.chain()) keep(c);
}

// ------------------------------------------------------------------------------------------
// Messages handled at once

void PlatformAgent::handle_now(int from, Msg&& m) {
  const Problem& pb = rt_.pb;
  switch (m.perf) {
    case Perf::kValues:
    case Perf::kCheckReset:
      on_check_message(from, m);
      return;
    case Perf::kCheckAck:
      check_.on_ack(from, m);
      return;
    case Perf::kInconsistent:
      // ints: platforms the sender found unreachable (the reason it failed, if any).
      for (auto p : m.ints) peer_unreachable(static_cast<int>(p));
      check_.on_inconsistent(m);
      return;
    case Perf::kCfpBid: {
      Msg r;
      r.node = m.node;
      const int k = m.node;
      if (!capable(k)) {
        r.perf = Perf::kRefuseBid;
      } else if (!pb.primitive[k]) {
        r.perf = Perf::kBid;
        r.value = 0;
      } else {
        const std::optional<std::int64_t> bid = this->bid(k);
        r.perf = bid ? Perf::kBid : Perf::kRefuseBid;
        if (bid) r.value = *bid;
        if (bid && pb.coalition(k)) r.ints = {coalition_skills(k)};  // the covers it holds
      }
      reply(from, m, r);
      return;
    }
    case Perf::kQueryIf: {
      Msg r;
      r.node = m.node;
      r.perf = capable(m.node) ? Perf::kConfirm : Perf::kDisconfirm;
      reply(from, m, r);
      return;
    }
    case Perf::kRetract:
    case Perf::kDisconnect:
    case Perf::kReconnect:
    case Perf::kRemove: {
      if (m.perf == Perf::kRetract && m.sub == kSubMember) {  // a coalition member left
        kill_member_links(m.node, m.a);
        Msg r;
        r.perf = Perf::kChangeAck;
        reply(from, m, r);
        return;
      }
      // A remove of an abandoned round ends with the b platforms found unreachable.
      const NodeChange change = read_node_change(m);
      for (int p : change.unreachable) peer_unreachable(p);
      bool apply = true;
      if (m.perf == Perf::kRemove && m.b > 0) {
        // An abandoned round: the rounds before `value` are over. Once only: a second
        // abandon of the same round (two agents gave it up) must not touch the next one.
        const auto over = static_cast<std::uint32_t>(m.value);
        apply = over > alive_from_;
        alive_from_ = std::max(alive_from_, over);
      }
      if (apply) apply_change(m.perf, change.nodes);
      Msg r;
      r.perf = Perf::kChangeAck;
      reply(from, m, r);
      return;
    }
    case Perf::kInformConstraint: {
      // ints: 5 per operator constraint; when repairing in place with new ones (a & 2), then
      // the owner of every node as proposed, and b = how many were already in force.
      const bool in_place = (m.a & 2) != 0;
      const std::size_t n_extra_ints = m.ints.size() - (in_place ? pb.n : 0);
      if (in_place)
        for (int i = 0; i < pb.n; ++i)
          tok_.owner[i] = static_cast<std::int16_t>(m.ints[n_extra_ints + i]);
      set_extra(std::vector<std::int64_t>(
                    m.ints.begin(), m.ints.begin() + static_cast<std::ptrdiff_t>(n_extra_ints)),
                (m.a & 1) != 0 ? std::optional<std::int64_t>(m.value) : std::nullopt);
      if (in_place) {
        // The new constraints between allocated nodes go straight into their store owner's
        // store (every platform computes it from the owners the inform carries), so they are
        // in the network before any repair check, whatever the order of checks and failures.
        // The owner of the later node is their poster, as if that node had just been allocated:
        // it retracts them with the node.
        for (std::size_t id = static_cast<std::size_t>(m.b); id < extra_.size(); ++id)
          adopt_posted(extra_[id]);
      }
      Msg r;
      r.perf = Perf::kChangeAck;
      reply(from, m, r);
      return;
    }
    case Perf::kRequestSchedule: {
      Msg r;
      r.perf = Perf::kInformSchedule;
      put_schedule(r, schedule_report());
      reply(from, m, r);
      return;
    }
    case Perf::kInformJoin:
    case Perf::kInformWithdraw:
    case Perf::kAcceptProposal:
      return;
    default:
      std::fprintf(stderr, "unexpected %s at %s from %d conv %u\n",
                   std::string(wire::perf_name(m.perf)).c_str(), name_.c_str(), from, m.conv);
      TSTSIM_DEMAND_MSG(false, "platform agent: unexpected message");
  }
}

void PlatformAgent::set_extra(const std::vector<std::int64_t>& ints,
                              std::optional<std::int64_t> deadline) {
  extra_.clear();
  for (auto& v : extra_of_) v.clear();
  for (std::size_t i = 0; i + 5 <= ints.size(); i += 5) {
    TConstraint c{static_cast<int>(ints[i]), static_cast<int>(ints[i + 1]), ints[i + 2],
                  static_cast<int>(ints[i + 3]), static_cast<int>(ints[i + 4])};
    const int id = static_cast<int>(extra_.size());
    extra_.push_back(c);
    if (c.n0 >= 0) extra_of_[c.n0].push_back(id);
    if (c.n1 >= 0 && c.n1 != c.n0) extra_of_[c.n1].push_back(id);
  }
  if (deadline_sid_ >= 0) store_.kill(deadline_sid_);
  deadline_sid_ = -1;
  deadline_ = deadline;
  if (deadline) {
    deadline_sid_ = store_.add({kOriginVar, rt_.pb.var_done(pid_), *deadline, -1, -1}, -1);
  }
  store_root_deadline();
}

// ------------------------------------------------------------------------------------------
// Requests (run outside simulator events)

void PlatformAgent::handle_request(int from, Msg&& m) {
  if (m.perf == Perf::kUnreachable) {  // queued by on_unreachable: the token went astray
    if (static_cast<std::uint32_t>(m.value) == tok_.round && !stale()) abandon();
    return;
  }
  const int k = m.node;
  // Requests answered to the sender (remote procedure calls): when the round cannot go on,
  // they are refused at once with the token, which says who is unreachable.
  const bool rpc = (m.perf == Perf::kCfp && m.sub != kSubComposite) ||
                   (m.perf == Perf::kRejectProposal &&
                    (m.sub == kSubRetry || m.sub == kSubFinal || m.sub == kSubUndo)) ||
                   m.perf == Perf::kActivation;
  if (m.has_token && m.token.round < alive_from_) {
    // A step of an abandoned round: a call gets a refusal without token (its sender stops),
    // anything else is dropped.
    if (rpc) {
      Msg r;
      r.perf = m.perf == Perf::kActivation ? Perf::kAllocationFailed : Perf::kRefuse;
      r.node = k;
      reply(from, m, r);
    }
    return;
  }
  if (m.has_token) {
    adopt(m.token);
    token_back();
  }
  if (!rpc && stop_if_lost()) return;
  switch (m.perf) {
    case Perf::kCfp: {
      if (m.sub == kSubComposite) {
        if (take_composite(k, false)) {
          if (stop_if_lost()) return;
          forward(k + 1);
        } else {
          if (stop_if_lost()) return;
          Msg r = with_token(Perf::kRefuse, kSubFresh, k);
          if (!send_token(allocator_of(k), r)) (void)stop_if_lost();
        }
        return;
      }
      if (m.sub == kSubPrice) {  // rpc: a network bid's trial insertion (network_bid.cpp)
        const std::optional<std::int64_t> price = lost() ? std::nullopt : trial_makespan(k);
        Msg r = with_token(price ? Perf::kPropose : Perf::kRefuse, 0, k);
        if (price) r.value = *price;
        reply(from, m, r);
        return;
      }
      if (m.sub == kSubGroup) {  // rpc: a look-ahead's whole-group trial (lookahead.cpp)
        const std::optional<std::int64_t> price = lost() ? std::nullopt : group_trial(k);
        Msg r = with_token(price ? Perf::kPropose : Perf::kRefuse, 0, k);
        if (price) r.value = *price;
        reply(from, m, r);
        return;
      }
      // Primitive: rpc (a coalition node: this platform joins it, coalition.cpp).
      PrimState s;
      const bool trial = m.sub == kSubTrial;
      const bool ok = !lost() && (rt_.pb.coalition(k) ? contract_member(k, s, m.a - 1)
                                                      : contract_primitive(k, trial, s));
      Msg r = with_token(ok ? Perf::kPropose : Perf::kRefuse, 0, k);
      if (ok && rt_.pb.coalition(k)) r.a = s.positions[s.next - 1] + 1;  // where it joined
      if (ok && !trial) prim_[k] = std::move(s);
      reply(from, m, r);
      return;
    }
    case Perf::kRejectProposal: {
      if (m.sub == kSubRetry) {  // rpc: next position for primitive k
        auto it = prim_.find(k);
        TSTSIM_DEMAND(it != prim_.end());
        if (rt_.pb.coalition(k)) {
          undo_member(k);
        } else {
          undo_insert(k);
        }
        const bool ok = !lost() && (rt_.pb.coalition(k) ? contract_member(k, it->second)
                                                        : contract_primitive(k, false, it->second));
        Msg r = with_token(ok ? Perf::kPropose : Perf::kRefuse, 0, k);
        if (ok && rt_.pb.coalition(k)) r.a = it->second.positions[it->second.next - 1] + 1;
        if (!ok) prim_.erase(k);
        reply(from, m, r);
        return;
      }
      if (m.sub == kSubUndo) {  // rpc: leave coalition node k (coalition.cpp)
        undo_member(k);
        prim_.erase(k);
        reply(from, m, with_token(Perf::kRefuse, 0, k));
        return;
      }
      if (m.sub == kSubResume) {
        retry(k, false, m.a);
        return;
      }
      if (m.sub == kSubRepair) {
        on_repair_request(m);
        return;
      }
      if (m.sub == kSubRepairAt) {
        retry(k, true, k);
        return;
      }
      if (m.sub == kSubFinal) {  // operator rejects: drop everything
        change(Perf::kRemove, allocated_in(0, rt_.pb.n));
        Msg r;
        r.perf = Perf::kChangeAck;
        reply(from, m, r);
        return;
      }
      TSTSIM_DEMAND(false);
      return;
    }
    case Perf::kPropose: {  // a completed composite sub-TST (token transfer up)
      TSTSIM_DEMAND(m.sub == kSubUp);
      int next = 0;
      if (advance(rt_.pb.end[k], rt_.pb.parent[k], &next)) forward(next);
      return;
    }
    case Perf::kRefuse: {  // composite k could not be taken (token transfer up)
      dead_end(k);
      return;
    }
    case Perf::kActivation: {
      const bool ok = !lost() && activation_trial(k);
      reply(from, m, with_token(ok ? Perf::kAllocationSucceeded : Perf::kAllocationFailed, 0, k));
      return;
    }
    case Perf::kBackjumpSearch: {
      if (m.sub == kSubSU)
        search_upwards(m.a, k, m.b);
      else
        search_downwards_into(m.a, k);
      return;
    }
    default:
      TSTSIM_DEMAND_MSG(false, "platform agent: unexpected request");
  }
}

// ------------------------------------------------------------------------------------------
// Constraint store and checks (the check's algorithm: distributed_check.cpp)

ScheduleReport PlatformAgent::schedule_report() const {
  const Problem& pb = rt_.pb;
  ScheduleReport s;
  for (int i = 0; i < pb.n; ++i)
    if (tok_.owner[i] == pid_)
      s.times.push_back({i, check_.label(pb.var_ts(i)), check_.label(pb.var_te(i))});
  s.timeline = tl_;
  s.done = tl_.empty() ? -1 : check_.label(pb.var_done(pid_));
  return s;
}

CheckPorts PlatformAgent::check_ports() {
  CheckPorts ports;
  ports.send = [this](int to, const Msg& m) { return send(to, m); };
  ports.watch = [this](int peer, int delta) { rt_.watch(id_, peer, delta); };
  ports.unreachable_platforms = [this] {
    std::vector<std::int64_t> why;
    for (int p : unreachable_peers())
      if (p < rt_.pb.num_platforms) why.push_back(p);
    return why;
  };
  ports.peer_unreachable = [this](int peer) { peer_unreachable(peer); };
  return ports;
}

void PlatformAgent::compact() {
  const std::vector<int> remap = store_.compact();
  if (remap.empty()) return;
  if (deadline_sid_ >= 0) deadline_sid_ = remap[deadline_sid_];
  if (root_deadline_sid_ >= 0) root_deadline_sid_ = remap[root_deadline_sid_];
}

std::vector<int> PlatformAgent::anchors_of(int k) const {
  return {rt_.pb.var_ts(k), rt_.pb.var_te(k)};
}

bool PlatformAgent::run_check(const std::vector<int>& anchors) {
  ++rt_.stats.checks;
  compact();
  const bool reset = tok_.dirty;
  const std::uint32_t restore = reset ? 0 : tok_.restore;
  tok_.restore = 0;
  if (reset) ++rt_.stats.full_checks;
  if (restore != 0) ++rt_.stats.restored_checks;
  sync_unreachable();
  const std::uint32_t id = tok_.next_check++;
  std::vector<int> holders;  // from scratch or restoring: every holder takes part
  if (reset || restore != 0)
    for (int i = 0; i < rt_.pb.n; ++i) {
      const int p = tok_.owner[i];
      if (p >= 0 && p != pid_) holders.push_back(p);
    }
  // A coalition's members own no node of it (only their copies of its ts/te and their
  // completion), so the holders are not known from the owners: a check from scratch or a
  // restore goes to every team platform and to every member a repair pinned (in the team or
  // not: unavailable, out of radio contact). An incremental check reaches its holders by its
  // values, as without coalitions.
  if ((reset || restore != 0) && rt_.pb.has_coalitions()) {
    for (int p : tok_.team)
      if (p != pid_ && !unreachable(p)) holders.push_back(p);
    for (const std::vector<int>& who : rt_.pb.fixed_members)
      for (int p : who)
        if (p != pid_ && !unreachable(p)) holders.push_back(p);
  }
  check_.initiate(id, reset, restore, holders, anchors);
  rt_.wait_until([this] { return check_.done(); });
  check_.release_watches();
  const bool ok = !check_.failed();
  tok_.dirty = !ok;
  rt_.observe_check(tok_, ok);
  return ok;
}

void PlatformAgent::on_check_message(int from, const Msg& m) {
  if (check_.newer(m)) compact();
  check_.on_values(from, m);
}

}  // namespace tstsim::delegation::detail
