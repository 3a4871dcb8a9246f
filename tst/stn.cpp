#include "tst/stn.h"

#include <algorithm>
#include <deque>
#include <functional>
#include <queue>
#include <sstream>
#include <utility>

#include "common/error.h"
#include "tst/time_text.h"

namespace tstsim::tst {
namespace {

/// Saturating addition: path sums never wrap (they stay far below the limits in practice).
inline std::int64_t sat_add(std::int64_t a, std::int64_t b) {
  std::int64_t r;
  if (__builtin_add_overflow(a, b, &r)) {
    return b > 0 ? std::numeric_limits<std::int64_t>::max()
                 : std::numeric_limits<std::int64_t>::min();
  }
  return r;
}

/// A cycle in the parent graph (parent[v] = constraint whose relaxation last lowered v), in
/// forward order; empty if none. Every such cycle has negative weight (a standard property of
/// label-correcting shortest-path algorithms with strict improvement).
std::vector<ConstraintId> find_parent_cycle(const std::vector<ConstraintId>& parent,
                                            const std::vector<Constraint>& cons) {
  const std::size_t n = parent.size();
  std::vector<std::uint32_t> mark(n, 0);
  for (std::size_t start = 0; start < n; ++start) {
    if (mark[start] != 0) continue;
    const auto walk = static_cast<std::uint32_t>(start + 1);
    VarId x = static_cast<VarId>(start);
    while (mark[x] == 0 && parent[x] >= 0) {
      mark[x] = walk;
      x = cons[parent[x]].from;
    }
    if (mark[x] != walk || parent[x] < 0) continue;
    // x is on a cycle: collect it walking predecessors, then reverse into forward order.
    std::vector<ConstraintId> cycle;
    VarId y = x;
    do {
      cycle.push_back(parent[y]);
      y = cons[parent[y]].from;
    } while (y != x);
    std::reverse(cycle.begin(), cycle.end());
    return cycle;
  }
  return {};
}

}  // namespace

std::string Owner::to_string() const {
  std::string s;
  switch (kind) {
    case Kind::kTst:
      s = "tst";
      break;
    case Kind::kPlatform:
      s = "platform " + name;
      break;
    case Kind::kOperator:
      s = "operator " + name;
      break;
  }
  if (node >= 0) s += " node " + std::to_string(node);
  return s;
}

Stn::Stn() {
  names_.push_back("origin");
  out_.emplace_back();
  in_.emplace_back();
  potential_.push_back(0);
}

VarId Stn::add_variable(std::string name) {
  const auto id = static_cast<VarId>(names_.size());
  names_.push_back(std::move(name));
  out_.emplace_back();
  in_.emplace_back();
  potential_.push_back(0);  // an unconstrained variable keeps any solution feasible
  return id;
}

const std::string& Stn::variable_name(VarId v) const {
  TSTSIM_DEMAND(v >= 0 && static_cast<std::size_t>(v) < names_.size());
  return names_[v];
}

void Stn::link(ConstraintId id) {
  const Constraint& c = constraints_[id];
  out_[c.from].push_back({c.to, id, c.weight});
  in_[c.to].push_back({c.from, id, c.weight});
  active_[id] = 1;
  ++num_active_;
}

void Stn::unlink(ConstraintId id) {
  const Constraint& c = constraints_[id];
  auto drop = [id](std::vector<Edge>& edges) {
    for (std::size_t i = 0; i < edges.size(); ++i) {
      if (edges[i].id == id) {
        edges[i] = edges.back();
        edges.pop_back();
        return;
      }
    }
    TSTSIM_DEMAND_MSG(false, "constraint missing from adjacency");
  };
  drop(out_[c.from]);
  drop(in_[c.to]);
  active_[id] = 0;
  --num_active_;
}

ConstraintId Stn::add_constraint(VarId from, VarId to, std::int64_t weight, Owner owner,
                                 std::string label) {
  const auto n = static_cast<VarId>(names_.size());
  TSTSIM_DEMAND(from >= 0 && from < n && to >= 0 && to < n);
  TSTSIM_DEMAND_MSG(weight >= -kMaxWeight && weight <= kMaxWeight, "STN weight out of range");
  const auto id = static_cast<ConstraintId>(constraints_.size());
  constraints_.push_back({from, to, weight, std::move(owner), std::move(label)});
  active_.push_back(0);
  link(id);
  if (potential_valid_ && sat_add(potential_[from], weight) < potential_[to]) {
    potential_valid_ = false;
  }
  return id;
}

std::vector<ConstraintId> Stn::add_interval(VarId from, VarId to, std::int64_t lo, std::int64_t hi,
                                            const Owner& owner, const std::string& label) {
  std::vector<ConstraintId> ids;
  if (hi != kUnbounded) ids.push_back(add_constraint(from, to, hi, owner, label));
  if (lo != -kUnbounded) ids.push_back(add_constraint(to, from, -lo, owner, label));
  return ids;
}

bool Stn::remove_constraint(ConstraintId id) {
  TSTSIM_DEMAND(id >= 0 && static_cast<std::size_t>(id) < constraints_.size());
  if (!active_[id]) return false;
  unlink(id);
  // A known solution stays a solution; a known negative cycle may be broken.
  if (!known_witness_.empty() &&
      std::find(known_witness_.begin(), known_witness_.end(), id) != known_witness_.end()) {
    known_witness_.clear();
  }
  return true;
}

std::size_t Stn::remove_if(const std::function<bool(const Constraint&)>& pred) {
  std::size_t removed = 0;
  for (std::size_t id = 0; id < constraints_.size(); ++id) {
    if (active_[id] && pred(constraints_[id])) {
      remove_constraint(static_cast<ConstraintId>(id));
      ++removed;
    }
  }
  return removed;
}

std::size_t Stn::remove_owner(const Owner& owner) {
  return remove_if([&owner](const Constraint& c) { return c.owner == owner; });
}

const Constraint& Stn::constraint(ConstraintId id) const {
  TSTSIM_DEMAND(id >= 0 && static_cast<std::size_t>(id) < constraints_.size());
  return constraints_[id];
}

bool Stn::is_active(ConstraintId id) const {
  return id >= 0 && static_cast<std::size_t>(id) < constraints_.size() && active_[id];
}

std::vector<ConstraintId> Stn::active_constraints() const {
  std::vector<ConstraintId> ids;
  ids.reserve(num_active_);
  for (std::size_t id = 0; id < constraints_.size(); ++id) {
    if (active_[id]) ids.push_back(static_cast<ConstraintId>(id));
  }
  return ids;
}

bool Stn::compute_potential(std::vector<std::int64_t>& pot,
                            std::vector<ConstraintId>* witness) const {
  // Queue-based Bellman-Ford from a virtual source joined to every variable with weight 0.
  // Every n relaxations the parent graph is searched for a cycle (amortized O(1) per
  // relaxation); with a negative cycle such a parent cycle always appears eventually.
  const std::size_t n = names_.size();
  pot.assign(n, 0);
  std::vector<ConstraintId> parent(n, -1);
  std::vector<char> in_queue(n, 1);
  std::deque<VarId> queue;
  for (std::size_t v = 0; v < n; ++v) queue.push_back(static_cast<VarId>(v));
  std::size_t relaxations = 0;
  std::size_t next_cycle_check = n;
  while (!queue.empty()) {
    const VarId u = queue.front();
    queue.pop_front();
    in_queue[u] = 0;
    const std::int64_t pu = pot[u];
    for (const Edge& e : out_[u]) {
      const std::int64_t nd = sat_add(pu, e.weight);
      if (nd >= pot[e.other]) continue;
      pot[e.other] = nd;
      parent[e.other] = e.id;
      if (++relaxations >= next_cycle_check) {
        next_cycle_check += n;
        std::vector<ConstraintId> cycle = find_parent_cycle(parent, constraints_);
        if (!cycle.empty()) {
          if (witness) *witness = std::move(cycle);
          return false;
        }
      }
      if (!in_queue[e.other]) {
        in_queue[e.other] = 1;
        queue.push_back(e.other);
      }
    }
  }
  return true;
}

void Stn::fill_bounds(const std::vector<std::int64_t>& pot, StnResult& out) const {
  // Dijkstra from the origin over reduced costs w + pot[from] - pot[to] >= 0, forward for
  // latest = dist(origin -> x), backward for earliest = -dist(x -> origin).
  const std::size_t n = names_.size();
  using Item = std::pair<std::int64_t, VarId>;
  std::vector<std::int64_t> dist(n);
  auto run = [&](bool forward) {
    std::fill(dist.begin(), dist.end(), kUnbounded);
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    dist[kOrigin] = 0;
    heap.push({0, kOrigin});
    while (!heap.empty()) {
      auto [d, u] = heap.top();
      heap.pop();
      if (d != dist[u]) continue;
      for (const Edge& e : forward ? out_[u] : in_[u]) {
        const VarId v = e.other;
        const std::int64_t w = e.weight;
        const std::int64_t rc = forward ? w + pot[u] - pot[v] : w + pot[v] - pot[u];
        const std::int64_t nd = d + rc;
        if (nd < dist[v]) {
          dist[v] = nd;
          heap.push({nd, v});
        }
      }
    }
  };
  out.latest.assign(n, kUnbounded);
  out.earliest.assign(n, -kUnbounded);
  run(true);
  for (std::size_t x = 0; x < n; ++x) {
    if (dist[x] != kUnbounded) out.latest[x] = dist[x] - pot[kOrigin] + pot[x];
  }
  run(false);
  for (std::size_t x = 0; x < n; ++x) {
    if (dist[x] != kUnbounded) out.earliest[x] = -(dist[x] + pot[kOrigin] - pot[x]);
  }
}

StnResult Stn::check() const {
  StnResult result;
  std::vector<std::int64_t> pot;
  result.consistent = compute_potential(pot, &result.witness);
  if (result.consistent) fill_bounds(pot, result);
  return result;
}

bool Stn::ensure_potential(std::vector<ConstraintId>* witness) {
  if (potential_valid_) return true;
  if (!known_witness_.empty()) {
    if (witness) *witness = known_witness_;
    return false;
  }
  std::vector<ConstraintId> cycle;
  if (compute_potential(potential_, &cycle)) {
    potential_valid_ = true;
    return true;
  }
  known_witness_ = cycle;
  if (witness) *witness = std::move(cycle);
  return false;
}

bool Stn::incremental_insert(ConstraintId id, std::vector<ConstraintId>* witness) {
  // potential_ is feasible without `id`. If it violates the new edge u -> v (weight w), v must
  // drop by D = pot[v] - (pot[u] + w); a Dijkstra from v over reduced costs finds every
  // variable that drops (reduced distance < D). Reaching u that way closes a negative cycle.
  const Constraint& c = constraints_[id];
  const VarId u = c.from;
  const VarId v = c.to;
  const std::int64_t need = potential_[v] - sat_add(potential_[u], c.weight);
  if (need <= 0) {
    link(id);
    return true;
  }
  const std::size_t n = names_.size();
  if (scratch_mark_.size() < n) {
    scratch_mark_.resize(n, 0);
    scratch_dist_.resize(n);
    scratch_parent_.resize(n);
  }
  if (++scratch_stamp_ == 0) {
    std::fill(scratch_mark_.begin(), scratch_mark_.end(), 0);
    scratch_stamp_ = 1;
  }
  const std::uint32_t stamp = scratch_stamp_;  // mark == stamp: reached in this search
  auto& heap = scratch_heap_;
  heap.clear();
  scratch_settled_.clear();
  scratch_mark_[v] = stamp;
  scratch_dist_[v] = 0;
  scratch_parent_[v] = -1;
  heap.push_back({0, v});
  bool cycle = false;
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), std::greater<>());
    auto [d, x] = heap.back();
    heap.pop_back();
    if (d != scratch_dist_[x]) continue;
    scratch_settled_.push_back(x);
    if (x == u) {
      cycle = true;
      break;
    }
    for (const Edge& e : out_[x]) {
      const VarId y = e.other;
      const std::int64_t rc = e.weight + potential_[x] - potential_[y];
      const std::int64_t nd = d + rc;
      if (nd >= need) continue;  // y would not drop
      if (scratch_mark_[y] != stamp || nd < scratch_dist_[y]) {
        scratch_mark_[y] = stamp;
        scratch_dist_[y] = nd;
        scratch_parent_[y] = e.id;
        heap.push_back({nd, y});
        std::push_heap(heap.begin(), heap.end(), std::greater<>());
      }
    }
  }
  if (cycle) {
    if (witness) {
      std::vector<ConstraintId> path;
      for (VarId x = u; scratch_parent_[x] >= 0; x = constraints_[scratch_parent_[x]].from) {
        path.push_back(scratch_parent_[x]);
      }
      std::reverse(path.begin(), path.end());  // v -> ... -> u
      path.push_back(id);                      // u -> v closes the cycle
      *witness = std::move(path);
    }
    return false;
  }
  // Stale heap entries were skipped, so each settled variable is listed once.
  for (VarId x : scratch_settled_) potential_[x] -= need - scratch_dist_[x];
  link(id);
  return true;
}

