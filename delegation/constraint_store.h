#pragma once
// A platform's constraint store: the difference constraints whose target variable the platform
// owns (posted to it or its own), indexed by target variable, and its timeline's chain.
// Internal to delegation/.

#include <cstdint>
#include <vector>

#include "delegation/problem.h"

namespace tstsim::delegation::detail {

/// A constraint in a platform's store.
struct Stored {
  int from = kOriginVar, to = kOriginVar;
  std::int64_t w = 0;
  int tag0 = -1, tag1 = -1;  ///< nodes it depends on
  int from_owner = -1;       ///< platform owning `from` (-1: origin)
  bool dead = false;
  bool chain = false;  ///< a timeline constraint (replaced with the timeline)
};

/// One entry of a variable's index: what a propagation reads of a constraint, kept inline (a
/// copy of store id `sid`'s fields, which never change but for `dead`; -1 for a chain edge), so
/// visiting a variable's constraints reads contiguous arrays instead of gathering from the store.
struct StoredEdge {
  int sid = -1;
  int from = kOriginVar;
  int from_owner = -1;
  int tag0 = -1, tag1 = -1;
  std::int64_t w = 0;
};

/// The constraints one platform stores, by id (ids stay valid until compact()), and the chain
/// of its timeline. A constraint is active while it is not dead and none of the nodes it depends
/// on is disconnected.
///
/// The store has an order, the order constraints were stored in, which is what a propagation
/// follows (and so what its messages depend on). replace_chain(edges) is, for every question
/// the store answers, the same as killing the current chain's constraints and then adding
/// `edges` one by one: the chain sits in the order as one block at the place of its last
/// replacement, and that block counts as touched. It is kept apart (never in the id space, no
/// dead entries) because a timeline is replaced at every trial position.
class ConstraintStore {
 public:
  /// `num_vars` agent variables; `disc` is the owner's view of disconnected nodes (per
  /// pre-order index) and must outlive the store.
  ConstraintStore(int num_vars, const std::vector<char>& disc);

  /// Stores `c` (`from_owner`: the platform owning c.from, -1 for the origin) and marks it
  /// touched; returns its id.
  int add(const TConstraint& c, int from_owner);
  /// Marks constraint `sid` dead (nothing if it is already).
  void kill(int sid);
  /// Kills every live stored constraint that depends on `node` (the chain is the timeline's).
  void drop_tagged(int node);
  /// The timeline's chain becomes `edges` (each from `owner`'s variable), as one touched block
  /// at the end of the order (see the class comment).
  void replace_chain(const std::vector<TConstraint>& edges, int owner);
  /// replace_chain(chain()) without copying it: the chain, unchanged, moves to the end of the
  /// order and is touched there.
  void touch_chain();
  /// The current chain, in the order its edges were given.
  [[nodiscard]] const std::vector<Stored>& chain() const { return chain_; }
  /// When dead constraints are many, drops them and renumbers the rest: returns old id -> new
  /// id (-1: dropped), or an empty vector when nothing moved. The order is kept.
  [[nodiscard]] std::vector<int> compact();

  /// Inline: the check's propagation asks it for every constraint it visits.
  [[nodiscard]] bool active(const Stored& c) const {
    return !c.dead && (c.tag0 < 0 || !disc_[c.tag0]) && (c.tag1 < 0 || !disc_[c.tag1]);
  }
  /// active() of a live entry: none of the nodes it depends on is disconnected.
  [[nodiscard]] bool connected(const StoredEdge& e) const {
    return (e.tag0 < 0 || !disc_[e.tag0]) && (e.tag1 < 0 || !disc_[e.tag1]);
  }
  [[nodiscard]] const Stored& at(int sid) const { return store_[sid]; }
  /// The stored constraints by id, dead ones included; the chain is chain().
  [[nodiscard]] const std::vector<Stored>& all() const { return store_; }
  [[nodiscard]] int num_vars() const { return static_cast<int>(adj_.size()); }
  /// Whether anything (live or dead) was stored into variable `v` since the last compact().
  [[nodiscard]] bool has_into(int v) const { return !adj_[v].empty() || !chain_into_[v].empty(); }
  /// Calls f(entry) for each live constraint whose target is `v`, in the store's order, until f
  /// returns false. Drops v's dead entries from the index on the way.
  template <class F>
  void visit_into(int v, F&& f) {
    const std::vector<StoredEdge>& a = live_into(v);
    const std::vector<StoredEdge>& ch = chain_into_[v];
    std::size_t i = 0;
    for (; i < a.size() && a[i].sid < chain_pos_; ++i)
      if (!f(a[i])) return;
    for (const StoredEdge& e : ch)
      if (!f(e)) return;
    for (; i < a.size(); ++i)
      if (!f(a[i])) return;
  }
  /// Calls f(c) for each live constraint whose target is the origin (a lower bound
  /// `from >= -w`), in the store's order.
  template <class F>
  void visit_floors(F&& f) const {
    std::size_t i = 0;
    for (; i < floor_ids_.size() && floor_ids_[i] < chain_pos_; ++i)
      if (!store_[floor_ids_[i]].dead) f(store_[floor_ids_[i]]);
    for (const Stored& c : chain_)
      if (c.to == kOriginVar) f(c);
    for (; i < floor_ids_.size(); ++i)
      if (!store_[floor_ids_[i]].dead) f(store_[floor_ids_[i]]);
  }
  /// Calls f(c) for each live constraint stored since the last clear_touched(), in the store's
  /// order, until f returns false.
  template <class F>
  void visit_touched(F&& f) const {
    for (std::size_t i = 0; i < touched_.size(); ++i) {
      if (touched_[i] != kChainMark) {
        if (!store_[touched_[i]].dead && !f(store_[touched_[i]])) return;
      } else if (static_cast<int>(i) == chain_touched_) {
        for (const Stored& c : chain_)
          if (!f(c)) return;
      }
    }
  }
  void clear_touched() {
    touched_.clear();
    chain_touched_ = -1;
  }

 private:
  static constexpr int kChainMark =
      -1;  // in touched_: the chain's block (live if at chain_touched_)

  void mark_dead(Stored& c);
  /// Enters store id `sid` in its target's index (or the floors).
  void index(int sid);
  /// adj_[v] less the dead constraints, which it drops (the others keep their order).
  const std::vector<StoredEdge>& live_into(int v) {
    return dead_into_[v] == 0 ? adj_[v] : drop_dead_into(v);
  }
  const std::vector<StoredEdge>& drop_dead_into(int v);

  const std::vector<char>& disc_;
  std::vector<Stored> store_;
  std::vector<std::vector<StoredEdge>> adj_;  // by target var: its constraints' entries, by id
  std::vector<int> dead_into_;  // by target var: dead ids in adj_ (live_into drops them)
  std::vector<int> floor_ids_;  // by id
  std::size_t dead_count_ = 0;
  std::vector<int> touched_;  // store ids added since the last propagation, and chain marks
  int chain_touched_ = -1;    // index in touched_ of the chain's live mark (-1: none)
  // The chain: its edges, each target variable's entries (sid -1) and the variables that have
  // some, and its place in the order: after every id below chain_pos_, before the others.
  std::vector<Stored> chain_;
  std::vector<std::vector<StoredEdge>> chain_into_;
  std::vector<int> chain_vars_;
  int chain_pos_ = 0;
};

}  // namespace tstsim::delegation::detail
