#include "delegation/operator_agent.h"

#include <algorithm>
#include <cstdio>
#include <utility>

#include "common/error.h"
#include "delegation/payload.h"
#include "delegation/platform_agent.h"
#include "delegation/runtime.h"

namespace tstsim::delegation::detail {

using wire::Msg;
using wire::Perf;
using namespace wire::qualifier;  // NOLINT(google-build-using-namespace): Msg::sub codes

OperatorAgent::OperatorAgent(Runtime& rt, int id, const OperatorSpec& spec,
                             std::vector<int> own_platforms)
    : RpcAgent(rt, id, spec.name),
      spec_(spec),
      own_(std::move(own_platforms)),
      rng_(des::RandomStream::derive(rt.cfg.seed, "delegation/" + spec.name)) {}

OperatorAgent::~OperatorAgent() { rt_.sim.cancel(patience_); }

bool OperatorAgent::is_request(const Msg& m) const {
  return m.perf == Perf::kPropose || m.perf == Perf::kRefuse || m.perf == Perf::kUnreachable;
}

void OperatorAgent::handle_now(int from, Msg&& m) {
  if (m.perf == Perf::kRequestBorrow) {
    Msg r;
    r.a = m.a;
    // Lent only if it is mine and not busy with another mission (given in the problem).
    const bool mine = std::find(own_.begin(), own_.end(), m.a) != own_.end();
    const bool avail =
        mine && m.a >= 0 && m.a < rt_.pb.num_platforms && rt_.pb.platform_available[m.a] != 0;
    r.perf = avail ? Perf::kAgreeBorrow : Perf::kRefuseBorrow;
    if (avail) own_.erase(std::find(own_.begin(), own_.end(), m.a));
    reply(from, m, r);
    return;
  }
  if (m.perf == Perf::kCfpBid || m.perf == Perf::kQueryIf) {
    Msg r;
    r.perf = m.perf == Perf::kCfpBid ? Perf::kRefuseBid : Perf::kDisconfirm;
    reply(from, m, r);
    return;
  }
}

void OperatorAgent::start(std::vector<int> initial_team) {
  team = std::move(initial_team);
  begin_round();
}

void OperatorAgent::watch_answer(int peer) {
  unwatch();
  watching_ = peer;
  rt_.watch(id_, peer, +1);
}

void OperatorAgent::unwatch() {
  if (watching_ >= 0) rt_.watch(id_, watching_, -1);
  watching_ = -1;
}

void OperatorAgent::begin_round() {
  const Problem& pb = rt_.pb;
  const auto drop_unreachable = [this] {
    team.erase(std::remove_if(team.begin(), team.end(),
                              [this](int p) { return unreachable_found.count(p) != 0; }),
               team.end());
  };
  drop_unreachable();
  wire::Token tok;
  tok.owner.assign(pb.n, -1);
  tok.disc.assign(pb.n, 0);
  tok.team.assign(team.begin(), team.end());
  round_team_ = team;
  extra_in_force_ = extra_;
  tok.hint_pid.assign(pb.n, -1);
  tok.hint_pos.assign(pb.n, -1);
  tok.dirty = true;
  tok.next_check = next_check_;
  tok.round = next_round_++;
  if (last_found_) {
    for (const auto& [p, line] : last_found_->timelines) {
      if (std::find(team.begin(), team.end(), p) == team.end()) continue;
      for (std::size_t a = 0; a < line.size(); ++a) {
        int before = 0;
        for (std::size_t b = 0; b < a; ++b) before += line[b] < line[a] ? 1 : 0;
        tok.hint_pid[line[a]] = static_cast<std::int16_t>(p);
        tok.hint_pos[line[a]] = static_cast<std::int16_t>(before);
      }
    }
    for (int i = 0; i < pb.n; ++i) {
      const int o = last_found_->owner[i];
      if (!pb.primitive[i] && o >= 0 && std::find(team.begin(), team.end(), o) != team.end())
        tok.hint_pid[i] = static_cast<std::int16_t>(o);
    }
  }
  // The root: an auction among the team (everyone bids 0 for a composite node).
  std::vector<int> order;
  if (rt_.cfg.strategy == Strategy::kRandom) {
    order = team;
    for (std::size_t i = order.size(); i > 1; --i) {
      const auto j =
          static_cast<std::size_t>(rng_.uniform_int(0, static_cast<std::int64_t>(i) - 1));
      std::swap(order[i - 1], order[j]);
    }
  } else {
    std::vector<std::uint32_t> convs;
    for (int p : team) {
      Msg q;
      q.perf = Perf::kCfpBid;
      q.node = 0;
      q.blob = pb.blob[0];
      convs.push_back(send_request(p, q));
    }
    auto replies = wait_replies(convs);
    std::vector<std::pair<std::int64_t, std::size_t>> bids;
    for (std::size_t t = 0; t < team.size(); ++t)
      if (replies[t].perf == Perf::kBid) bids.push_back({replies[t].value, t});
    std::sort(bids.begin(), bids.end());
    for (auto& b : bids) order.push_back(team[b.second]);
    drop_unreachable();  // those that did not answer
    tok.team.assign(team.begin(), team.end());
    round_team_ = team;
  }
  tok.unreachable.assign(unreachable_found.begin(), unreachable_found.end());
  if (tok.hint_pid[0] >= 0) {
    auto it = std::find(order.begin(), order.end(), tok.hint_pid[0]);
    if (it != order.end()) std::rotate(order.begin(), it, it + 1);
  }
  if (order.empty()) {
    failed_node = failure_level = 0;  // nobody can take the root
    on_proposal(false, Msg{});
    return;
  }
  root_owner_ = order.front();
  Msg q;
  q.perf = Perf::kCfp;
  q.sub = kSubComposite;
  q.node = 0;
  q.blob = pb.blob[0];
  q.has_token = true;
  q.token = std::move(tok);
  if (send_token(root_owner_, q)) watch_answer(root_owner_);
  arm_patience();
}

OperatorAgent::Final OperatorAgent::decode_final(const Msg& m) const {
  const Problem& pb = rt_.pb;
  Final f;
  f.found = true;
  FinalSchedule sched = read_final_schedule(m, pb.n);
  f.owner = std::move(sched.owner);
  f.ts = std::move(sched.ts);
  f.te = std::move(sched.te);
  for (FinalSchedule::Line& line : sched.lines) {
    if (line.nodes.empty()) continue;
    f.timelines[line.pid] = std::move(line.nodes);
    f.completion[line.pid] = line.done;
  }
  // Makespan: the latest of every platform's completion and the root's end.
  f.makespan = f.te[0];
  for (const auto& [p, d] : f.completion) f.makespan = std::max(f.makespan, d);
  return f;
}

void OperatorAgent::handle_request(int, Msg&& m) {
  if (finished_) return;               // e.g. an answer after the patience ran out
  if (m.perf == Perf::kUnreachable) {  // queued by on_unreachable: the answer cannot come
    if (static_cast<std::uint32_t>(m.value) + 1 == next_round_)
      abandon_round();  // still this round
    return;
  }
  if (m.has_token && m.token.round + 1 < next_round_) return;  // of a round given up since
  rt_.sim.cancel(patience_);
  unwatch();
  if (m.has_token) {
    next_check_ = std::max(next_check_, m.token.next_check);
    limit_hit |= m.token.limit;
    note_unreachable(m.token.unreachable);
  }
  token_back();
  if (m.perf == Perf::kRefuse && m.sub == kSubAbandon) {
    on_abandoned(&m);
    return;
  }
  const bool found = m.perf == Perf::kPropose;
  if (!found) {
    // Where the search proved it (a refusal of the root itself: the root).
    const bool proof = m.sub == kSubFinal;
    failed_node = proof ? m.a : 0;
    failure_level = proof ? m.b : 0;
  }
  on_proposal(found, m);
}

void OperatorAgent::note_unreachable(const std::vector<std::int16_t>& pids) {
  for (const std::int16_t p : pids) {
    unreachable_found.insert(p);
    peer_unreachable(p);
  }
}

void OperatorAgent::on_unreachable(int peer) {
  if (peer < rt_.pb.num_platforms) unreachable_found.insert(peer);
  // The search (a round or a repair) handed to the peer may not have arrived, or the peer
  // in charge of it cannot answer any more: start over without it (queued: it waits for
  // replies).
  if (!finished_ && (token_lost(peer) || peer == watching_)) {
    token_back();
    unwatch();
    Msg m;
    m.perf = Perf::kUnreachable;
    m.a = peer;
    m.value = next_round_ - 1;  // the round under way
    rt_.enqueue(id_, id_, std::move(m));
  }
}

void OperatorAgent::abandon_round() {
  // Like a platform's abandon(): every node goes on every reachable platform, which learn who
  // is unreachable; then a new round without them.
  remove_everywhere();
  next_check_ += kCheckIdGap;
  on_abandoned(nullptr);
}

void OperatorAgent::on_abandoned(const Msg* m) {
  // The round cannot go on without platforms that became unreachable: a new round without
  // them (their number only grows, so this ends).
  if (m) next_check_ = std::max(next_check_, m->token.next_check);
  in_place_ = false;
  const std::size_t before = team.size();
  team.erase(std::remove_if(team.begin(), team.end(),
                            [&](int p) { return unreachable_found.count(p) != 0; }),
             team.end());
  if (team.size() == before && m) {
    // Nobody new to leave out (cannot happen: an abandon names a team member or holder):
    // no allocation rather than the same round again.
    failed_node = failure_level = -1;
    on_proposal(false, Msg{});
    return;
  }
  begin_round();
}

void OperatorAgent::arm_patience() {
  rt_.sim.cancel(patience_);
  if (!rt_.lossy()) return;  // nothing can be lost: the answer comes
  patience_ = rt_.sim.schedule_after(rt_.cfg.patience, [this] {
    if (finished_) return;
    // No answer: end the run here (an agent that must report to me cannot reach me).
    char buf[96];
    std::snprintf(buf, sizeof buf,
                  "no answer from the team within the operator's patience (%.0f s)",
                  rt_.cfg.patience.to_seconds());
    no_answer = buf;
    ProposalRecord rec;
    rec.index = static_cast<int>(records.size());
    rec.received = rt_.sim.now();
    rec.reason = no_answer;
    records.push_back(rec);
    last_received = rec.received;
    final_proposal = std::nullopt;
    failed_node = failure_level = -1;
    finished_ = true;
  });
}

void OperatorAgent::on_proposal(bool found, const Msg& m) {
  last_received = rt_.sim.now();
  ProposalRecord rec;
  rec.index = static_cast<int>(records.size());
  rec.found = found;
  rec.received = last_received;
  if (found) {
    Final f = decode_final(m);
    rec.makespan_ns = f.makespan;
    last_pruned_ = m.has_token && m.token.pruned;
    last_found_ = f;
    in_place_ = true;
    if (rt_.cfg.improve.active())
      rt_.improve.start(rt_.messages_sent(), rt_.sim.now(), next_check_ - 1);
    if (rt_.cfg.strategy == Strategy::kExhaustive && !limit_hit) {
      best_ = f;
      bound_ = f.makespan;
      rec.reason = "exhaustive search: look for a makespan below this one";
      records.push_back(rec);
      restart();
      return;
    }
  } else {
    in_place_ = false;
    if (rt_.cfg.strategy == Strategy::kExhaustive && best_) {
      // The last bound was infeasible: the best allocation found is optimal.
      rec.reason = limit_hit ? "exhaustive search: limit reached, the best allocation found"
                             : "exhaustive search: no allocation with a smaller makespan";
      records.push_back(rec);
      ProposalRecord opt;
      opt.index = static_cast<int>(records.size());
      opt.found = true;
      opt.makespan_ns = best_->makespan;
      opt.received = last_received;
      records.push_back(opt);
      last_found_ = best_;
      best_.reset();
      bound_ = -1;
      apply_script(true);
      return;
    }
    rec.reason = limit_hit ? "search limit reached" : "no allocation exists";
    if (!unreachable_found.empty()) {
      rec.reason += " among the reachable platforms (unreachable:";
      for (int p : unreachable_found) rec.reason += " " + rt_.pb.platform_name[p];
      rec.reason += ")";
    }
  }
  records.push_back(rec);
  apply_script(found);
}

void OperatorAgent::apply_script(bool found) {
  ProposalRecord& rec = records.back();
  std::string reason;
  while (script_pos_ < spec_.script.size()) {
    const OperatorScriptStep& s = spec_.script[script_pos_++];
    switch (s.kind) {
      case OperatorScriptStep::Kind::kApprove:
        rec.approved = found;
        rec.reason = found ? "approved by the operator" : rec.reason;
        final_proposal = found ? last_found_ : std::nullopt;
        if (found && root_owner_ >= 0) {
          Msg a;
          a.perf = Perf::kAcceptProposal;
          a.node = 0;
          (void)send(root_owner_, a);
        }
        finished_ = true;
        return;
      case OperatorScriptStep::Kind::kReject:
        rec.approved = false;
        rec.reason = (found ? "rejected: " : "retry: ") +
                     (reason.empty() ? std::string("operator") : reason);
        restart();
        return;
      case OperatorScriptStep::Kind::kAddDeadline: {
        deadline = s.deadline_ns;
        char buf[64];
        std::snprintf(buf, sizeof buf, "mission deadline %.1f min",
                      static_cast<double>(s.deadline_ns) / 60e9);
        if (found && last_found_ && last_found_->makespan > s.deadline_ns) {
          char b2[64];
          std::snprintf(b2, sizeof b2, " (makespan %.1f min)",
                        static_cast<double>(last_found_->makespan) / 60e9);
          reason += std::string(reason.empty() ? "" : "; ") + buf + b2;
        } else {
          reason += std::string(reason.empty() ? "" : "; ") + buf;
        }
        break;
      }
      case OperatorScriptStep::Kind::kAddConstraint: {
        const tst::TemporalConstraint c = tst::normalized(s.constraint);
        auto var = [&](const tst::TimeRef& r) {
          if (r.is_origin()) return kOriginVar;
          const int i = rt_.pb.index_of.at(r.node);
          return r.point == tst::TimePoint::kStart ? rt_.pb.var_ts(i) : rt_.pb.var_te(i);
        };
        auto node = [&](const tst::TimeRef& r) {
          return r.is_origin() ? -1 : rt_.pb.index_of.at(r.node);
        };
        // plus - minus REL bound.
        const int p = var(c.plus), q = var(c.minus);
        const int np = node(c.plus), nq = node(c.minus);
        if (c.rel != tst::Relation::kGreaterEq) extra_.push_back({q, p, c.bound_ns, nq, np});
        if (c.rel != tst::Relation::kLessEq) extra_.push_back({p, q, -c.bound_ns, np, nq});
        reason += std::string(reason.empty() ? "" : "; ") + "constraint " + s.text;
        break;
      }
      case OperatorScriptStep::Kind::kBorrow: {
        const Problem& pb = rt_.pb;
        int pid = -1;
        for (int p = 0; p < pb.num_platforms; ++p)
          if (pb.platform_name[p] == s.platform) pid = p;
        int lender = -1;
        for (std::size_t o = 0; o < pb.operator_name.size(); ++o)
          if (pb.operator_name[o] == s.from) lender = pb.num_platforms + static_cast<int>(o);
        TSTSIM_DEMAND(pid >= 0 && lender >= 0);
        const std::string sep = reason.empty() ? "" : "; ";
        if (lender == id_) {  // a script asking its own operator: nothing to ask
          reason += sep + "cannot borrow " + s.platform + " from itself";
          break;
        }
        Msg q;
        q.perf = Perf::kRequestBorrow;
        q.a = pid;
        Msg r = call(lender, q);
        if (r.perf == Perf::kAgreeBorrow && unreachable_found.count(pid) == 0) {
          if (std::find(team.begin(), team.end(), pid) == team.end()) team.push_back(pid);
          Msg j;
          j.perf = Perf::kInformJoin;
          (void)send(pid, j);
          reason += sep + "borrowed " + s.platform + " from " + s.from;
        } else if (r.perf == Perf::kUnreachable) {
          reason += sep + s.from + " unreachable: " + s.platform + " not borrowed";
        } else {
          reason += sep + s.from + " refused to lend " + s.platform;
        }
        break;
      }
      case OperatorScriptStep::Kind::kWithdraw: {
        for (int p = 0; p < rt_.pb.num_platforms; ++p) {
          if (rt_.pb.platform_name[p] != s.platform) continue;
          auto it = std::find(team.begin(), team.end(), p);
          if (it != team.end()) team.erase(it);
          Msg w;
          w.perf = Perf::kInformWithdraw;
          (void)send(p, w);
        }
        reason += std::string(reason.empty() ? "" : "; ") + "withdrew " + s.platform;
        break;
      }
    }
  }
  // Script exhausted: approve what there is.
  rec.approved = found;
  if (found) {
    rec.reason = "approved (script exhausted)";
    if (root_owner_ >= 0) {
      Msg a;
      a.perf = Perf::kAcceptProposal;
      a.node = 0;
      (void)send(root_owner_, a);
    }
  }
  final_proposal = found ? last_found_ : std::nullopt;
  finished_ = true;
}

bool OperatorAgent::can_repair_in_place() const {
  // In place when the search can go on from where it stands without losing completeness: the
  // team only grew (a withdrawn platform's nodes would have to go first), constraints were only
  // added (new node constraints are posted on the allocated nodes, a deadline or bound goes to
  // every store directly), and, if the team grew, no dead end has been met since the round
  // began (a sub-tree proven empty for the old team could hold an allocation that uses the
  // newcomer).
  if (!in_place_ || root_owner_ < 0 || !last_found_) return false;
  // Operator constraints only added (a script never removes one).
  if (extra_.size() < extra_in_force_.size() ||
      !std::equal(extra_in_force_.begin(), extra_in_force_.end(), extra_.begin()))
    return false;
  if (team.size() < round_team_.size() ||
      !std::equal(round_team_.begin(), round_team_.end(), team.begin()))
    return false;
  // The deadline (or exhaustive bound) only tightened: a looser one could admit allocations
  // in sub-trees the search already proved empty.
  const std::optional<std::int64_t> d = effective_deadline();
  if (deadline_in_force_ && (!d || *d > *deadline_in_force_)) return false;
  if (unreachable(root_owner_)) return false;
  return team.size() == round_team_.size() || !last_pruned_;
}

std::optional<std::int64_t> OperatorAgent::effective_deadline() const {
  std::optional<std::int64_t> d;
  if (deadline >= 0) d = deadline;
  if (bound_ >= 0) d = d ? std::min(*d, bound_ - 1) : bound_ - 1;
  return d;
}

void OperatorAgent::inform_constraints(bool in_place) {
  // Inform every platform of the constraints in force (operator constraints, and the deadline
  // or exhaustive bound on every platform's completion).
  const std::optional<std::int64_t> d = effective_deadline();
  const bool has_d = d.has_value();
  deadline_in_force_ = d;
  Msg inf;
  inf.perf = Perf::kInformConstraint;
  inf.value = d.value_or(-1);
  // In place with new node constraints: they are posted on the allocated nodes, whose owners
  // (as proposed) travel along.
  const bool post_new = in_place && extra_.size() > extra_in_force_.size();
  inf.a = (has_d ? 1 : 0) | (post_new ? 2 : 0);
  for (const TConstraint& c : extra_)
    inf.ints.insert(inf.ints.end(), {c.from, c.to, c.w, c.n0, c.n1});
  if (post_new) {
    inf.b = static_cast<int>(extra_in_force_.size());
    for (int o : last_found_->owner) inf.ints.push_back(o);
  }
  std::vector<std::uint32_t> convs;
  for (int p = 0; p < rt_.pb.num_platforms; ++p) convs.push_back(send_request(p, inf));
  (void)wait_replies(convs);
}

void OperatorAgent::restart() {
  if (can_repair_in_place()) {
    inform_constraints(true);
    round_team_ = team;
    extra_in_force_ = extra_;
    Msg q;
    q.perf = Perf::kRejectProposal;
    q.sub = kSubRepair;
    q.node = 0;
    q.ints.assign(team.begin(), team.end());
    if (send_token(root_owner_, q)) {
      watch_answer(root_owner_);
      arm_patience();
      return;
    }
    in_place_ = false;  // the root's owner is unreachable: a new round
  }
  // Drop the allocation held by the team and start a new round (with the last allocation as
  // replay hints).
  if (in_place_ && root_owner_ >= 0) {
    Msg q;
    q.perf = Perf::kRejectProposal;
    q.sub = kSubFinal;
    q.node = 0;
    if (call(root_owner_, q).perf == Perf::kUnreachable) remove_everywhere();
    in_place_ = false;
  } else if (in_place_) {
    remove_everywhere();
    in_place_ = false;
  }
  inform_constraints(false);
  begin_round();
}

void OperatorAgent::remove_everywhere() {
  const Problem& pb = rt_.pb;
  Msg m;
  m.perf = Perf::kRemove;
  NodeChange all;
  for (int i = 0; i < pb.n; ++i) all.nodes.push_back(i);
  all.unreachable.assign(unreachable_found.begin(), unreachable_found.end());
  put_node_change(m, all);
  m.value = next_round_;  // every round so far is over
  std::vector<std::uint32_t> convs;
  for (int p = 0; p < pb.num_platforms; ++p)
    if (!unreachable(p)) convs.push_back(send_request(p, m));
  (void)wait_replies(convs);
}

}  // namespace tstsim::delegation::detail
