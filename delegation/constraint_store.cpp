#include "delegation/constraint_store.h"

#include <algorithm>
#include <utility>

namespace tstsim::delegation::detail {

ConstraintStore::ConstraintStore(int num_vars, const std::vector<char>& disc)
    : disc_(disc), adj_(num_vars), dead_into_(num_vars, 0), chain_into_(num_vars) {}

namespace {

Stored stored(const TConstraint& c, int from_owner, bool chain) {
  Stored s;
  s.from = c.from;
  s.to = c.to;
  s.w = c.w;
  s.tag0 = c.n0;
  s.tag1 = c.n1;
  s.from_owner = from_owner;
  s.chain = chain;
  return s;
}

}  // namespace

int ConstraintStore::add(const TConstraint& c, int from_owner) {
  const Stored s = stored(c, from_owner, false);
  const int sid = static_cast<int>(store_.size());
  store_.push_back(s);
  index(sid);
  touched_.push_back(sid);
  return sid;
}

void ConstraintStore::index(int sid) {
  const Stored& s = store_[sid];
  if (s.to == kOriginVar) {
    floor_ids_.push_back(sid);
    return;
  }
  StoredEdge e;
  e.sid = sid;
  e.from = s.from;
  e.from_owner = s.from_owner;
  e.tag0 = s.tag0;
  e.tag1 = s.tag1;
  e.w = s.w;
  adj_[s.to].push_back(e);
}

void ConstraintStore::replace_chain(const std::vector<TConstraint>& edges, int owner) {
  for (int v : chain_vars_) chain_into_[v].clear();
  chain_vars_.clear();
  chain_.clear();
  for (const TConstraint& c : edges) {
    chain_.push_back(stored(c, owner, true));
    if (c.to == kOriginVar) continue;
    std::vector<StoredEdge>& into = chain_into_[c.to];
    if (into.empty()) chain_vars_.push_back(c.to);
    into.push_back({-1, c.from, owner, c.n0, c.n1, c.w});
  }
  touch_chain();
}

void ConstraintStore::touch_chain() {
  chain_pos_ = static_cast<int>(store_.size());
  chain_touched_ = static_cast<int>(touched_.size());
  touched_.push_back(kChainMark);
}

const std::vector<StoredEdge>& ConstraintStore::drop_dead_into(int v) {
  std::vector<StoredEdge>& a = adj_[v];
  a.erase(std::remove_if(a.begin(), a.end(),
                         [this](const StoredEdge& e) { return store_[e.sid].dead; }),
          a.end());
  dead_into_[v] = 0;
  return a;
}

void ConstraintStore::mark_dead(Stored& c) {
  c.dead = true;
  ++dead_count_;
  if (c.to != kOriginVar) ++dead_into_[c.to];
}

void ConstraintStore::kill(int sid) {
  if (store_[sid].dead) return;
  mark_dead(store_[sid]);
}

void ConstraintStore::drop_tagged(int node) {
  for (Stored& c : store_) {
    if (c.dead) continue;
    if (c.tag0 == node || c.tag1 == node) mark_dead(c);
  }
}

std::vector<int> ConstraintStore::compact() {
  if (dead_count_ < 512 || dead_count_ * 2 < store_.size()) return {};
  std::vector<int> remap(store_.size(), -1);
  // In place (the store keeps its capacity: a busy store is compacted again and again). The
  // chain's place follows the ids below it.
  std::size_t kept = 0;
  int chain_pos = 0;
  for (std::size_t i = 0; i < store_.size(); ++i) {
    if (store_[i].dead) continue;
    remap[i] = static_cast<int>(kept);
    if (kept != i) store_[kept] = store_[i];
    ++kept;
    if (static_cast<int>(i) < chain_pos_) chain_pos = static_cast<int>(kept);
  }
  store_.resize(kept);
  chain_pos_ = chain_pos;
  for (auto& a : adj_) a.clear();
  std::fill(dead_into_.begin(), dead_into_.end(), 0);
  floor_ids_.clear();
  for (std::size_t i = 0; i < store_.size(); ++i) index(static_cast<int>(i));
  std::vector<int> t2;
  int chain_touched = -1;
  for (std::size_t i = 0; i < touched_.size(); ++i) {
    const int sid = touched_[i];
    if (sid == kChainMark) {
      if (static_cast<int>(i) != chain_touched_) continue;
      chain_touched = static_cast<int>(t2.size());
      t2.push_back(kChainMark);
    } else if (remap[sid] >= 0) {
      t2.push_back(remap[sid]);
    }
  }
  touched_ = std::move(t2);
  chain_touched_ = chain_touched;
  dead_count_ = 0;
  return remap;
}

}  // namespace tstsim::delegation::detail