AddResult Stn::add_and_check(VarId from, VarId to, std::int64_t weight, Owner owner,
                             std::string label) {
  std::vector<ConstraintSpec> batch;
  batch.push_back({from, to, weight, std::move(owner), std::move(label)});
  return add_and_check(batch);
}

AddResult Stn::add_and_check(const std::vector<ConstraintSpec>& batch) {
  AddResult result;
  const auto n = static_cast<VarId>(names_.size());
  for (const ConstraintSpec& s : batch) {
    TSTSIM_DEMAND(s.from >= 0 && s.from < n && s.to >= 0 && s.to < n);
    TSTSIM_DEMAND_MSG(s.weight >= -kMaxWeight && s.weight <= kMaxWeight, "STN weight out of range");
    result.ids.push_back(static_cast<ConstraintId>(constraints_.size()));
    constraints_.push_back({s.from, s.to, s.weight, s.owner, s.label});
    active_.push_back(0);
  }
  if (!ensure_potential(&result.witness)) {
    result.consistent = false;
    return result;
  }
  for (std::size_t i = 0; i < result.ids.size(); ++i) {
    if (!incremental_insert(result.ids[i], &result.witness)) {
      for (std::size_t k = 0; k < i; ++k) unlink(result.ids[k]);  // the potential stays feasible
      result.consistent = false;
      return result;
    }
  }
  return result;
}

