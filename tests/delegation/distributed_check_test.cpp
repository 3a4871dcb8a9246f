// Tests delegation/distributed_check.h on its own: a few platforms, each with a constraint store
// and its part of the check, exchange the check's messages (encoded and decoded as on the wire)
// in order; the verdict and the labels are compared with the centralized STN oracle.

#include "delegation/distributed_check.h"

#include <gtest/gtest.h>

#include <deque>
#include <memory>
#include <tuple>
#include <vector>

#include "delegation/constraint_store.h"
#include "delegation/protocol.h"
#include "des/random.h"
#include "tst/stn.h"
#include "tst/stn_oracle.h"

namespace tstsim::delegation::detail {
namespace {

/// `to - from <= w` over variables 0..n-1 (kOriginVar: the origin).
struct Edge {
  int from = kOriginVar, to = kOriginVar;
  std::int64_t w = 0;
};

/// Platforms exchanging check messages through one in-order queue.
class Team {
 public:
  Team(int platforms, std::vector<int> owner) : owner_(std::move(owner)) {
    const int nv = static_cast<int>(owner_.size());
    for (int p = 0; p < platforms; ++p) {
      stores_.push_back(std::make_unique<ConstraintStore>(nv, no_nodes_));
      CheckPorts ports;
      ports.send = [this, p](int to, const wire::Msg& m) {
        queue_.emplace_back(p, to, wire::decode(wire::encode(m)));
        return true;
      };
      ports.watch = [this](int, int delta) { watched_ += delta; };
      ports.unreachable_platforms = [] { return std::vector<std::int64_t>{}; };
      ports.peer_unreachable = [](int) { FAIL() << "nobody is unreachable here"; };
      checks_.push_back(std::make_unique<DistributedCheck>(p, nv + 2, *stores_[p], ports));
    }
  }

  /// Where the agents keep `e`: with the owner of `to` (of `from` for a lower bound).
  [[nodiscard]] int store_of(const Edge& e) const {
    return e.to == kOriginVar ? owner_[e.from] : owner_[e.to];
  }
  [[nodiscard]] int owner_of(int v) const { return v == kOriginVar ? -1 : owner_[v]; }

  /// Stores `e` directly at its store owner (`tag`: the node it depends on, -1 or 0).
  void store(const Edge& e, int tag = -1) {
    (void)stores_[store_of(e)]->add({e.from, e.to, e.w, tag, -1}, owner_of(e.from));
  }
  /// Platform `poster` posts `e` to its store owner with its next check message.
  void post(int poster, const Edge& e, int tag = -1) {
    checks_[poster]->post(store_of(e), {e.from, e.to, e.w, tag, -1}, owner_of(e.from));
  }
  /// Removes every constraint tagged with node 0, stored or still waiting to be posted (what
  /// the agents do when a node's insertion is undone).
  void retract_tagged() {
    for (auto& st : stores_) st->drop_tagged(0);
    for (auto& c : checks_) c->drop_posts(0);
  }

  /// Runs check `id` from platform 0 until no message is left; returns whether it was
  /// consistent (and that it ended). `anchors`: variables of platform 0 watched for a raise
  /// coming back to them.
  bool run(std::uint32_t id, bool reset, std::uint32_t restore = 0,
           const std::vector<int>& anchors = {}) {
    std::vector<int> holders;
    for (int p = 1; p < static_cast<int>(checks_.size()); ++p) holders.push_back(p);
    checks_[0]->initiate(id, reset, restore, holders, anchors);
    int steps = 0;
    while (!queue_.empty()) {
      auto [from, to, m] = std::move(queue_.front());
      queue_.pop_front();
      ++messages;
      EXPECT_LT(++steps, 1'000'000);
      if (steps >= 1'000'000) break;
      DistributedCheck& c = *checks_[to];
      switch (m.perf) {
        case wire::Perf::kValues:
        case wire::Perf::kCheckReset:
          c.on_values(from, m);
          break;
        case wire::Perf::kCheckAck:
          c.on_ack(from, m);
          break;
        case wire::Perf::kInconsistent:
          c.on_inconsistent(m);
          break;
        default:
          ADD_FAILURE() << "unexpected message " << wire::perf_name(m.perf);
      }
    }
    EXPECT_TRUE(checks_[0]->done());
    return !checks_[0]->failed();
  }

