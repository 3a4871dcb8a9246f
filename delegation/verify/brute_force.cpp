#include "delegation/verify/brute_force.h"

#include <algorithm>
#include <deque>

#include "common/error.h"
#include "delegation/verify/cover.h"

namespace tstsim::verify {
namespace {

using tst::NodeId;
using tst::VarId;

// Incremental earliest times with undo: lb[v] is a lower bound of every solution, raised along
// `to - from <= w` (from >= to - w) until a fixpoint, the earliest solution. A negative cycle
// shows as the origin raised above 0 or a variable queued more than |V| + 1 times in one round.
class Propagator {
 public:
  explicit Propagator(std::size_t vars)
      : lb_(vars, 0), by_to_(vars), queued_(vars, 0), count_(vars, 0), count_round_(vars, 0) {}

  struct Mark {
    std::size_t edges, trail;
  };
  [[nodiscard]] Mark mark() const { return {edges_.size(), trail_.size()}; }

  /// Adds the edges; false when the network became inconsistent (undo to a mark before).
  [[nodiscard]] bool add(const std::vector<Edge>& batch) {
    ++round_;
    queue_.clear();
    bool ok = true;
    for (const Edge& e : batch) {
      edges_.push_back({e.from, e.to, e.weight});
      by_to_[e.to].push_back(static_cast<int>(edges_.size() - 1));
      ok = ok && relax(edges_.back());
    }
    while (ok && !queue_.empty()) {
      const VarId v = queue_.front();
      queue_.pop_front();
      queued_[v] = 0;
      for (std::size_t k = 0; ok && k < by_to_[v].size(); ++k) ok = relax(edges_[by_to_[v][k]]);
    }
    for (VarId v : queue_) queued_[v] = 0;
    return ok;
  }

  void undo(const Mark& m) {
    while (edges_.size() > m.edges) {
      by_to_[edges_.back().to].pop_back();
      edges_.pop_back();
    }
    while (trail_.size() > m.trail) {
      lb_[trail_.back().first] = trail_.back().second;
      trail_.pop_back();
    }
  }

  [[nodiscard]] std::int64_t lb(VarId v) const { return lb_[v]; }

 private:
  struct E {
    VarId from, to;
    std::int64_t w;
  };
  bool relax(const E& e) {
    const std::int64_t cand = lb_[e.to] - e.w;
    if (cand <= lb_[e.from]) return true;
    if (e.from == tst::kOrigin) return false;  // the origin is time 0
    trail_.push_back({e.from, lb_[e.from]});
    lb_[e.from] = cand;
    if (!queued_[e.from]) {
      if (count_round_[e.from] != round_) {
        count_round_[e.from] = round_;
        count_[e.from] = 0;
      }
      if (++count_[e.from] > lb_.size() + 1) return false;
      queued_[e.from] = 1;
      queue_.push_back(e.from);
    }
    return true;
  }

  std::vector<std::int64_t> lb_;
  std::vector<E> edges_;
  std::vector<std::vector<int>> by_to_;
  std::vector<std::pair<VarId, std::int64_t>> trail_;
  std::vector<char> queued_;
  std::vector<std::size_t> count_;
  std::vector<std::uint64_t> count_round_;
  std::deque<VarId> queue_;
  std::uint64_t round_ = 0;
};

class Search {
 public:
  Search(const Problem& p, const BruteForceOptions& o)
      : p_(p), o_(o), net_(p, o.scope), prop_(net_.num_vars()) {
    nodes_ = net_.timeline_nodes();
    const std::size_t m = p.team.size();
    std::vector<const vehicles::PlatformModel*> models;
    for (const Member& mem : p.team) models.push_back(&mem.model);
    choices_.resize(nodes_.size());
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      const NodeId n = nodes_[i];
      const tst::Node& x = p.tst->node(n);
      const auto pin = p.pinned.find(n);
      std::vector<int> capable;
      int pinned_to = -1;
      for (std::size_t k = 0; k < m; ++k) {
        const Member& mem = p.team[k];
        const bool pinned_here = pin != p.pinned.end() && pin->second.platform == mem.model.name;
        if (pinned_here) pinned_to = static_cast<int>(k);
        // A pinned node stays on its platform; a coalition node's other members are available
        // (or, kept by its members, exactly those).
        const bool pinned_member = pin != p.pinned.end() && pin->second.holds(mem.model.name);
        if (pin != p.pinned.end() && !pin->second.members.empty() && !pinned_member) continue;
        if (pin != p.pinned.end() ? !pinned_member && (!x.coalition || !mem.available)
                                  : !mem.available)
          continue;
        if (!has_capabilities(*p.tst, n, mem.model)) continue;
        capable.push_back(static_cast<int>(k));
      }
      if (!x.coalition) {
        for (int k : capable) choices_[i].push_back({k});
        continue;
      }
      // A coalition node: every minimal cover within the size bounds, one choice each.
      for (auto& cover : minimal_covers(*x.coalition, models, capable)) {
        if (pin != p.pinned.end() &&
            std::find(cover.begin(), cover.end(), pinned_to) == cover.end())
          continue;
        if (pin != p.pinned.end() && !pin->second.members.empty() &&
            cover.size() != pin->second.members.size())
          continue;  // kept by its members: the cover of all of them (capable holds no other)
        choices_[i].push_back(std::move(cover));
      }
    }
    for (std::size_t k = 0; k < m; ++k) chains_.push_back(net_.start_chain(static_cast<int>(k)));
    lines_.resize(m);
    last_.assign(m, -1);
    placed_.assign(nodes_.size(), 0);
    members_.resize(nodes_.size());
  }