bool Stn::is_consistent() { return ensure_potential(nullptr); }

StnResult Stn::solve() {
  StnResult result;
  result.consistent = ensure_potential(&result.witness);
  if (result.consistent) fill_bounds(potential_, result);
  return result;
}

std::string Stn::describe_constraint(ConstraintId id) const {
  const Constraint& c = constraint(id);
  std::string s;
  if (c.from == kOrigin) {
    s = names_[c.to] + " <= " + format_duration(c.weight);
  } else if (c.to == kOrigin) {
    s = names_[c.from] + " >= " + format_duration(-c.weight);
  } else if (c.weight == 0) {
    s = names_[c.to] + " <= " + names_[c.from];
  } else {
    s = names_[c.to] + " - " + names_[c.from] + " <= " + format_duration(c.weight);
  }
  s += "  [" + c.owner.to_string();
  if (!c.label.empty()) s += ": " + c.label;
  s += "]";
  return s;
}

std::string Stn::describe_witness(const std::vector<ConstraintId>& witness) const {
  std::ostringstream out;
  std::int64_t total = 0;
  for (ConstraintId id : witness) {
    out << "  " << describe_constraint(id) << '\n';
    total = sat_add(total, constraint(id).weight);
  }
  out << "  cycle total: " << format_duration(total);
  return out.str();
}

}  // namespace tstsim::tst
