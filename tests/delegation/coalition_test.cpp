// Coalition nodes (docs/delegation.md "Coalition nodes"): the minimal covers against an
// enumeration of every subset, hand-built instances with their optimum worked out by hand.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "delegation/allocator.h"
#include "delegation/coalition.h"
#include "des/random.h"
#include "scenarios/mrta/mrta_instance.h"
#include "test_scenarios.h"
#include "tests/test_scale.h"

namespace tstsim::delegation {
namespace {

using testing::airborne_member;
using testing::one_operator;
using testing::Scenario;
using testing::test_config;

constexpr std::int64_t kS = 1'000'000'000;

// ---------------------------------------------------------------------------------------------
// minimal_covers

/// Every subset of `bids` (bit masks over their indices) that covers, is minimal and within the
/// size bounds, as sorted platform-id lists: an enumeration sharing no code with minimal_covers.
std::vector<std::vector<int>> covers_by_subsets(const std::vector<CoalitionBid>& bids,
                                                int num_covers, int min_size, int max_size) {
  const std::uint64_t all = (std::uint64_t{1} << num_covers) - 1;
  const int m = static_cast<int>(bids.size());
  auto held = [&](std::uint32_t set) {
    std::uint64_t h = 0;
    for (int i = 0; i < m; ++i)
      if (set >> i & 1U) h |= bids[i].skills;
    return h & all;
  };
  std::vector<std::vector<int>> out;
  for (std::uint32_t set = 1; set < (1U << m); ++set) {
    const int size = __builtin_popcount(set);
    if (size < min_size || (max_size > 0 && size > max_size) || held(set) != all) continue;
    bool minimal = true;
    for (int i = 0; i < m; ++i)
      if ((set >> i & 1U) && size > 1 && held(set & ~(1U << i)) == all) minimal = false;
    if (!minimal) continue;
    std::vector<int> pids;
    for (int i = 0; i < m; ++i)
      if (set >> i & 1U) pids.push_back(bids[i].pid);
    std::sort(pids.begin(), pids.end());
    out.push_back(pids);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(CoalitionCoversTest, EqualEveryMinimalSubsetWithinTheBoundsInBidOrder) {
  des::RandomStream rng(7);
  int with_covers = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const int num_covers = static_cast<int>(rng.uniform_int(0, 4));
    const int m = static_cast<int>(rng.uniform_int(0, 6));
    std::vector<CoalitionBid> bids;
    for (int i = 0; i < m; ++i)
      bids.push_back({static_cast<int>(rng.uniform_int(0, 9)) * 10 + i, rng.uniform_int(0, 5),
                      static_cast<std::uint64_t>(rng.uniform_int(0, (1 << num_covers) - 1))});
    const int min_size = static_cast<int>(rng.uniform_int(1, 3));
    const int max_size = static_cast<int>(rng.uniform_int(0, 3));
    const auto got = minimal_covers(bids, num_covers, min_size, max_size);
    auto sorted = got;
    std::sort(sorted.begin(), sorted.end());
    ASSERT_EQ(sorted, covers_by_subsets(bids, num_covers, min_size, max_size)) << "trial " << trial;
    with_covers += got.empty() ? 0 : 1;
    // Order: largest bid, then the sum of the bids, of consecutive covers never decreases.
    auto key = [&](const std::vector<int>& c) {
      std::int64_t worst = 0, sum = 0;
      for (int p : c)
        for (const auto& b : bids)
          if (b.pid == p) worst = std::max(worst, b.bid), sum += b.bid;
      return std::pair{worst, sum};
    };
    for (std::size_t i = 1; i < got.size(); ++i)
      ASSERT_LE(key(got[i - 1]), key(got[i])) << "trial " << trial;
    for (const auto& c : got) ASSERT_TRUE(std::is_sorted(c.begin(), c.end()));
  }
  EXPECT_GT(with_covers, 500);
}

// ---------------------------------------------------------------------------------------------
// Hand-built instances

/// Places L0..L3; each platform's travel between two different places is `fly_s[p][place]`
/// from its start to that place, 50 s between any other two; the coalition node's duration on
/// each platform is `dur_s[p]`.
struct Hand {
  Scenario sc;
  std::vector<std::string> names;
};

Hand hand(const std::vector<std::vector<std::string>>& caps, const std::vector<std::string>& start,
          const std::vector<std::vector<double>>& to_s) {
  Hand h{testing::four_place_scenario(caps, start, to_s), {}};
  for (const TeamMember& m : h.sc.team) h.names.push_back(m.model.name);
  return h;
}

/// A coalition action at `place` (deliver-box from and to it) under `parent`.
tst::NodeId coalition_action(Scenario& sc, tst::NodeId parent, const std::string& place,
                             std::vector<std::string> covers, int min_size = 1, int max_size = 0) {
  const tst::NodeId id = sc.tst.add_action(parent, "deliver-box");
  sc.tst.set_param(id, "from", tst::Param::of_text(place));
  sc.tst.set_param(id, "to", tst::Param::of_text(place));
  sc.tst.node(id).capabilities = {"fly", "carry-box"};
  sc.tst.node(id).coalition = tst::Coalition{std::move(covers), min_size, max_size};
  return id;
}

void set_duration(Scenario& sc, const std::string& platform, const std::string& place, double s) {
  sc.cost.set_duration(platform, "deliver-box@" + place + ">" + place, s);
}

/// One allocation; every answer it returns must pass the independent verifier.
AllocationResult run(const Scenario& sc, Strategy s = Strategy::kAuction,
                     Backtracking b = Backtracking::kBackjump) {
  AllocationResult r =
      allocate_mission(sc.tst, sc.team, one_operator(), sc.model(), test_config(s, b, 1));
  if (r.status == AllocationStatus::kAllocated) {
    const verify::Verdict v = testing::verify_answer(sc, r);
    EXPECT_TRUE(v.ok()) << to_string(s) << " " << to_string(b) << ": " << v.text;
  }
  return r;
}

const ScheduledNode& scheduled(const AllocationResult& r, tst::NodeId id) {
  for (const auto& s : r.schedule)
    if (s.node == id) return s;
  ADD_FAILURE() << "node " << id << " not scheduled";
  return r.schedule.front();
}

const std::vector<Strategy> kStrategies{Strategy::kAuction, Strategy::kRandom,
                                        Strategy::kExhaustive};
const std::vector<Backtracking> kBacktracking{Backtracking::kBackjump,
                                              Backtracking::kChronological};

TEST(CoalitionTest, ANodeThatNeedsTwoPlatformsStartsWhenTheLastArrivesAndLastsAsTheSlowest) {
  // P1 (camera) is 5 s from L2 and takes 10 s; P2 (relay) is 30 s away and takes 20 s: the node
  // starts at 30 s and ends at 50 s, in both timelines.
  Hand h = hand({{"camera"}, {"relay"}}, {"L0", "L1"}, {{0, 50, 5, 50}, {50, 0, 30, 50}});
  const tst::NodeId root = h.sc.tst.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId n = coalition_action(h.sc, root, "L2", {"camera", "relay"});
  set_duration(h.sc, "P1", "L2", 10);
  set_duration(h.sc, "P2", "L2", 20);
  for (Strategy s : kStrategies)
    for (Backtracking b : kBacktracking) {
      const AllocationResult r = run(h.sc, s, b);
      ASSERT_EQ(r.status, AllocationStatus::kAllocated) << to_string(s) << " " << to_string(b);
      EXPECT_EQ(r.allocation.at(n), "P1");
      EXPECT_EQ(r.members.at(n), (std::vector<std::string>{"P1", "P2"}));
      EXPECT_EQ(scheduled(r, n).members, (std::vector<std::string>{"P1", "P2"}));
      EXPECT_EQ(scheduled(r, n).start_ns, 30 * kS);
      EXPECT_EQ(scheduled(r, n).end_ns, 50 * kS);
      EXPECT_EQ(r.timelines.at("P1"), (std::vector<tst::NodeId>{n}));
      EXPECT_EQ(r.timelines.at("P2"), (std::vector<tst::NodeId>{n}));
      EXPECT_EQ(r.makespan_ns, 50 * kS);
    }
}

TEST(CoalitionTest, OnePlatformCoveringBothSkillsBeatsTwo) {
  // P1 holds camera and relay, 5 s away; P2 (camera) 5 s, P3 (relay) 100 s: P1 alone, 15 s.
  // {P1, P2} covers too but is not minimal.
  Hand h = hand({{"camera", "relay"}, {"camera"}, {"relay"}}, {"L0", "L1", "L3"},
                {{0, 50, 5, 50}, {50, 0, 5, 50}, {50, 50, 100, 0}});
  const tst::NodeId root = h.sc.tst.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId n = coalition_action(h.sc, root, "L2", {"camera", "relay"});
  for (const std::string& p : h.names) set_duration(h.sc, p, "L2", 10);
  for (Strategy s : kStrategies)
    for (Backtracking b : kBacktracking) {
      const AllocationResult r = run(h.sc, s, b);
      ASSERT_EQ(r.status, AllocationStatus::kAllocated) << to_string(s) << " " << to_string(b);
      if (s == Strategy::kRandom) continue;  // any minimal cover
      EXPECT_EQ(r.members.at(n), (std::vector<std::string>{"P1"}));
      EXPECT_EQ(r.timelines.count("P2"), 0U);
      EXPECT_EQ(r.makespan_ns, 15 * kS);
    }
}

TEST(CoalitionTest, ASizeBoundExcludesTheCoversOutsideIt) {
  // As above with at least two members: {P1, P2} is not minimal (P1 alone covers), so the only
  // cover is {P2, P3}: P3 needs 100 s, the node ends at 110 s.
  Hand h = hand({{"camera", "relay"}, {"camera"}, {"relay"}}, {"L0", "L1", "L3"},
                {{0, 50, 5, 50}, {50, 0, 5, 50}, {50, 50, 100, 0}});
  const tst::NodeId root = h.sc.tst.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId n = coalition_action(h.sc, root, "L2", {"camera", "relay"}, 2, 3);
  for (const std::string& p : h.names) set_duration(h.sc, p, "L2", 10);
  for (Strategy s : kStrategies)
    for (Backtracking b : kBacktracking) {
      const AllocationResult r = run(h.sc, s, b);
      ASSERT_EQ(r.status, AllocationStatus::kAllocated) << to_string(s) << " " << to_string(b);
      EXPECT_EQ(r.members.at(n), (std::vector<std::string>{"P2", "P3"}));
      EXPECT_EQ(r.allocation.at(n), "P2");
      EXPECT_EQ(r.makespan_ns, 110 * kS);
    }
  // At most one member, and no platform holds both: no allocation.
  Hand h2 = hand({{"camera"}, {"relay"}}, {"L0", "L1"}, {{0, 50, 5, 50}, {50, 0, 30, 50}});
  const tst::NodeId root2 = h2.sc.tst.add_root(tst::NodeKind::kConcurrent);
  (void)coalition_action(h2.sc, root2, "L2", {"camera", "relay"}, 1, 1);
  for (const std::string& p : h2.names) set_duration(h2.sc, p, "L2", 10);
  for (Strategy s : kStrategies)
    for (Backtracking b : kBacktracking)
      EXPECT_EQ(run(h2.sc, s, b).status, AllocationStatus::kNoAllocation)
          << to_string(s) << " " << to_string(b);
}

TEST(CoalitionTest, NoCoverMeansNoAllocation) {
  // Nobody holds thermal.
  Hand h = hand({{"camera"}, {"relay"}}, {"L0", "L1"}, {{0, 50, 5, 50}, {50, 0, 30, 50}});
  const tst::NodeId root = h.sc.tst.add_root(tst::NodeKind::kSequence);
  const tst::NodeId a = h.sc.tst.add_action(root, "deliver-box");
  h.sc.tst.set_param(a, "from", tst::Param::of_text("L0"));
  h.sc.tst.set_param(a, "to", tst::Param::of_text("L1"));
  h.sc.cost.set_duration("P1", "deliver-box@L0>L1", 50);
  h.sc.cost.set_duration("P2", "deliver-box@L0>L1", 50);
  (void)coalition_action(h.sc, root, "L2", {"camera", "thermal"});
  for (const std::string& p : h.names) set_duration(h.sc, p, "L2", 10);
  for (Strategy s : kStrategies)
    for (Backtracking b : kBacktracking) {
      const AllocationResult r = run(h.sc, s, b);
      EXPECT_EQ(r.status, AllocationStatus::kNoAllocation) << to_string(s) << " " << to_string(b);
      EXPECT_TRUE(r.members.empty());
    }
}

TEST(CoalitionTest, TwoCoalitionsShareAMemberInSequence) {
  // N1 at L2 needs camera and relay, then N2 at L3 needs camera: P1 (camera) does both, P2
  // (relay) only N1. P1: 5 s to L2, 10 s there, 50 s to L3, 10 s: N2 ends at 75 s... but N1
  // waits for P2 (30 s): N1 30..40 (P2 takes 10 s too), N2 90..100.
  Hand h = hand({{"camera"}, {"relay"}}, {"L0", "L1"}, {{0, 50, 5, 50}, {50, 0, 30, 50}});
  const tst::NodeId root = h.sc.tst.add_root(tst::NodeKind::kSequence);
  const tst::NodeId n1 = coalition_action(h.sc, root, "L2", {"camera", "relay"});
  const tst::NodeId n2 = coalition_action(h.sc, root, "L3", {"camera"});
  for (const std::string& p : h.names) {
    set_duration(h.sc, p, "L2", 10);
    set_duration(h.sc, p, "L3", 10);
  }
  for (Strategy s : kStrategies)
    for (Backtracking b : kBacktracking) {
      const AllocationResult r = run(h.sc, s, b);
      ASSERT_EQ(r.status, AllocationStatus::kAllocated) << to_string(s) << " " << to_string(b);
      EXPECT_EQ(r.members.at(n1), (std::vector<std::string>{"P1", "P2"}));
      EXPECT_EQ(r.members.at(n2), (std::vector<std::string>{"P1"}));
      EXPECT_EQ(r.timelines.at("P1"), (std::vector<tst::NodeId>{n1, n2}));
      EXPECT_EQ(scheduled(r, n1).start_ns, 30 * kS);
      EXPECT_EQ(scheduled(r, n2).start_ns, 90 * kS);
      EXPECT_EQ(r.makespan_ns, 100 * kS);
    }
}

TEST(CoalitionTest, TheCoverIsPricedAsAWholeNotByItsMembersSoloBids) {
  // Covers of {camera, relay}: {P1, P2} and {P3}. P1 (camera) is 5 s away and takes 50 s (solo
  // 55 s); P2 (relay) is 50 s away and takes 5 s (solo 55 s); P3 (both) is 40 s away and takes
  // 20 s (60 s). Ranked by the members' solo bids {P1, P2} comes first (largest bid 55 s < 60 s),
  // but together its node starts when P2 arrives (50 s) and lasts as P1 does (50 s): 100 s.
  // Priced as a whole, {P3} wins: 60 s, the optimum.
  Hand h = hand({{"camera"}, {"relay"}, {"camera", "relay"}}, {"L0", "L1", "L3"},
                {{0, 50, 5, 50}, {50, 0, 50, 50}, {50, 50, 40, 0}});
  const tst::NodeId root = h.sc.tst.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId n = coalition_action(h.sc, root, "L2", {"camera", "relay"});
  set_duration(h.sc, "P1", "L2", 50);
  set_duration(h.sc, "P2", "L2", 5);
  set_duration(h.sc, "P3", "L2", 20);
  // The oracle: the exhaustive strategy (equal to brute force in the property test below).
  const AllocationResult best = run(h.sc, Strategy::kExhaustive);
  ASSERT_EQ(best.status, AllocationStatus::kAllocated);
  EXPECT_EQ(best.makespan_ns, 60 * kS);
  for (const BidRule rule : {BidRule::kMarginal, BidRule::kNetwork, BidRule::kTrial})
    for (Backtracking b : kBacktracking) {
      AllocationConfig c = test_config(Strategy::kAuction, b, 1);
      c.bid = rule;
      const AllocationResult r =
          allocate_mission(h.sc.tst, h.sc.team, one_operator(), h.sc.model(), c);
      ASSERT_EQ(r.status, AllocationStatus::kAllocated) << to_string(rule);
      EXPECT_TRUE(testing::verify_answer(h.sc, r).ok()) << to_string(rule);
      EXPECT_EQ(r.members.at(n), (std::vector<std::string>{"P3"})) << to_string(rule);
      EXPECT_EQ(r.makespan_ns, best.makespan_ns) << to_string(rule);
      EXPECT_EQ(r.timelines.count("P1"), 0U) << to_string(rule);
    }
}

TEST(CoalitionTest, TheTrialRulePricesTheMembersPositionsOfACoverTogether) {
  // A (camera, at L3, 50 s from P1) is allocated first: P1's timeline is [A], 50..60 s. Then N
  // at L2 needs camera and relay: P1 is 5 s from L2 and P2 (relay) 100 s. P1's own estimate
  // puts N before A (its completion 75 s against 120 s), where N waits for P2 until 100 s and
  // A ends at 170 s. Priced together (--bid trial), N goes after A: N 110..120 s, the optimum.
  // (N is under a concurrent node of its own, so that A stays first in the allocation order:
  // a coalition action directly under the root would be auctioned first.)
  Hand h = hand({{"camera"}, {"relay"}}, {"L0", "L1"}, {{0, 50, 5, 50}, {50, 0, 100, 50}});
  const tst::NodeId root = h.sc.tst.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId a = h.sc.tst.add_action(root, "deliver-box");
  h.sc.tst.set_param(a, "from", tst::Param::of_text("L3"));
  h.sc.tst.set_param(a, "to", tst::Param::of_text("L3"));
  h.sc.tst.node(a).capabilities = {"fly", "carry-box", "camera"};
  const tst::NodeId group = h.sc.tst.add_node(root, tst::NodeKind::kConcurrent);
  const tst::NodeId n = coalition_action(h.sc, group, "L2", {"camera", "relay"});
  for (const std::string& p : h.names) {
    set_duration(h.sc, p, "L2", 10);
    set_duration(h.sc, p, "L3", 10);
  }
  const AllocationResult best = run(h.sc, Strategy::kExhaustive);
  ASSERT_EQ(best.status, AllocationStatus::kAllocated);
  EXPECT_EQ(best.makespan_ns, 120 * kS);
  for (const BidRule rule : {BidRule::kMarginal, BidRule::kTrial})
    for (Backtracking b : kBacktracking) {
      AllocationConfig c = test_config(Strategy::kAuction, b, 1);
      c.bid = rule;
      const AllocationResult r =
          allocate_mission(h.sc.tst, h.sc.team, one_operator(), h.sc.model(), c);
      ASSERT_EQ(r.status, AllocationStatus::kAllocated) << to_string(rule);
      EXPECT_TRUE(testing::verify_answer(h.sc, r).ok()) << to_string(rule);
      EXPECT_EQ(r.members.at(n), (std::vector<std::string>{"P1", "P2"}));
      if (rule == BidRule::kMarginal) {  // the first consistent tuple, by the estimates
        EXPECT_EQ(r.timelines.at("P1"), (std::vector<tst::NodeId>{n, a}));
        EXPECT_EQ(r.makespan_ns, 170 * kS);
      } else {
        EXPECT_EQ(r.timelines.at("P1"), (std::vector<tst::NodeId>{a, n}));
        EXPECT_EQ(scheduled(r, n).start_ns, 110 * kS);
        EXPECT_EQ(r.makespan_ns, best.makespan_ns);
      }
    }
}

TEST(CoalitionTest, UnderAConcurrentNodeTheCoalitionNodesAreAuctionedFirst) {
  // S at L3 needs a camera; C at L2 needs camera and relay, which only P1 holds (its one minimal
  // cover is {P1}). P1 starts 10 s from both, P2 (camera) 20 s from L3; L2-L3 is 50 s. In the
  // TST's order S is auctioned first and goes to P1, the nearer (S 10..20 s); C then has only
  // P1, 20 s away from S (through L0, the metric closure): C 40..50 s. Auctioned first
  // (allocation_order), C takes P1 (10..20 s), and S goes to P2 (20..30 s): 30 s, the brute
  // force's optimum.
  Hand h =
      hand({{"camera", "relay"}, {"camera"}}, {"L0", "L1"}, {{0, 50, 10, 10}, {50, 0, 50, 20}});
  const tst::NodeId root = h.sc.tst.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId s = h.sc.tst.add_action(root, "deliver-box");
  h.sc.tst.set_param(s, "from", tst::Param::of_text("L3"));
  h.sc.tst.set_param(s, "to", tst::Param::of_text("L3"));
  h.sc.tst.node(s).capabilities = {"fly", "carry-box", "camera"};
  const tst::NodeId c = coalition_action(h.sc, root, "L2", {"camera", "relay"});
  for (const std::string& p : h.names) {
    set_duration(h.sc, p, "L2", 10);
    set_duration(h.sc, p, "L3", 10);
  }
  const testing::BruteForce bf = testing::brute_force(h.sc);
  ASSERT_TRUE(bf.feasible);
  EXPECT_EQ(bf.best, 30 * kS);
  // The paper's rule keeps the TST's order (only the rules that price by trials reorder): the
  // greedy choice of S blocks C.
  AllocationConfig paper_cfg = test_config(Strategy::kAuction, Backtracking::kBackjump, 1);
  paper_cfg.bid = BidRule::kMarginal;  // the premise: the paper's bid, in the TST's order
  const AllocationResult paper =
      allocate_mission(h.sc.tst, h.sc.team, one_operator(), h.sc.model(), paper_cfg);
  ASSERT_EQ(paper.status, AllocationStatus::kAllocated);
  EXPECT_TRUE(testing::verify_answer(h.sc, paper).ok());
  EXPECT_EQ(paper.allocation.at(s), "P1");
  EXPECT_EQ(paper.makespan_ns, 50 * kS);
  for (const BidRule rule : {BidRule::kNetwork, BidRule::kTrial, BidRule::kOrdered})
    for (Backtracking b : kBacktracking) {
      AllocationConfig cfg = test_config(Strategy::kAuction, b, 1);
      cfg.bid = rule;
      const AllocationResult r =
          allocate_mission(h.sc.tst, h.sc.team, one_operator(), h.sc.model(), cfg);
      ASSERT_EQ(r.status, AllocationStatus::kAllocated) << to_string(rule);
      const verify::Verdict v = testing::verify_answer(h.sc, r);
      EXPECT_TRUE(v.ok()) << to_string(rule) << ": " << v.text;
      EXPECT_EQ(r.members.at(c), (std::vector<std::string>{"P1"})) << to_string(rule);
      EXPECT_EQ(r.allocation.at(s), "P2") << to_string(rule);
      EXPECT_EQ(r.makespan_ns, bf.best) << to_string(rule);
    }
}

TEST(CoalitionTest, TheAllocationOrderPutsCoalitionNodesFirstOnlyUnderConcurrentNodes) {
  // root (concurrent): a, q (sequence: b, c2), c3 (2 covers), c1 (3 covers), d, c4 (2 covers).
  // Coalitions first, more covers first, equals and the rest in the TST's order; a sequence
  // keeps its order (c2 stays after b).
  tst::Tst t;
  const tst::NodeId root = t.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId a = t.add_action(root, "deliver-box");
  const tst::NodeId q = t.add_node(root, tst::NodeKind::kSequence);
  const tst::NodeId b = t.add_action(q, "deliver-box");
  const tst::NodeId c2 = t.add_action(q, "deliver-box");
  t.node(c2).coalition = tst::Coalition{{"camera", "relay"}, 1, 0};
  const tst::NodeId c3 = t.add_action(root, "deliver-box");
  t.node(c3).coalition = tst::Coalition{{"camera", "relay"}, 1, 0};
  const tst::NodeId c1 = t.add_action(root, "deliver-box");
  t.node(c1).coalition = tst::Coalition{{"camera", "relay", "thermal"}, 1, 0};
  const tst::NodeId d = t.add_action(root, "deliver-box");
  const tst::NodeId c4 = t.add_action(root, "deliver-box");
  t.node(c4).coalition = tst::Coalition{{"camera", "thermal"}, 1, 0};
  EXPECT_EQ(allocation_order(t, false), t.preorder());
  EXPECT_EQ(allocation_order(t, true),
            (std::vector<tst::NodeId>{root, c1, c3, c4, a, q, b, c2, d}));
  // Without coalition nodes: the pre-order.
  t.node(c1).coalition.reset();
  t.node(c2).coalition.reset();
  t.node(c3).coalition.reset();
  t.node(c4).coalition.reset();
  EXPECT_EQ(allocation_order(t, true), t.preorder());
}

// ---------------------------------------------------------------------------------------------
// Generated MRTA instances with coalition nodes against a naive enumeration

/// The generated MRTA instances of this file's coalition tests: 3 robots, 3 skills, `tasks`
/// tasks, `precedence` pairs, each task multi-skill with probability `multi_skill`.
mrta::MrtaInstance generated(std::uint64_t seed, int tasks, int precedence = 3,
                             double multi_skill = 0.6) {
  mrta::MrtaGeneratorSpec spec;
  spec.tasks = tasks;
  spec.robots = 3;
  spec.skills = 3;
  spec.precedence = precedence;
  spec.multi_skill = multi_skill;
  spec.seed = seed;
  return mrta::generate_mrta(spec);
}

/// An MRTA instance as a scenario: robot r is "R<r+1>" with capabilities "s<k>", airborne at
/// "start", home "end"; task i an action "T<i>" at its place lasting T_e[i] on every robot,
/// a coalition covering its skills when it needs several; precedence pairs as tree constraints.
Scenario coalition_scenario(const mrta::MrtaInstance& in) {
  Scenario sc;
  const int n = in.tasks + 2;
  auto place = [&](int i) {
    return i == 0       ? std::string("start")
           : i == n - 1 ? std::string("end")
                        : "T" + std::to_string(i);
  };
  for (int r = 0; r < in.robots; ++r) {
    std::vector<std::string> caps;
    for (int s : in.skills_of_robot(r)) caps.push_back("s" + std::to_string(s));
    TeamMember m = airborne_member("R" + std::to_string(r + 1), caps, "start");
    m.model.home_place = "end";
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        sc.cost.set_travel(m.model.name, place(a), place(b), a == b ? 0 : in.travel_s[a][b]);
    for (int i = 1; i < n - 1; ++i)
      sc.cost.set_duration(m.model.name, "mrta-task@" + place(i), in.exec_s[i]);
    sc.team.push_back(m);
  }
  const tst::NodeId root = sc.tst.add_root(tst::NodeKind::kConcurrent);
  std::vector<tst::NodeId> action(n, tst::kNoNode);
  for (int i = 1; i < n - 1; ++i) {
    const tst::NodeId a = sc.tst.add_action(root, "mrta-task", place(i));
    sc.tst.set_param(a, "from", tst::Param::of_text(place(i)));
    sc.tst.set_param(a, "to", tst::Param::of_text(place(i)));
    const std::vector<int> need = in.skills_of_task(i);
    if (need.size() == 1) {
      sc.tst.node(a).capabilities = {"s" + std::to_string(need[0])};
    } else {
      tst::Coalition c;
      for (int s : need) c.covers.push_back("s" + std::to_string(s));
      sc.tst.node(a).coalition = c;
    }
    action[i] = a;
  }
  for (auto [a, b] : in.precedence)
    sc.tst.add_tree_constraint(tst::TemporalConstraint::precedence(tst::TimeRef::te(action[a]),
                                                                   tst::TimeRef::ts(action[b])));
  return sc;
}

/// The optimum of an instance by naive enumeration, from the instance's numbers alone: every
/// minimal cover of every task (covers_by_subsets), every order of every robot's tasks, each
/// evaluated by longest paths (all constraints are lower bounds: consistent iff no positive
/// cycle), with every task ending by `deadline_ns` when given. nullopt: no allocation.
std::optional<std::int64_t> naive_optimum(const mrta::MrtaInstance& in,
                                          std::optional<std::int64_t> deadline_ns = {}) {
  const int m = in.tasks;
  const int R = in.robots;
  std::vector<std::vector<std::vector<int>>> options(m + 1);
  for (int i = 1; i <= m; ++i) {
    std::vector<CoalitionBid> bids;
    const std::vector<int> need = in.skills_of_task(i);
    for (int r = 0; r < R; ++r) {
      std::uint64_t mask = 0;
      for (std::size_t k = 0; k < need.size(); ++k)
        if (in.robot_skills[r][need[k]]) mask |= std::uint64_t{1} << k;
      bids.push_back({r, 0, mask});
    }
    options[i] = covers_by_subsets(bids, static_cast<int>(need.size()), 1, 0);
    if (options[i].empty()) return std::nullopt;
  }
  auto ns = [&](double x) { return static_cast<std::int64_t>(std::llround(x * 1e9)); };
  std::optional<std::int64_t> best;
  std::vector<int> pick(m + 1, 0);
  // Evaluates one assignment over every order of every robot's tasks.
  auto evaluate = [&](const std::vector<std::vector<int>>& tasks_of) {
    std::vector<std::vector<int>> order = tasks_of;
    for (auto& o : order) std::sort(o.begin(), o.end());
    auto one = [&]() {
      // Variables: ts_i = 2i, te_i = 2i+1 (i in 1..m), done_r = 2(m+1)+r; edges x >= y + w.
      const int nv = 2 * (m + 1) + R;
      struct E {
        int y, x;
        std::int64_t w;
      };
      std::vector<E> e;
      std::vector<std::int64_t> lb(nv, 0);
      for (int i = 1; i <= m; ++i) e.push_back({2 * i, 2 * i + 1, ns(in.exec_s[i])});
      for (auto [a, b] : in.precedence) e.push_back({2 * a + 1, 2 * b, 0});
      for (int r = 0; r < R; ++r) {
        if (order[r].empty()) continue;
        int prev = 0;
        for (int t : order[r]) {
          if (prev == 0)
            lb[2 * t] = std::max(lb[2 * t], ns(in.travel_s[0][t]));
          else
            e.push_back({2 * prev + 1, 2 * t, ns(in.travel_s[prev][t])});
          prev = t;
        }
        e.push_back({2 * prev + 1, 2 * (m + 1) + r, ns(in.travel_s[prev][m + 1])});
      }
      for (int it = 0; it <= nv; ++it) {
        bool changed = false;
        for (const E& x : e)
          if (lb[x.y] + x.w > lb[x.x]) {
            lb[x.x] = lb[x.y] + x.w;
            changed = true;
          }
        if (!changed) {
          for (int i = 1; i <= m; ++i)
            if (deadline_ns && lb[2 * i + 1] > *deadline_ns) return;
          std::int64_t mk = 0;
          for (int r = 0; r < R; ++r)
            if (!order[r].empty()) mk = std::max(mk, lb[2 * (m + 1) + r]);
          if (!best || mk < *best) best = mk;
          return;
        }
      }  // still changing after nv rounds: a positive cycle
    };
    auto perms = [&](auto&& self, int r) -> void {
      if (r == R) {
        one();
        return;
      }
      do {
        self(self, r + 1);
      } while (std::next_permutation(order[r].begin(), order[r].end()));
    };
    perms(perms, 0);
  };
  auto assign = [&](auto&& self, int i) -> void {
    if (i > m) {
      std::vector<std::vector<int>> tasks_of(R);
      for (int t = 1; t <= m; ++t)
        for (int r : options[t][pick[t]]) tasks_of[r].push_back(t);
      evaluate(tasks_of);
      return;
    }
    for (std::size_t o = 0; o < options[i].size(); ++o) {
      pick[i] = static_cast<int>(o);
      self(self, i + 1);
    }
  };
  assign(assign, 1);
  return best;
}

TEST(CoalitionPropertyTest, ExhaustiveEqualsBruteForceAndEveryAnswerVerifies) {
  const std::uint64_t full = 300;
  const std::uint64_t count = test::scaled_count(full);
  int allocated = 0, none = 0, with_coalition_member_pairs = 0, single_covers_two = 0;
  for (std::uint64_t seed = 1; seed <= count; ++seed) {
    const mrta::MrtaInstance in = generated(seed, 3 + static_cast<int>(seed % 2));
    Scenario sc = coalition_scenario(in);
    std::optional<std::int64_t> deadline;
    if (seed % 3 == 0) {
      // Every task done by a deadline around the free optimum less the last flight home: some
      // instances have no allocation left, some a later optimum.
      const std::optional<std::int64_t> free = naive_optimum(in);
      ASSERT_TRUE(free);
      deadline = *free - static_cast<std::int64_t>(seed % 7) * 10 * kS;
      (void)sc.tst.add_deadline(*deadline);
    }
    const std::optional<std::int64_t> opt = naive_optimum(in, deadline);
    none += opt ? 0 : 1;
    // The naive enumeration and the verifier's brute force (delegation/verify) agree.
    const testing::BruteForce bf = testing::brute_force(sc);
    ASSERT_FALSE(bf.budget_hit) << "seed " << seed;
    ASSERT_EQ(bf.feasible, opt.has_value()) << "seed " << seed;
    if (opt) {
      ASSERT_EQ(bf.best, *opt) << "seed " << seed;
    }
    for (Backtracking b : kBacktracking) {
      const AllocationResult e = run(sc, Strategy::kExhaustive, b);
      ASSERT_EQ(e.status == AllocationStatus::kAllocated, opt.has_value())
          << "seed " << seed << " " << to_string(b);
      if (opt) {
        ASSERT_EQ(e.makespan_ns, *opt) << "seed " << seed << " " << to_string(b);
      }
      for (Strategy s : {Strategy::kAuction, Strategy::kRandom}) {
        const AllocationResult a = run(sc, s, b);
        ASSERT_EQ(a.status == AllocationStatus::kAllocated, opt.has_value())
            << "seed " << seed << " " << to_string(s) << " " << to_string(b);
        if (opt) {
          ASSERT_GE(a.makespan_ns, *opt) << "seed " << seed << " " << to_string(s);
        }
      }
      // The trial rule: covers and positions priced, coalition nodes auctioned first
      // (allocation_order). Still complete: an allocation exactly when one exists, verified.
      AllocationConfig trial = test_config(Strategy::kAuction, b, 1);
      trial.bid = BidRule::kTrial;
      const AllocationResult t =
          allocate_mission(sc.tst, sc.team, one_operator(), sc.model(), trial);
      ASSERT_EQ(t.status == AllocationStatus::kAllocated, opt.has_value())
          << "seed " << seed << " trial " << to_string(b);
      if (opt) {
        ASSERT_GE(t.makespan_ns, *opt) << "seed " << seed << " trial";
        const verify::Verdict v = testing::verify_answer(sc, t);
        ASSERT_TRUE(v.ok()) << "seed " << seed << " trial: " << v.text;
      }
      if (b == Backtracking::kBackjump && opt) {
        ++allocated;
        for (const auto& [node, members] : e.members) {
          with_coalition_member_pairs += members.size() >= 2 ? 1 : 0;
          single_covers_two +=
              members.size() == 1 && sc.tst.node(node).coalition->covers.size() >= 2 ? 1 : 0;
        }
      }
    }
  }
  // The instances exercise both kinds of cover.
  EXPECT_GE(allocated, test::scaled_threshold(200, count, full));
  EXPECT_GE(none, test::scaled_threshold(20, count, full));
  EXPECT_GE(with_coalition_member_pairs, test::scaled_threshold(50, count, full));
  EXPECT_GE(single_covers_two, test::scaled_threshold(50, count, full));
  std::printf(
      "coalition property: %llu instances, %d allocated, %d without allocation, %d "
      "multi-member coalitions, %d single-member covers of several skills\n",
      static_cast<unsigned long long>(count), allocated, none, with_coalition_member_pairs,
      single_covers_two);
}

/// The ordered rule's run with `order` (AllocationConfig::coalition_order).
AllocationResult ordered(const Scenario& sc, Backtracking b, CoalitionOrder order) {
  AllocationConfig c = test_config(Strategy::kAuction, b, 1);
  c.bid = BidRule::kOrdered;
  c.coalition_order = order;
  return allocate_mission(sc.tst, sc.team, one_operator(), sc.model(), c);
}

std::uint64_t messages(const AllocationResult& r) {
  return r.auction.messages + r.delegation.messages + r.constraint.messages;
}

TEST(CoalitionPropertyTest, TheOrderedPortfolioKeepsTheBetterOfItsTwoOrdersAndStaysComplete) {
  // The ordered rule's default (CoalitionOrder::kPortfolio) against its two orders run alone,
  // on the property instances: an allocation exactly when the brute force finds one, never
  // below its optimum, passed by the verifier; the better makespan of the two orders (the
  // coalitions-first answer on a tie), the messages and checks of both; the tree order not
  // run when the first finds no allocation.
  const std::uint64_t full = 300;
  const std::uint64_t count = test::scaled_count(full);
  int allocated = 0, none = 0, second_better = 0, optimal = 0, with_coalitions = 0;
  for (std::uint64_t seed = 1; seed <= count; ++seed) {
    const mrta::MrtaInstance in = generated(seed, 3 + static_cast<int>(seed % 3));
    Scenario sc = coalition_scenario(in);
    if (seed % 4 == 0) {
      // A deadline below some instances' optimum: some have no allocation left.
      const std::optional<std::int64_t> free = naive_optimum(in);
      ASSERT_TRUE(free);
      (void)sc.tst.add_deadline(*free - static_cast<std::int64_t>(seed % 5) * 10 * kS);
    }
    const testing::BruteForce bf = testing::brute_force(sc);
    ASSERT_FALSE(bf.budget_hit) << "seed " << seed;
    const Backtracking b = seed % 2 == 0 ? Backtracking::kBackjump : Backtracking::kChronological;
    const AllocationResult p = ordered(sc, b, CoalitionOrder::kPortfolio);
    const AllocationResult first = ordered(sc, b, CoalitionOrder::kCoalitionsFirst);
    const AllocationResult second = ordered(sc, b, CoalitionOrder::kTreeOrder);
    const std::string at = "seed " + std::to_string(seed);
    ASSERT_EQ(p.status == AllocationStatus::kAllocated, bf.feasible) << at;
    ASSERT_EQ(first.status == AllocationStatus::kAllocated, bf.feasible) << at;
    ASSERT_EQ(second.status == AllocationStatus::kAllocated, bf.feasible) << at;
    if (!bf.feasible) {
      ++none;
      EXPECT_EQ(messages(p), messages(first)) << at;  // the second order did not run
      continue;
    }
    ++allocated;
    const verify::Verdict v = testing::verify_answer(sc, p);
    ASSERT_TRUE(v.ok()) << at << ": " << v.text;
    ASSERT_GE(p.makespan_ns, bf.best) << at;
    ASSERT_EQ(p.makespan_ns, std::min(first.makespan_ns, second.makespan_ns)) << at;
    const AllocationResult& kept = second.makespan_ns < first.makespan_ns ? second : first;
    EXPECT_EQ(p.allocation, kept.allocation) << at;
    EXPECT_EQ(p.members, kept.members) << at;
    const std::vector<tst::NodeId> nodes = sc.tst.preorder();
    const bool coalitions = std::any_of(nodes.begin(), nodes.end(), [&](tst::NodeId id) {
      return sc.tst.node(id).coalition.has_value();
    });
    with_coalitions += coalitions ? 1 : 0;
    // Without coalition nodes the two orders are one (allocation_order): one run.
    EXPECT_EQ(messages(p), messages(first) + (coalitions ? messages(second) : 0)) << at;
    EXPECT_EQ(p.consistency_checks,
              first.consistency_checks + (coalitions ? second.consistency_checks : 0))
        << at;
    second_better += second.makespan_ns < first.makespan_ns ? 1 : 0;
    optimal += p.makespan_ns == bf.best ? 1 : 0;
  }
  EXPECT_GE(allocated, test::scaled_threshold(200, count, full));
  EXPECT_GE(none, test::scaled_threshold(5, count, full));
  EXPECT_GE(with_coalitions, test::scaled_threshold(200, count, full));
  // The second order matters: on some instances it is the better one.
  EXPECT_GE(second_better, test::scaled_threshold(5, count, full));
  std::printf(
      "ordered portfolio: %llu instances, %d allocated (%d with coalition nodes, %d optimal, %d "
      "by the tree order), %d without allocation\n",
      static_cast<unsigned long long>(count), allocated, with_coalitions, optimal, second_better,
      none);
}

TEST(CoalitionTest, TheOrderedPortfolioRunsOnlyWhereItCanChangeTheAnswer) {
  // Without coalition nodes the two orders are one: the portfolio is a single run. With an
  // operator script other than approvals (a reject), likewise.
  const Scenario sc = coalition_scenario(generated(5, 4, 2, 1.0));
  const std::vector<tst::NodeId> nodes = sc.tst.preorder();
  ASSERT_EQ(std::count_if(nodes.begin(), nodes.end(),
                          [&](tst::NodeId id) { return sc.tst.node(id).coalition.has_value(); }),
            4);
  const AllocationResult p = ordered(sc, Backtracking::kBackjump, CoalitionOrder::kPortfolio);
  const AllocationResult first =
      ordered(sc, Backtracking::kBackjump, CoalitionOrder::kCoalitionsFirst);
  ASSERT_EQ(p.status, AllocationStatus::kAllocated);
  EXPECT_GT(messages(p), messages(first));  // two runs
  Scenario plain = sc;
  for (const tst::NodeId id : plain.tst.preorder()) {
    tst::Node& n = plain.tst.node(id);
    if (!n.coalition) continue;
    n.capabilities = {n.coalition->covers.front()};
    n.coalition.reset();
  }
  EXPECT_EQ(messages(ordered(plain, Backtracking::kBackjump, CoalitionOrder::kPortfolio)),
            messages(ordered(plain, Backtracking::kBackjump, CoalitionOrder::kCoalitionsFirst)));
  AllocationConfig c = test_config(Strategy::kAuction, Backtracking::kBackjump, 1);
  c.bid = BidRule::kOrdered;
  std::vector<OperatorSpec> reject = one_operator();
  OperatorScriptStep step;
  step.kind = OperatorScriptStep::Kind::kReject;
  reject.front().script = {step};
  const AllocationResult scripted = allocate_mission(sc.tst, sc.team, reject, sc.model(), c);
  c.coalition_order = CoalitionOrder::kCoalitionsFirst;
  const AllocationResult single = allocate_mission(sc.tst, sc.team, reject, sc.model(), c);
  EXPECT_EQ(messages(scripted), messages(single));
  EXPECT_EQ(scripted.makespan_ns, single.makespan_ns);
}

}  // namespace
}  // namespace tstsim::delegation
