#pragma once
// A platform's constraint store: the difference constraints whose target variable the platform
// owns (posted to it or its own, timeline constraints included), indexed by target variable.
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
  bool chain = false;  ///< a timeline constraint (rebuilt with the timeline)
};

/// One entry of a variable's index: what a propagation reads of a stored constraint, kept inline
/// (a copy of store id `sid`'s fields, which never change but for `dead`), so visiting a
/// variable's constraints reads one contiguous array instead of gathering from the store.
struct StoredEdge {
  int sid = -1;
  int from = kOriginVar;
  int from_owner = -1;
  int tag0 = -1, tag1 = -1;
  std::int64_t w = 0;
};

/// The constraints one platform stores, by id (ids stay valid until compact()). A constraint
/// is active while it is not dead and none of the nodes it depends on is disconnected.
class ConstraintStore {
 public:
  /// `num_vars` agent variables; `disc` is the owner's view of disconnected nodes (per
  /// pre-order index) and must outlive the store.
  ConstraintStore(int num_vars, const std::vector<char>& disc);

  /// Stores `c` (`from_owner`: the platform owning c.from, -1 for the origin) and marks it
  /// touched; returns its id.
  int add(const TConstraint& c, int from_owner, bool chain);
  /// Marks constraint `sid` dead (nothing if it is already).
  void kill(int sid);
  /// Kills every live non-timeline constraint that depends on `node`.
  void drop_tagged(int node);
  /// When dead constraints are many, drops them and renumbers the rest: returns old id -> new
  /// id (-1: dropped), or an empty vector when nothing moved. Touched ids are renumbered here;
  /// ids kept elsewhere are the caller's to renumber.
  [[nodiscard]] std::vector<int> compact();

  /// Inline: the check's propagation asks it for every constraint it visits.
  [[nodiscard]] bool active(const Stored& c) const {
    return !c.dead && (c.tag0 < 0 || !disc_[c.tag0]) && (c.tag1 < 0 || !disc_[c.tag1]);
  }
  /// active() of an entry of live_into(), which holds no dead constraint: none of the nodes it
  /// depends on is disconnected.
  [[nodiscard]] bool connected(const StoredEdge& e) const {
    return (e.tag0 < 0 || !disc_[e.tag0]) && (e.tag1 < 0 || !disc_[e.tag1]);
  }
  [[nodiscard]] const Stored& at(int sid) const { return store_[sid]; }
  [[nodiscard]] const std::vector<Stored>& all() const { return store_; }
  [[nodiscard]] int num_vars() const { return static_cast<int>(adj_.size()); }
  /// The constraints whose target is variable `v`, in the order they were stored (dead ones
  /// included until live_into(v) or compact() drops them).
  [[nodiscard]] const std::vector<StoredEdge>& into(int v) const { return adj_[v]; }
  /// into(v) less the dead constraints, which it drops from the index (the others keep their
  /// order, so a propagation visits the live ones exactly as it would through into(v)).
  [[nodiscard]] const std::vector<StoredEdge>& live_into(int v);
  /// Ids of the constraints whose target is the origin (lower bounds `from >= -w`).
  [[nodiscard]] const std::vector<int>& floors() const { return floor_ids_; }
  /// Ids added since the last clear_touched().
  [[nodiscard]] const std::vector<int>& touched() const { return touched_; }
  void clear_touched() { touched_.clear(); }

 private:
  void mark_dead(Stored& c);
  /// Enters store id `sid` in its target's index (or the floors).
  void index(int sid);

  const std::vector<char>& disc_;
  std::vector<Stored> store_;
  std::vector<std::vector<StoredEdge>> adj_;  // by target var: its constraints' entries
  std::vector<int> dead_into_;  // by target var: dead ids in adj_ (live_into drops them)
  std::vector<int> floor_ids_;
  std::size_t dead_count_ = 0;
  std::vector<int> touched_;  // store ids added since the last propagation
};

}  // namespace tstsim::delegation::detail
