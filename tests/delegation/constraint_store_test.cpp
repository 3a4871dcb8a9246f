// Tests delegation/constraint_store.h against a plain reference: a list of every constraint ever
// stored, in the order stored, scanned in full for each question, where replacing the timeline's
// chain kills the chain's constraints and appends the new ones (what the store did before it kept
// the chain apart). Random adds, kills, drops by node, chain replacements and re-touches,
// disconnections, clears of the touched list and compactions; after each step every variable's
// visit_into(), the floors and the touched constraints must be exactly the reference's live ones,
// in its order, with the inline fields (StoredEdge) equal to the constraint's, and connected()
// must agree with active().
#include "delegation/constraint_store.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "des/random.h"

namespace tstsim::delegation::detail {
namespace {

/// The reference: every constraint with its current id (-1: a chain edge, or compacted away)
/// and state.
struct RefConstraint {
  TConstraint c;
  int owner = -1;
  bool chain = false;
  bool dead = false;
  int sid = -1;
  bool touched = false;  ///< stored since the last clear of the touched list
};

class StoreReference {
 public:
  explicit StoreReference(const std::vector<char>& disc) : disc_(disc) {}
  void add(const TConstraint& c, int owner, int sid) {
    all_.push_back({c, owner, false, false, sid, true});
  }
  void kill(int sid) {
    for (auto& r : all_)
      if (!r.chain && r.sid == sid) r.dead = true;
  }
  void drop_tagged(int node) {
    for (auto& r : all_)
      if (!r.chain && r.sid >= 0 && (r.c.n0 == node || r.c.n1 == node)) r.dead = true;
  }
  void replace_chain(const std::vector<TConstraint>& edges, int owner) {
    for (auto& r : all_)
      if (r.chain) r.dead = true;
    for (const TConstraint& c : edges) all_.push_back({c, owner, true, false, -1, true});
  }
  void touch_chain() {
    std::vector<TConstraint> edges;
    int owner = -1;
    for (const auto& r : all_)
      if (r.chain && !r.dead) {
        edges.push_back(r.c);
        owner = r.owner;
      }
    replace_chain(edges, owner);
  }
  void clear_touched() {
    for (auto& r : all_) r.touched = false;
  }
  void renumber(const std::vector<int>& remap) {
    for (auto& r : all_)
      if (!r.chain) r.sid = r.sid >= 0 ? remap[r.sid] : -1;
  }
  [[nodiscard]] bool live(const RefConstraint& r) const {
    return !r.dead && (r.chain || r.sid >= 0);
  }
  /// The live constraints into `v` (kOriginVar: the floors), in the order stored.
  [[nodiscard]] std::vector<const RefConstraint*> live_into(int v) const {
    std::vector<const RefConstraint*> out;
    for (const auto& r : all_)
      if (live(r) && r.c.to == v) out.push_back(&r);
    return out;
  }
  [[nodiscard]] std::vector<const RefConstraint*> touched() const {
    std::vector<const RefConstraint*> out;
    for (const auto& r : all_)
      if (live(r) && r.touched) out.push_back(&r);
    return out;
  }
  [[nodiscard]] std::vector<const RefConstraint*> chain() const {
    std::vector<const RefConstraint*> out;
    for (const auto& r : all_)
      if (live(r) && r.chain) out.push_back(&r);
    return out;
  }
  [[nodiscard]] bool active(const RefConstraint& r) const {
    return !r.dead && (r.c.n0 < 0 || disc_[r.c.n0] == 0) && (r.c.n1 < 0 || disc_[r.c.n1] == 0);
  }
  [[nodiscard]] std::vector<int> live_ids() const {
    std::vector<int> out;
    for (const auto& r : all_)
      if (!r.chain && r.sid >= 0 && !r.dead) out.push_back(r.sid);
    return out;
  }