  /// The label of `v` at its owner.
  [[nodiscard]] std::int64_t label(int v) const { return checks_[owner_[v]]->label(v); }
  /// Checks proven inconsistent by a raise coming back to an anchor (at platform 0).
  [[nodiscard]] std::uint64_t anchor_proofs() const { return checks_[0]->anchor_proofs(); }
  /// Some of platform 0's variables, drawn at random: the anchors of a check.
  [[nodiscard]] std::vector<int> some_anchors(des::RandomStream& rng) const {
    std::vector<int> out;
    for (int v = 0; v < static_cast<int>(owner_.size()); ++v)
      if (owner_[v] == 0 && rng.bernoulli(0.6)) out.push_back(v);
    return out;
  }
  int messages = 0;
  int watched_ = 0;

 private:
  std::vector<int> owner_;
  std::vector<char> no_nodes_ = std::vector<char>(1, 0);  // node 0, never disconnected
  std::vector<std::unique_ptr<ConstraintStore>> stores_;
  std::vector<std::unique_ptr<DistributedCheck>> checks_;
  std::deque<std::tuple<int, int, wire::Msg>> queue_;
};

/// The oracle's verdict on `edges` over `nv` variables that are all at or after the origin
/// (the check's labels start at 0).
tst::StnResult oracle(int nv, const std::vector<Edge>& edges) {
  tst::Stn stn;
  for (int v = 0; v < nv; ++v) {
    const tst::VarId id = stn.add_variable("v" + std::to_string(v));
    stn.add_constraint(id, tst::kOrigin, 0);  // origin - v <= 0
  }
  for (const Edge& e : edges) stn.add_constraint(e.from + 1, e.to + 1, e.w);
  return tst::oracle_check(stn);
}

void expect_agrees(Team& team, int nv, const std::vector<Edge>& edges, bool consistent,
                   const char* what) {
  const tst::StnResult r = oracle(nv, edges);
  ASSERT_EQ(consistent, r.consistent) << what;
  if (!consistent) return;
  for (int v = 0; v < nv; ++v) EXPECT_EQ(team.label(v), r.earliest[v + 1]) << what << " v" << v;
  EXPECT_EQ(team.watched_, 0) << what << ": every watch is released";
}

TEST(DistributedCheck, ChainAcrossPlatformsGivesEarliestTimes) {
  // v0 (P0) -> v1 (P1) -> v2 (P2): v1 >= v0 + 5, v2 >= v1 + 7, v0 >= 3.
  Team team(3, {0, 1, 2});
  const std::vector<Edge> edges{{0, kOriginVar, -3}, {1, 0, -5}, {2, 1, -7}};
  for (const Edge& e : edges) team.store(e);
  expect_agrees(team, 3, edges, team.run(1, true), "chain");
  EXPECT_EQ(team.label(2), 15);
}

TEST(DistributedCheck, NegativeCycleAcrossPlatformsIsInconsistent) {
  // v1 >= v0 + 5, v0 >= v1 - 4: a cycle of weight -1 over two platforms.
  Team team(2, {0, 1});
  const std::vector<Edge> edges{{1, 0, -5}, {0, 1, 4}};
  for (const Edge& e : edges) team.store(e);
  EXPECT_FALSE(team.run(1, true));
  expect_agrees(team, 2, edges, false, "cycle");
}

// A cycle of weight -1 over two platforms among 40 variables (hop bound 42): the hop bound
// proves it after about 20 laps; a raise coming back to anchor v0 proves it in the first lap.
// A cycle of weight 0 through the anchor brings back a raise that is not above v0's label:
// consistent, anchors or not.
TEST(DistributedCheck, AnchorProvesACycleThroughItWithinALap) {
  std::vector<int> owner(40, 1);
  owner[0] = 0;
  const std::vector<Edge> cycle{{1, 0, -5}, {0, 1, 4}};  // v1 >= v0 + 5, v0 >= v1 - 4
  Team by_hops(2, owner);
  for (const Edge& e : cycle) by_hops.store(e);
  EXPECT_FALSE(by_hops.run(1, true));
  EXPECT_EQ(by_hops.anchor_proofs(), 0U);
  Team by_anchor(2, owner);
  for (const Edge& e : cycle) by_anchor.store(e);
  EXPECT_FALSE(by_anchor.run(1, true, 0, {0}));
  EXPECT_EQ(by_anchor.anchor_proofs(), 1U);
  EXPECT_GT(by_hops.messages, 30);
  EXPECT_LE(by_anchor.messages, 4);

  const std::vector<Edge> tight{{1, 0, -5}, {0, 1, 5}, {0, kOriginVar, -3}};  // weight 0
  Team zero(2, owner);
  for (const Edge& e : tight) zero.store(e);
  expect_agrees(zero, 40, tight, zero.run(1, true, 0, {0}), "zero-weight cycle");
  EXPECT_EQ(zero.label(1), 8);
  // Incremental: the cycle closes only with the new constraint, posted from P0.
  Team later(2, owner);
  later.store(cycle[0]);
  ASSERT_TRUE(later.run(1, true));
  later.store({0, kOriginVar, -2});
  later.post(0, {0, 1, 4});  // stored at P1: the raise comes back through it
  EXPECT_FALSE(later.run(2, false, 0, {0}));
  EXPECT_EQ(later.anchor_proofs(), 1U);
}

TEST(DistributedCheck, UpperBoundBelowALabelIsInconsistent) {
  // v1 >= v0 + 10, v0 >= 2, v1 <= 11 (stored at P1, v0 owned by P0).
  Team team(2, {0, 1});
  const std::vector<Edge> edges{{1, 0, -10}, {0, kOriginVar, -2}, {kOriginVar, 1, 11}};
  for (const Edge& e : edges) team.store(e);
  EXPECT_FALSE(team.run(1, true));
  expect_agrees(team, 2, edges, false, "upper bound");
}

TEST(DistributedCheck, RandomNetworksAgreeWithTheOracle) {
  des::RandomStream rng(20261216);
  int consistent = 0, inconsistent = 0;
  std::uint64_t anchor_proofs = 0;
  const std::vector<int> none;
  for (int trial = 0; trial < 300; ++trial) {
    const int platforms = static_cast<int>(rng.uniform_int(1, 4));
    const int nv = static_cast<int>(rng.uniform_int(1, 7));
    std::vector<int> owner(nv);
    for (int& o : owner) o = static_cast<int>(rng.uniform_int(0, platforms - 1));
    Team team(platforms, owner);
    std::vector<Edge> edges;
    const int ne = static_cast<int>(rng.uniform_int(0, 2 * nv + 2));
    for (int i = 0; i < ne; ++i) {
      Edge e{static_cast<int>(rng.uniform_int(-1, nv - 1)),
             static_cast<int>(rng.uniform_int(-1, nv - 1)), rng.uniform_int(-20, 30)};
      if (e.from == e.to) continue;
      edges.push_back(e);
      // Half are posted by the owner of `from` (they travel in check messages).
      const int poster = e.from == kOriginVar ? 0 : owner[e.from];
      if (rng.bernoulli(0.5) && poster != team.store_of(e))
        team.post(poster, e);
      else
        team.store(e);
    }
    // Half of the checks watch anchors (the verdict must not depend on them).
    const bool ok = team.run(1, true, 0, rng.bernoulli(0.5) ? team.some_anchors(rng) : none);
    ok ? ++consistent : ++inconsistent;
    expect_agrees(team, nv, edges, ok, "first check");
    if (!ok) {
      anchor_proofs += team.anchor_proofs();
      continue;
    }
    // An incremental check after the initiator adds constraints (stored or posted by it).
    const int more = static_cast<int>(rng.uniform_int(1, 3));
    for (int i = 0; i < more; ++i) {
      Edge e{static_cast<int>(rng.uniform_int(-1, nv - 1)),
             static_cast<int>(rng.uniform_int(-1, nv - 1)), rng.uniform_int(-20, 30)};
      if (e.from == e.to) continue;
      edges.push_back(e);
      if (team.store_of(e) == 0)
        team.store(e);
      else
        team.post(0, e);
    }
    expect_agrees(team, nv, edges, team.run(2, false, 0, team.some_anchors(rng)),
                  "incremental check");
    anchor_proofs += team.anchor_proofs();
  }
  // Both verdicts occur often enough for the comparison to mean something. Most inconsistent
  // ones here are bounds below a label or end at the small hop bound; the anchors prove few.
  EXPECT_GT(consistent, 50);
  EXPECT_GT(inconsistent, 50);
  EXPECT_GT(anchor_proofs, 0U);
}

/// A random constraint over `nv` variables (from == to possible: the caller skips those).
Edge random_edge(des::RandomStream& rng, int nv) {
  return {static_cast<int>(rng.uniform_int(-1, nv - 1)),
          static_cast<int>(rng.uniform_int(-1, nv - 1)), rng.uniform_int(-20, 30)};
}

/// Adds `e` as platform 0 would for a node it inserts (stored or posted by it).
void add_from_initiator(Team& team, const Edge& e, int tag) {
  if (team.store_of(e) == 0)
    team.store(e, tag);
  else
    team.post(0, e, tag);
}

// An insertion (its constraints tagged with node 0) is checked incrementally, then removed
// again; the next check undoes the removed check's labels (restore) instead of starting from
// scratch and adds other constraints. Verdict and labels must be the oracle's for the network
// without the removed constraints, whether the removed check was consistent or not.
TEST(DistributedCheck, RestoreAfterAnUndoneInsertionAgreesWithTheOracle) {
  des::RandomStream rng(20261217);
  int undone_consistent = 0, undone_inconsistent = 0, mismatched_without_restore = 0;
  std::uint64_t anchor_proofs = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int platforms = static_cast<int>(rng.uniform_int(1, 4));
    const int nv = static_cast<int>(rng.uniform_int(2, 7));
    std::vector<int> owner(nv);
    for (int& o : owner) o = static_cast<int>(rng.uniform_int(0, platforms - 1));
    Team team(platforms, owner);
    std::vector<Edge> base;
    const int ne = static_cast<int>(rng.uniform_int(1, 2 * nv));
    for (int i = 0; i < ne; ++i) {
      const Edge e = random_edge(rng, nv);
      if (e.from == e.to) continue;
      base.push_back(e);
      team.store(e);
    }
    if (!team.run(1, true)) continue;
    expect_agrees(team, nv, base, true, "base");
    // The insertion: constraints that raise labels (and often close a negative cycle).
    std::vector<Edge> inserted = base;
    const int more = static_cast<int>(rng.uniform_int(1, 3));
    for (int i = 0; i < more; ++i) {
      Edge e = random_edge(rng, nv);
      if (e.from == e.to) continue;
      e.w -= 25;  // tight: raises labels
      inserted.push_back(e);
      add_from_initiator(team, e, 0);
    }
    const bool ok2 = team.run(2, false, 0, team.some_anchors(rng));
    expect_agrees(team, nv, inserted, ok2, "insertion");
    ok2 ? ++undone_consistent : ++undone_inconsistent;
    // Would the raised labels be wrong for the network without the insertion?
    const tst::StnResult before = oracle(nv, base);
    for (int v = 0; v < nv; ++v)
      if (team.label(v) != before.earliest[v + 1]) {
        ++mismatched_without_restore;
        break;
      }
    team.retract_tagged();
    SCOPED_TRACE("trial " + std::to_string(trial) +
                 (ok2 ? ": the insertion was consistent" : ": the insertion was inconsistent"));
    std::vector<Edge> next = base;
    const int later = static_cast<int>(rng.uniform_int(0, 2));
    for (int i = 0; i < later; ++i) {
      const Edge e = random_edge(rng, nv);
      if (e.from == e.to) continue;
      next.push_back(e);
      add_from_initiator(team, e, -1);
    }
    expect_agrees(team, nv, next, team.run(3, false, 2, team.some_anchors(rng)),
                  "after the restore");
    anchor_proofs += team.anchor_proofs();
  }
  EXPECT_GT(anchor_proofs, 10U);  // about one undone inconsistent insertion in six
  EXPECT_GT(undone_consistent, 30);
  EXPECT_GT(undone_inconsistent, 30);
  // The undone check raised labels often enough for the restore to matter.
  EXPECT_GT(mismatched_without_restore, 50);
}

// A platform that takes no part in the check being undone keeps its labels, and its journal
// of an older check must not be replayed by a later restore: P1 raises v1 in check 2; checks
// 3 and 4 are insertions at P0 undone in turn (4 and 5 restore 3); the second restore must
// leave v1 where check 2 put it. Replaying check 2's journal lowered v1 to 0 (the mismatch the
// allocator's oracle test found on seed 5).
TEST(DistributedCheck, RestoreKeepsTheLabelsOfAPlatformOutsideTheUndoneCheck) {
  Team team(2, {0, 1});
  std::vector<Edge> net{{0, kOriginVar, 0}};
  team.store(net[0]);
  ASSERT_TRUE(team.run(1, true));
  net.push_back({1, kOriginVar, -10});  // v1 >= 10, posted by P0: P1 takes part in check 2
  team.post(0, net.back());
  ASSERT_TRUE(team.run(2, false));
  expect_agrees(team, 2, net, true, "check 2");
  team.store({0, kOriginVar, -5}, 0);  // an insertion at P0 alone: P1 takes no part in check 3
  ASSERT_TRUE(team.run(3, false));
  team.retract_tagged();
  team.store({0, kOriginVar, -7}, 0);  // undone, then the next insertion restores check 3
  ASSERT_TRUE(team.run(4, false, 3));
  team.retract_tagged();
  ASSERT_TRUE(team.run(5, false, 3));  // and undone again
  expect_agrees(team, 2, net, true, "after the second restore");
  EXPECT_EQ(team.label(1), 10);
}

}  // namespace
}  // namespace tstsim::delegation::detail