  BruteForceResult run() {
    if (!prop_.add(net_.problem_edges())) return out_;  // the TST alone is inconsistent
    dfs(0);
    if (budget_hit_)
      out_.status = BruteForceResult::Status::kBudget;
    else if (found_)
      out_.status = BruteForceResult::Status::kFeasible;
    return out_;
  }

 private:
  bool stop() const { return budget_hit_ || (found_ && !o_.optimum); }

  // Canonical interleaving (each configuration of timelines reached exactly once): placing
  // node i on the platforms `who` must not follow, since the last placement on any of them, a
  // placement with a larger index (that one touches none of `who`, so the two commute; the
  // lexicographic normal form of the trace).
  bool canonical(std::size_t i, const std::vector<int>& who) const {
    int after = -1;
    for (int q : who) after = std::max(after, last_[static_cast<std::size_t>(q)]);
    for (std::size_t h = history_.size(); h-- > static_cast<std::size_t>(after + 1);)
      if (history_[h] > i) return false;
    return true;
  }

  void dfs(std::size_t placed) {
    if (stop()) return;
    if (placed == nodes_.size()) {
      leaf();
      return;
    }
    for (std::size_t i = 0; i < nodes_.size() && !stop(); ++i) {
      if (placed_[i]) continue;
      for (const std::vector<int>& who : choices_[i]) {
        if (stop() || !canonical(i, who)) continue;
        if (o_.max_steps && out_.steps >= o_.max_steps) {
          budget_hit_ = true;
          return;
        }
        ++out_.steps;
        // One decision: the node appended to every member's timeline.
        std::vector<Chain> saved;
        std::vector<Edge> edges;
        bool appended = true;
        for (int q : who) {
          saved.push_back(chains_[q]);
          StepResult s = net_.append(chains_[q], nodes_[i]);
          if (!s.ok) {
            appended = false;
            break;
          }
          edges.insert(edges.end(), s.edges.begin(), s.edges.end());
        }
        if (appended) {
          const auto mk = prop_.mark();
          const bool ok = prop_.add(edges) &&
                          !(o_.optimum && found_ && prop_.lb(net_.te(p_.tst->root())) >= best_);
          if (ok) {
            std::vector<int> saved_last;
            for (int q : who) {
              saved_last.push_back(last_[q]);
              last_[q] = static_cast<int>(history_.size());
              lines_[q].push_back(nodes_[i]);
            }
            history_.push_back(i);
            placed_[i] = 1;
            members_[i] = &who;
            dfs(placed + 1);
            members_[i] = nullptr;
            placed_[i] = 0;
            history_.pop_back();
            for (std::size_t k = 0; k < who.size(); ++k) {
              lines_[who[k]].pop_back();
              last_[who[k]] = saved_last[k];
            }
          }
          prop_.undo(mk);
        }
        for (std::size_t k = 0; k < saved.size(); ++k) chains_[who[k]] = std::move(saved[k]);
      }
    }
  }

  void leaf() {
    ++out_.leaves;
    const auto mk = prop_.mark();
    bool ok = true;
    for (std::size_t m = 0; m < lines_.size() && ok; ++m) {
      if (lines_[m].empty()) continue;
      StepResult s = net_.close(chains_[m]);
      ok = s.ok && prop_.add(s.edges);
    }
    if (ok) {
      std::int64_t makespan = prop_.lb(net_.te(p_.tst->root()));
      for (std::size_t m = 0; m < lines_.size(); ++m)
        if (!lines_[m].empty())
          makespan = std::max(makespan, prop_.lb(net_.done(static_cast<int>(m))));
      if (!found_ || makespan < best_) {
        found_ = true;
        best_ = makespan;
        out_.best_makespan_ns = makespan;
        out_.best_timelines.clear();
        for (std::size_t m = 0; m < lines_.size(); ++m)
          if (!lines_[m].empty()) out_.best_timelines[p_.team[m].model.name] = lines_[m];
        out_.best_members_of.clear();
        for (std::size_t i = 0; i < nodes_.size(); ++i) {
          if (!p_.tst->node(nodes_[i]).coalition) continue;
          auto& names = out_.best_members_of[nodes_[i]];
          for (int q : *members_[i])
            names.push_back(p_.team[static_cast<std::size_t>(q)].model.name);
        }
        // Coalition nodes pinned in time (on no timeline): their pinned members, fleet order.
        for (const auto& [n, pin] : p_.pinned) {
          if (!pin.times || pin.members.empty() || !net_.in_scope(n)) continue;
          auto& names = out_.best_members_of[n];
          for (const Member& mem : p_.team)
            if (pin.holds(mem.model.name)) names.push_back(mem.model.name);
        }
      }
    }
    prop_.undo(mk);
  }

  const Problem& p_;
  const BruteForceOptions& o_;
  Network net_;
  Propagator prop_;
  std::vector<NodeId> nodes_;
  /// Per node: the platform sets that may do it (one platform, or a coalition's minimal cover).
  std::vector<std::vector<std::vector<int>>> choices_;
  std::vector<Chain> chains_;
  std::vector<std::vector<NodeId>> lines_;
  std::vector<std::size_t> history_;  // node indices in placement order
  std::vector<int> last_;             // per platform: its last placement in history_, or -1
  std::vector<char> placed_;
  std::vector<const std::vector<int>*> members_;  // per node: the platforms doing it
  BruteForceResult out_;
  bool found_ = false, budget_hit_ = false;
  std::int64_t best_ = 0;
};

}  // namespace

BruteForceResult brute_force(const Problem& problem, const BruteForceOptions& options) {
  Search s(problem, options);
  return s.run();
}

}  // namespace tstsim::verify