 private:
  const std::vector<char>& disc_;
  std::vector<RefConstraint> all_;
};

void expect_same(const Stored& s, const RefConstraint& r, const std::string& where) {
  EXPECT_EQ(s.from, r.c.from) << where;
  EXPECT_EQ(s.to, r.c.to) << where;
  EXPECT_EQ(s.w, r.c.w) << where;
  EXPECT_EQ(s.tag0, r.c.n0) << where;
  EXPECT_EQ(s.tag1, r.c.n1) << where;
  EXPECT_EQ(s.from_owner, r.owner) << where;
  EXPECT_EQ(s.chain, r.chain) << where;
  EXPECT_FALSE(s.dead) << where;
}

// Every variable's visit_into(), the floors, the touched constraints and the chain against the
// reference.
void expect_same_index(ConstraintStore& store, const StoreReference& ref, int num_vars, int step) {
  const std::string at = " at step " + std::to_string(step);
  for (int v = 0; v < num_vars; ++v) {
    const std::vector<const RefConstraint*> want = ref.live_into(v);
    std::vector<StoredEdge> got;
    store.visit_into(v, [&](const StoredEdge& e) {
      got.push_back(e);
      return true;
    });
    ASSERT_EQ(got.size(), want.size()) << "variable " << v << at;
    for (std::size_t i = 0; i < got.size(); ++i) {
      const StoredEdge& e = got[i];
      const RefConstraint& r = *want[i];
      const std::string where =
          "variable " + std::to_string(v) + " entry " + std::to_string(i) + at;
      ASSERT_EQ(e.sid, r.chain ? -1 : r.sid) << where;
      EXPECT_EQ(e.from, r.c.from) << where;
      EXPECT_EQ(e.w, r.c.w) << where;
      EXPECT_EQ(e.tag0, r.c.n0) << where;
      EXPECT_EQ(e.tag1, r.c.n1) << where;
      EXPECT_EQ(e.from_owner, r.owner) << where;
      EXPECT_EQ(store.connected(e), ref.active(r)) << where;
      if (!r.chain) {
        expect_same(store.at(e.sid), r, where);
        EXPECT_EQ(store.active(store.at(e.sid)), ref.active(r)) << where;
      }
    }
    if (!want.empty()) {
      EXPECT_TRUE(store.has_into(v)) << "variable " << v << at;
    }
  }
  const auto same_list = [&](const std::vector<Stored>& got,
                             const std::vector<const RefConstraint*>& want, const char* what) {
    ASSERT_EQ(got.size(), want.size()) << what << at;
    for (std::size_t i = 0; i < got.size(); ++i)
      expect_same(got[i], *want[i], std::string(what) + " entry " + std::to_string(i) + at);
  };
  std::vector<Stored> floors, touched;
  store.visit_floors([&](const Stored& c) { floors.push_back(c); });
  store.visit_touched([&](const Stored& c) {
    touched.push_back(c);
    return true;
  });
  same_list(floors, ref.live_into(kOriginVar), "floors");
  same_list(touched, ref.touched(), "touched");
  same_list(store.chain(), ref.chain(), "chain");
}

TConstraint random_constraint(des::RandomStream& rng, int vars, int nodes) {
  TConstraint c;
  c.from = static_cast<int>(rng.uniform_int(-1, vars - 1));
  c.to = static_cast<int>(rng.uniform_int(-1, vars - 1));
  c.w = rng.uniform_int(-1000, 1000);
  c.n0 = static_cast<int>(rng.uniform_int(-1, nodes - 1));
  c.n1 = static_cast<int>(rng.uniform_int(-1, nodes - 1));
  return c;
}

TEST(ConstraintStoreTest, IndexAgreesWithAPlainListUnderRandomChanges) {
  constexpr int kVars = 12, kNodes = 6;
  std::vector<char> disc(kNodes, 0);
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    des::RandomStream rng(seed);
    std::fill(disc.begin(), disc.end(), 0);
    ConstraintStore store(kVars, disc);
    StoreReference ref(disc);
    int compactions = 0, chains = 0;
    for (int step = 0; step < 3000; ++step) {
      const int op = static_cast<int>(rng.uniform_int(0, 99));
      if (op < 50) {
        const TConstraint c = random_constraint(rng, kVars, kNodes);
        const int owner = static_cast<int>(rng.uniform_int(-1, 3));
        const int sid = store.add(c, owner);
        ref.add(c, owner, sid);
      } else if (op < 72) {
        const std::vector<int> live = ref.live_ids();
        if (live.empty()) continue;
        const int sid = live[rng.uniform_int(0, static_cast<std::int64_t>(live.size()) - 1)];
        store.kill(sid);
        ref.kill(sid);
      } else if (op < 75) {
        const int node = static_cast<int>(rng.uniform_int(0, kNodes - 1));
        store.drop_tagged(node);
        ref.drop_tagged(node);
      } else if (op < 81) {
        std::vector<TConstraint> edges(static_cast<std::size_t>(rng.uniform_int(0, 6)));
        for (TConstraint& c : edges) c = random_constraint(rng, kVars, kNodes);
        const int owner = static_cast<int>(rng.uniform_int(0, 3));
        store.replace_chain(edges, owner);
        ref.replace_chain(edges, owner);
        ++chains;
      } else if (op < 85) {
        store.touch_chain();
        ref.touch_chain();
      } else if (op < 88) {
        store.clear_touched();
        ref.clear_touched();
      } else if (op < 92) {
        const auto node = static_cast<std::size_t>(rng.uniform_int(0, kNodes - 1));
        disc[node] = static_cast<char>(disc[node] == 0 ? 1 : 0);
      } else {
        const std::vector<int> remap = store.compact();
        if (!remap.empty()) {
          ++compactions;
          ref.renumber(remap);
        }
      }
      if (step % 7 == 0) expect_same_index(store, ref, kVars, step);
      if (HasFatalFailure()) return;
    }
    expect_same_index(store, ref, kVars, -1);
    EXPECT_GT(compactions, 0) << "seed " << seed << ": compact() never ran";
    EXPECT_GT(chains, 50) << "seed " << seed;
  }
}

}  // namespace
}  // namespace tstsim::delegation::detail
