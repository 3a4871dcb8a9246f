// Tests delegation/constraint_store.h against a plain reference: a list of every constraint ever
// stored, scanned in full for each question. Random adds, kills, drops by node, disconnections
// and compactions; after each step every variable's live_into() must list exactly the
// reference's live constraints into it, in the order stored, with the inline fields (StoredEdge)
// equal to the stored constraint's, and connected() must agree with active().

#include "delegation/constraint_store.h"

#include <gtest/gtest.h>

#include <vector>

#include "des/random.h"

namespace tstsim::delegation::detail {
namespace {

/// The reference: every constraint with its current id (-1 once compacted away) and state.
struct RefConstraint {
  TConstraint c;
  int owner = -1;
  bool chain = false;
  bool dead = false;
  int sid = -1;
};

class StoreReference {
 public:
  explicit StoreReference(const std::vector<char>& disc) : disc_(disc) {}
  void add(const TConstraint& c, int owner, bool chain, int sid) {
    all_.push_back({c, owner, chain, false, sid});
  }
  void kill(int sid) {
    for (auto& r : all_)
      if (r.sid == sid) r.dead = true;
  }
  void drop_tagged(int node) {
    for (auto& r : all_)
      if (r.sid >= 0 && !r.chain && (r.c.n0 == node || r.c.n1 == node)) r.dead = true;
  }
  void renumber(const std::vector<int>& remap) {
    for (auto& r : all_) r.sid = r.sid >= 0 ? remap[r.sid] : -1;
  }
  /// Ids of the live (not dead, not compacted away) constraints into `v`, in the order stored.
  [[nodiscard]] std::vector<int> live_into(int v) const {
    std::vector<int> out;
    for (const auto& r : all_)
      if (r.sid >= 0 && !r.dead && r.c.to == v) out.push_back(r.sid);
    return out;
  }
  [[nodiscard]] const RefConstraint& by_sid(int sid) const {
    for (const auto& r : all_)
      if (r.sid == sid) return r;
    ADD_FAILURE() << "no constraint with id " << sid;
    return all_.front();
  }
  [[nodiscard]] bool active(const RefConstraint& r) const {
    return !r.dead && (r.c.n0 < 0 || disc_[r.c.n0] == 0) && (r.c.n1 < 0 || disc_[r.c.n1] == 0);
  }
  [[nodiscard]] std::vector<int> live_ids() const {
    std::vector<int> out;
    for (const auto& r : all_)
      if (r.sid >= 0 && !r.dead) out.push_back(r.sid);
    return out;
  }

 private:
  const std::vector<char>& disc_;
  std::vector<RefConstraint> all_;
};

// Every variable's live_into() (and into() after it) against the reference.
void expect_same_index(ConstraintStore& store, const StoreReference& ref, int num_vars, int step) {
  for (int v = 0; v < num_vars; ++v) {
    const std::vector<int> want = ref.live_into(v);
    const std::vector<StoredEdge>& got = store.live_into(v);
    ASSERT_EQ(got.size(), want.size()) << "variable " << v << " at step " << step;
    for (std::size_t i = 0; i < got.size(); ++i) {
      const StoredEdge& e = got[i];
      ASSERT_EQ(e.sid, want[i]) << "variable " << v << " entry " << i << " at step " << step;
      const RefConstraint& r = ref.by_sid(e.sid);
      const Stored& s = store.at(e.sid);
      EXPECT_EQ(e.from, r.c.from);
      EXPECT_EQ(e.w, r.c.w);
      EXPECT_EQ(e.tag0, r.c.n0);
      EXPECT_EQ(e.tag1, r.c.n1);
      EXPECT_EQ(e.from_owner, r.owner);
      EXPECT_EQ(s.to, v);
      EXPECT_FALSE(s.dead);
      EXPECT_EQ(store.connected(e), ref.active(r)) << "sid " << e.sid << " at step " << step;
      EXPECT_EQ(store.active(s), ref.active(r)) << "sid " << e.sid << " at step " << step;
    }
    EXPECT_EQ(store.into(v).size(), want.size()) << "variable " << v << " at step " << step;
  }
}

TEST(ConstraintStoreTest, IndexAgreesWithAPlainListUnderRandomChanges) {
  constexpr int kVars = 12, kNodes = 6;
  std::vector<char> disc(kNodes, 0);
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    des::RandomStream rng(seed);
    std::fill(disc.begin(), disc.end(), 0);
    ConstraintStore store(kVars, disc);
    StoreReference ref(disc);
    int compactions = 0;
    for (int step = 0; step < 3000; ++step) {
      const int op = static_cast<int>(rng.uniform_int(0, 99));
      if (op < 60) {
        TConstraint c;
        c.from = static_cast<int>(rng.uniform_int(-1, kVars - 1));
        c.to = static_cast<int>(rng.uniform_int(-1, kVars - 1));
        c.w = rng.uniform_int(-1000, 1000);
        c.n0 = static_cast<int>(rng.uniform_int(-1, kNodes - 1));
        c.n1 = static_cast<int>(rng.uniform_int(-1, kNodes - 1));
        const int owner = static_cast<int>(rng.uniform_int(-1, 3));
        const bool chain = rng.uniform_int(0, 3) == 0;
        const int sid = store.add(c, owner, chain);
        ref.add(c, owner, chain, sid);
      } else if (op < 85) {
        const std::vector<int> live = ref.live_ids();
        if (live.empty()) continue;
        const int sid = live[rng.uniform_int(0, static_cast<std::int64_t>(live.size()) - 1)];
        store.kill(sid);
        ref.kill(sid);
      } else if (op < 88) {
        const int node = static_cast<int>(rng.uniform_int(0, kNodes - 1));
        store.drop_tagged(node);
        ref.drop_tagged(node);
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
  }
}

}  // namespace
}  // namespace tstsim::delegation::detail
