// Property tests: the full checker, the incremental checker and the oracle agree on random
// networks, and every witness is a real negative cycle.
#include "tst/stn_oracle.h"

#include <gtest/gtest.h>

#include "tst/stn.h"

namespace tstsim::tst {
namespace {

// Small deterministic generator (SplitMix64) so the test needs nothing from des/.
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  std::int64_t uniform(std::int64_t lo, std::int64_t hi) {
    return lo + static_cast<std::int64_t>(next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
};

void expect_same(const StnResult& got, const StnResult& want, const Stn& stn,
                 const std::string& what) {
  ASSERT_EQ(got.consistent, want.consistent) << what;
  if (got.consistent) {
    EXPECT_EQ(got.earliest, want.earliest) << what;
    EXPECT_EQ(got.latest, want.latest) << what;
  } else {
    EXPECT_TRUE(is_negative_cycle(stn, got.witness)) << what;
    for (ConstraintId id : got.witness) EXPECT_TRUE(stn.is_active(id)) << what;
  }
}

TEST(StnOracle, OracleOnHandExample) {
  Stn stn;
  const VarId a = stn.add_variable("a");
  const VarId b = stn.add_variable("b");
  stn.add_interval(kOrigin, a, 1, 4);
  stn.add_interval(a, b, 2, 2);
  const StnResult r = oracle_check(stn);
  ASSERT_TRUE(r.consistent);
  EXPECT_EQ(r.earliest[b], 3);
  EXPECT_EQ(r.latest[b], 6);
  stn.add_constraint(b, kOrigin, -7);  // b >= 7
  const StnResult bad = oracle_check(stn);
  EXPECT_FALSE(bad.consistent);
  EXPECT_TRUE(is_negative_cycle(stn, bad.witness));
}

TEST(StnOracle, IsNegativeCycleRejectsNonCycles) {
  Stn stn;
  const VarId a = stn.add_variable("a");
  const VarId b = stn.add_variable("b");
  const ConstraintId ab = stn.add_constraint(a, b, -1);
  const ConstraintId ba = stn.add_constraint(b, a, 5);
  const ConstraintId bo = stn.add_constraint(b, kOrigin, -9);
  EXPECT_FALSE(is_negative_cycle(stn, {}));
  EXPECT_FALSE(is_negative_cycle(stn, {ab, ba}));  // closed but weight +4
  EXPECT_FALSE(is_negative_cycle(stn, {ab, bo}));  // not closed
  EXPECT_FALSE(is_negative_cycle(stn, {ab}));
}

// >= 1,000 random networks: full check == oracle (consistency, earliest, latest, witness).
TEST(StnOracle, RandomNetworksFullCheckAgrees) {
  Rng rng{12345};
  int inconsistent = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    Stn stn;
    const int n = static_cast<int>(rng.uniform(1, 12));
    for (int i = 0; i < n; ++i) stn.add_variable("v" + std::to_string(i));
    const int m = static_cast<int>(rng.uniform(0, 3 * n + 4));
    for (int k = 0; k < m; ++k) {
      const auto from = static_cast<VarId>(rng.uniform(0, n));
      const auto to = static_cast<VarId>(rng.uniform(0, n));
      stn.add_constraint(from, to, rng.uniform(-30, 60), Owner::tst(k % 4));
    }
    const StnResult want = oracle_check(stn);
    inconsistent += want.consistent ? 0 : 1;
    if (!want.consistent) {
      EXPECT_TRUE(is_negative_cycle(stn, want.witness));
    }
    expect_same(stn.check(), want, stn, "full, trial " + std::to_string(trial));
    expect_same(stn.solve(), want, stn, "solve, trial " + std::to_string(trial));
    EXPECT_EQ(stn.is_consistent(), want.consistent);
  }
  // The generator must exercise both outcomes.
  EXPECT_GT(inconsistent, 150);
  EXPECT_LT(inconsistent, 1350);
}

// Larger, sparser networks (long relaxation chains, the amortized parent-cycle search).
TEST(StnOracle, RandomLargerNetworksAgree) {
  Rng rng{4242};
  for (int trial = 0; trial < 200; ++trial) {
    Stn stn;
    const int n = static_cast<int>(rng.uniform(20, 60));
    for (int i = 0; i < n; ++i) stn.add_variable("v" + std::to_string(i));
    const int m = static_cast<int>(rng.uniform(n, 4 * n));
    for (int k = 0; k < m; ++k) {
      stn.add_constraint(static_cast<VarId>(rng.uniform(0, n)),
                         static_cast<VarId>(rng.uniform(0, n)), rng.uniform(-10, 100));
    }
    expect_same(stn.check(), oracle_check(stn), stn, "larger trial " + std::to_string(trial));
  }
}

// >= 1,000 random networks built with add_and_check: each step agrees with the oracle on the
// network with the candidate added; removals and re-checks stay correct.
TEST(StnOracle, RandomNetworksIncrementalAgrees) {
  Rng rng{777};
  int rejected = 0;
  for (int trial = 0; trial < 1200; ++trial) {
    Stn stn;
    Stn shadow;  // same active constraints, built with plain adds
    const int n = static_cast<int>(rng.uniform(1, 10));
    for (int i = 0; i < n; ++i) {
      stn.add_variable("v" + std::to_string(i));
      shadow.add_variable("v" + std::to_string(i));
    }
    const int m = static_cast<int>(rng.uniform(1, 4 * n + 4));
    std::vector<std::pair<ConstraintId, ConstraintId>> pairs;  // (stn id, shadow id)
    for (int k = 0; k < m; ++k) {
      const auto from = static_cast<VarId>(rng.uniform(0, n));
      const auto to = static_cast<VarId>(rng.uniform(0, n));
      const std::int64_t w = rng.uniform(-25, 60);
      const Owner owner = rng.uniform(0, 1) ? Owner::tst(k % 3) : Owner::platform("P1", k % 3);
      if (rng.uniform(0, 9) == 0) {
        // Occasionally a plain add (state becomes unknown if it violates the solution).
        pairs.push_back(
            {stn.add_constraint(from, to, w, owner), shadow.add_constraint(from, to, w, owner)});
        continue;
      }
      const ConstraintId sid = shadow.add_constraint(from, to, w, owner);
      const StnResult want = oracle_check(shadow);
      const AddResult got = stn.add_and_check(from, to, w, owner);
      const std::string what = "trial " + std::to_string(trial) + " step " + std::to_string(k);
      ASSERT_EQ(got.consistent, want.consistent) << what;
      if (got.consistent) {
        pairs.push_back({got.ids[0], sid});
      } else {
        ++rejected;
        EXPECT_TRUE(is_negative_cycle(stn, got.witness)) << what;
        EXPECT_FALSE(stn.is_active(got.ids[0])) << what;
        shadow.remove_constraint(sid);
      }
      if (rng.uniform(0, 6) == 0 && !pairs.empty()) {
        // Remove a random constraint from both.
        const auto idx =
            static_cast<std::size_t>(rng.uniform(0, static_cast<std::int64_t>(pairs.size()) - 1));
        stn.remove_constraint(pairs[idx].first);
        shadow.remove_constraint(pairs[idx].second);
        pairs.erase(pairs.begin() + static_cast<std::ptrdiff_t>(idx));
      }
    }
    const StnResult want = oracle_check(shadow);
    expect_same(stn.solve(), want, stn, "final solve, trial " + std::to_string(trial));
    expect_same(stn.check(), want, stn, "final check, trial " + std::to_string(trial));
    // Disconnect one owner's sub-network and re-check.
    stn.remove_owner(Owner::platform("P1", 1));
    shadow.remove_owner(Owner::platform("P1", 1));
    expect_same(stn.solve(), oracle_check(shadow), stn,
                "after remove_owner " + std::to_string(trial));
  }
  EXPECT_GT(rejected, 200);
}

}  // namespace
}  // namespace tstsim::tst
