// The allocation protocol over links that lose, duplicate and reorder messages (issue 18), and
// over links that never deliver (issue 16): every run ends, nothing aborts, and the answer is
// the loss-free one (brute force's on small instances), or it names the unreachable platforms.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "delegation/allocator.h"
#include "des/network.h"
#include "des/random.h"
#include "des/simulator.h"
#include "tests/delegation/test_scenarios.h"
#include "tests/test_scale.h"

namespace tstsim::delegation {
namespace {

using testing::Scenario;

constexpr std::int64_t kS = 1'000'000'000;

AllocationConfig config(Strategy s, Backtracking b, std::uint64_t seed) {
  return testing::test_config(s, b, seed);
}

des::LinkModel lossy(double loss) {
  des::LinkModel l;
  l.base_latency = des::Time::ms(5);
  l.bandwidth_bytes_per_s = 1e6;
  l.jitter = des::Time::ms(3);
  l.loss = loss;
  l.duplication = 0.2;
  l.reorder = 0.3;
  l.reorder_delay = des::Time::ms(15);
  return l;
}

// The answer agrees with brute force: same verdict; an allocation is consistent by the oracle
// with the reported makespan; exhaustive finds the optimum.
void expect_brute_force_answer(const Scenario& sc, const AllocationResult& r,
                               const testing::BruteForce& bf, std::optional<std::int64_t> deadline,
                               bool exhaustive) {
  ASSERT_TRUE(r.unreachable.empty());
  ASSERT_EQ(r.status == AllocationStatus::kAllocated, bf.feasible);
  if (!bf.feasible) return;
  testing::InForce f;
  f.deadline_ns = deadline;
  const verify::Verdict v = testing::verify_answer(sc, r, f);
  ASSERT_TRUE(v.ok()) << "the answer fails verification: " << v.text;
  if (exhaustive) {
    EXPECT_EQ(r.makespan_ns, bf.best);
  }
}

std::vector<OperatorSpec> deadline_then_reject(std::int64_t deadline) {
  OperatorSpec op{"OP1", {}};
  OperatorScriptStep dl;
  dl.kind = OperatorScriptStep::Kind::kAddDeadline;
  dl.deadline_ns = deadline;
  OperatorScriptStep reject;
  reject.kind = OperatorScriptStep::Kind::kReject;
  OperatorScriptStep approve;
  approve.kind = OperatorScriptStep::Kind::kApprove;
  op.script = {dl, reject, approve};
  return {op};
}

// Random allocator scenarios over lossy, duplicating, reordering links (loss 0.5), two runs one
// after the other on the same simulator and network (the second, an operator repair, starts
// with the first run's frames still in flight on the same endpoints): every answer is brute
// force's and the loss-free run's.
TEST(ProtocolLossTest, RandomScenariosAtHalfLossAgreeWithBruteForce) {
  int allocated = 0, none = 0;
  constexpr std::uint64_t kFull = 100;
  const std::uint64_t n = test::scaled_count(kFull);
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scenario sc = testing::random_scenario(seed);
    const testing::BruteForce bf = testing::brute_force(sc);
    const std::int64_t deadline = bf.feasible ? bf.best + (bf.best / 10) * (seed % 3) : 300 * kS;
    const testing::BruteForce bf_dl = testing::brute_force(sc, deadline);
    for (Strategy s : {Strategy::kAuction, Strategy::kExhaustive}) {
      const Backtracking b = seed % 2 ? Backtracking::kBackjump : Backtracking::kChronological;
      SCOPED_TRACE(std::string(to_string(s)) + "/" + std::string(to_string(b)));
      const AllocationConfig clean = config(s, b, seed);
      AllocationConfig cfg = clean;
      cfg.link = lossy(0.5);
      des::Simulator sim;
      des::Network net(sim, des::RandomStream::derive(seed, "loss-test"), cfg.link);
      const AllocationResult first =
          allocate_mission(sim, net, sc.tst, sc.team, testing::one_operator(), sc.cost, cfg);
      expect_brute_force_answer(sc, first, bf, std::nullopt, s == Strategy::kExhaustive);
      const AllocationResult second =
          allocate_mission(sim, net, sc.tst, sc.team, deadline_then_reject(deadline), sc.cost, cfg);
      expect_brute_force_answer(sc, second, bf_dl, deadline, s == Strategy::kExhaustive);
      // The loss-free runs give the same answers.
      const auto a = allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.cost, clean);
      EXPECT_EQ(a.allocation, first.allocation);
      EXPECT_EQ(a.makespan_ns, first.makespan_ns);
      EXPECT_EQ(a.consistency_checks, first.consistency_checks);
      const auto b2 =
          allocate_mission(sc.tst, sc.team, deadline_then_reject(deadline), sc.cost, clean);
      EXPECT_EQ(b2.allocation, second.allocation);
      EXPECT_EQ(b2.makespan_ns, second.makespan_ns);
      (second.status == AllocationStatus::kAllocated ? allocated : none) += 1;
    }
  }
  std::printf("loss 0.5: %d repairs allocated, %d without allocation (brute force agrees)\n",
              allocated, none);
  EXPECT_GT(allocated, test::scaled_threshold(40, n, kFull));
  EXPECT_GT(none, test::scaled_threshold(20, n, kFull));
}

// Reordering alone (no loss): the transport numbers the messages and restores their order,
// and every answer is the in-order one.
TEST(ProtocolLossTest, ReorderingLinksGiveTheInOrderAnswers) {
  std::uint64_t held_back = 0;
  constexpr std::uint64_t kFull = 60;
  const std::uint64_t n = test::scaled_count(kFull);
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scenario sc = testing::random_scenario(seed);
    for (Strategy s : {Strategy::kAuction, Strategy::kRandom, Strategy::kExhaustive}) {
      const AllocationConfig clean = config(s, Backtracking::kBackjump, seed);
      AllocationConfig cfg = clean;
      cfg.link.reorder = 1.0;
      cfg.link.fifo = false;
      cfg.link.jitter = des::Time::ms(8);
      cfg.link.reorder_delay = des::Time::ms(30);
      const auto a = allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.cost, clean);
      const auto b = allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.cost, cfg);
      ASSERT_EQ(a.status, b.status);
      EXPECT_EQ(a.allocation, b.allocation);
      EXPECT_EQ(a.makespan_ns, b.makespan_ns);
      EXPECT_EQ(a.consistency_checks, b.consistency_checks);
      held_back += b.transport.held_back;
    }
  }
  // Frames did arrive out of order, and were put back in order (86 at full scale since the
  // check's anchors cut the failing checks' messages; 100 was the bar before).
  EXPECT_GT(held_back, test::scaled_threshold(std::uint64_t{50}, n, kFull));
}

// Two platforms, two actions each can do; the team's links never deliver (loss 1.0): the
// operator finds every platform unreachable and the run ends with no allocation, saying so.
Scenario two_platforms() {
  Scenario sc;
  for (const char* name : {"P1", "P2"}) {
    TeamMember m;
    m.model.name = name;
    m.model.operator_name = "OP1";
    m.model.capabilities = {"fly", "carry-box"};
    m.model.start_place = "D";
    m.start.place = "D";
    m.start.airborne = true;
    m.operator_name = "OP1";
    sc.team.push_back(m);
  }
  for (const char* a : {"D", "S1", "S2"})
    for (const char* b : {"D", "S1", "S2"})
      sc.cost.set_travel("*", a, b, std::string(a) == b ? 0 : 100);
  sc.tst.add_root(tst::NodeKind::kConcurrent);
  for (const char* to : {"S1", "S2"}) {
    const auto id = sc.tst.add_action(sc.tst.root(), "deliver-box");
    sc.tst.set_param(id, "from", tst::Param::of_text("D"));
    sc.tst.set_param(id, "to", tst::Param::of_text(to));
  }
  return sc;
}

TEST(UnreachableTest, LinksThatNeverDeliverEndTheRunWithoutAllocation) {
  const Scenario sc = two_platforms();
  for (Strategy s : {Strategy::kAuction, Strategy::kRandom, Strategy::kExhaustive}) {
    SCOPED_TRACE(std::string(to_string(s)));
    AllocationConfig cfg = config(s, Backtracking::kBackjump, 1);
    cfg.link.loss = 1.0;
    cfg.transport_max_tries = 50;
    const AllocationResult r =
        allocate_mission(sc.tst, sc.team, testing::one_operator(), sc.cost, cfg);
    EXPECT_EQ(r.status, AllocationStatus::kNoAllocation);
    EXPECT_EQ(r.unreachable, (std::vector<std::string>{"P1", "P2"}));
    EXPECT_TRUE(r.no_answer.empty()) << r.no_answer;
    const auto j = to_json(r, sc.tst);
    EXPECT_EQ(j.at("unreachable"), nlohmann::json::array({"P1", "P2"}));
  }
}

// A link down for good between the two platforms (both reach the operator): the search goes on
// without the platform that cannot be reached, and the answer is valid for the others.
TEST(UnreachableTest, ALinkDownForGoodLeavesAPlatformOut) {
  const Scenario sc = two_platforms();
  for (Strategy s : {Strategy::kAuction, Strategy::kRandom, Strategy::kExhaustive})
    for (Backtracking b : {Backtracking::kBackjump, Backtracking::kChronological}) {
      SCOPED_TRACE(std::string(to_string(s)) + "/" + std::string(to_string(b)));
      AllocationConfig cfg = config(s, b, 2);
      cfg.transport_max_tries = 40;
      des::Simulator sim;
      des::Network net(sim, des::RandomStream(5), cfg.link);
      const auto p1 = net.add_endpoint("P1");
      const auto p2 = net.add_endpoint("P2");
      net.set_link_down(p1, p2, des::Time::zero(), des::Time::max());
      const AllocationResult r =
          allocate_mission(sim, net, sc.tst, sc.team, testing::one_operator(), sc.cost, cfg);
      ASSERT_EQ(r.status, AllocationStatus::kAllocated);
      ASSERT_EQ(r.unreachable.size(), 1u);
      EXPECT_EQ(r.timelines.size(), 1u);  // one platform does both
      EXPECT_EQ(r.timelines.count(r.unreachable[0]), 0u);
      const verify::Verdict v = testing::verify_answer(sc, r);
      ASSERT_TRUE(v.ok()) << v.text;
      EXPECT_EQ(r.makespan_ns, 300 * kS);  // D->S1, back, D->S2
    }
}

// One platform's endpoint is down for good: it is unreachable; the other does everything.
TEST(UnreachableTest, APlatformDownForGoodIsLeftOut) {
  const Scenario sc = two_platforms();
  for (Strategy s : {Strategy::kAuction, Strategy::kRandom}) {
    SCOPED_TRACE(std::string(to_string(s)));
    AllocationConfig cfg = config(s, Backtracking::kBackjump, 3);
    cfg.transport_max_tries = 40;
    des::Simulator sim;
    des::Network net(sim, des::RandomStream(5), cfg.link);
    (void)net.add_endpoint("P1");
    const auto p2 = net.add_endpoint("P2");
    net.set_endpoint_down(p2, des::Time::zero(), des::Time::max());
    const AllocationResult r =
        allocate_mission(sim, net, sc.tst, sc.team, testing::one_operator(), sc.cost, cfg);
    ASSERT_EQ(r.status, AllocationStatus::kAllocated);
    EXPECT_EQ(r.unreachable, (std::vector<std::string>{"P2"}));
    EXPECT_EQ(r.timelines.size(), 1u);
    EXPECT_EQ(r.timelines.count("P1"), 1u);
  }
}

// Random scenarios where one platform's links go down for good in the middle of the search
// (while others wait for it): the run ends, and an allocation it returns is valid. Under the
// paper's bid and under the default (trial-priced, ordered) bid, whose trials wait for more
// answers from the lost platform.
TEST(UnreachableTest, APlatformLostDuringTheSearchNeverMakesAnInvalidAnswer) {
  for (const BidRule bid : {BidRule::kMarginal, BidRule::kOrdered}) {
    SCOPED_TRACE("bid " + std::string(to_string(bid)));
    int allocated = 0, with_unreachable = 0;
    for (std::uint64_t seed = 1; seed <= 60; ++seed) {
      SCOPED_TRACE("seed " + std::to_string(seed));
      const Scenario sc = testing::random_scenario(seed);
      if (sc.team.size() < 2) continue;
      const testing::BruteForce bf = testing::brute_force(sc);
      for (Strategy s : {Strategy::kAuction, Strategy::kRandom}) {
        AllocationConfig cfg = config(s, Backtracking::kBackjump, seed);
        cfg.bid = bid;
        cfg.link.loss = 0.05;
        cfg.transport_max_tries = 30;
        cfg.probe_period = des::Time::ms(200);
        des::Simulator sim;
        des::Network net(sim, des::RandomStream(seed), cfg.link);
        const auto gone = net.add_endpoint(sc.team[seed % sc.team.size()].model.name);
        net.set_endpoint_down(gone, des::Time::ms(static_cast<std::int64_t>(20 + 7 * (seed % 11))),
                              des::Time::max());
        const AllocationResult r =
            allocate_mission(sim, net, sc.tst, sc.team, testing::one_operator(), sc.cost, cfg);
        with_unreachable += r.unreachable.empty() ? 0 : 1;
        EXPECT_TRUE(r.no_answer.empty()) << r.no_answer;  // the operator's patience never ends it
        if (r.status != AllocationStatus::kAllocated) continue;
        ++allocated;
        EXPECT_TRUE(bf.feasible);
        const verify::Verdict v = testing::verify_answer(sc, r);
        ASSERT_TRUE(v.ok()) << v.text;
        for (const auto& p : r.unreachable) EXPECT_EQ(r.timelines.count(p), 0u) << p;
      }
    }
    std::printf(
        "platform lost mid-search (bid %s): %d allocated, %d runs with an unreachable platform\n",
        std::string(to_string(bid)).c_str(), allocated, with_unreachable);
    EXPECT_GT(allocated, 20);
    EXPECT_GT(with_unreachable, 20);
  }
}

// The random strategy hands a composite node to a platform it has never heard from, over a link
// that is down for good: the hand-over is never acknowledged, so its sender takes the search
// back, abandons the round, and the operator's next round leaves that platform out.
TEST(UnreachableTest, ATokenHandedToAnUnreachablePlatformIsTakenBack) {
  Scenario sc = two_platforms();
  sc.tst = tst::Tst{};
  sc.tst.add_root(tst::NodeKind::kSequence);
  const auto inner = sc.tst.add_node(sc.tst.root(), tst::NodeKind::kConcurrent);
  for (const char* to : {"S1", "S2"}) {
    const auto id = sc.tst.add_action(inner, "deliver-box");
    sc.tst.set_param(id, "from", tst::Param::of_text("D"));
    sc.tst.set_param(id, "to", tst::Param::of_text(to));
  }
  int taken_back = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    AllocationConfig cfg = config(Strategy::kRandom, Backtracking::kBackjump, seed);
    cfg.transport_max_tries = 20;
    cfg.record_trace = true;
    des::Simulator sim;
    des::Network net(sim, des::RandomStream(seed), cfg.link);
    const auto p1 = net.add_endpoint("P1");
    const auto p2 = net.add_endpoint("P2");
    net.set_link_down(p1, p2, des::Time::zero(), des::Time::max());
    const AllocationResult r =
        allocate_mission(sim, net, sc.tst, sc.team, testing::one_operator(), sc.cost, cfg);
    ASSERT_EQ(r.status, AllocationStatus::kAllocated);
    EXPECT_TRUE(r.no_answer.empty()) << r.no_answer;
    ASSERT_EQ(r.unreachable.size(), 1u);
    EXPECT_EQ(r.timelines.size(), 1u);
    const std::string root_owner = r.allocation.at(sc.tst.root());
    for (const auto& line : r.trace)
      if (line.find(root_owner + " -> " + r.unreachable[0] + " cfp delegation") !=
              std::string::npos &&
          line.find(" N1") != std::string::npos)
        ++taken_back;  // the composite was handed to the unreachable one
  }
  EXPECT_GT(taken_back, 3);
}

// The link between the operator and a platform breaks in the middle of the search, while that
// platform goes on working with the others. When it is the root's owner, the operator gives the
// round up (its probes go unanswered) and starts a new one without it; the old round's steps
// still under way are stale and stop. The run ends, and an answer is valid.
TEST(UnreachableTest, TheOperatorLosingTheRootOwnerStartsANewRound) {
  int allocated = 0, without_root_owner = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scenario sc = testing::random_scenario(seed);
    if (sc.team.size() < 2) continue;
    for (Strategy s : {Strategy::kAuction, Strategy::kRandom}) {
      AllocationConfig cfg = config(s, Backtracking::kBackjump, seed);
      cfg.link.loss = 0.02;
      cfg.transport_max_tries = 5;
      cfg.probe_period = des::Time::ms(20);
      des::Simulator sim;
      des::Network net(sim, des::RandomStream(seed), cfg.link);
      // The root's owner is the first platform in team order with the auction (every bid for a
      // composite is 0), a random one otherwise: one of them, here.
      const auto p1 = net.add_endpoint(sc.team[seed % sc.team.size()].model.name);
      const auto op = net.add_endpoint("OP1");
      net.set_link_down(p1, op, des::Time::ms(static_cast<std::int64_t>(12 + 4 * (seed % 7))),
                        des::Time::max());
      const AllocationResult r =
          allocate_mission(sim, net, sc.tst, sc.team, testing::one_operator(), sc.cost, cfg);
      EXPECT_TRUE(r.no_answer.empty()) << r.no_answer;
      if (!r.unreachable.empty()) ++without_root_owner;
      if (r.status != AllocationStatus::kAllocated) continue;
      ++allocated;
      const verify::Verdict v = testing::verify_answer(sc, r);
      ASSERT_TRUE(v.ok()) << v.text;
      for (const auto& p : r.unreachable) EXPECT_EQ(r.timelines.count(p), 0u) << p;
    }
  }
  std::printf("operator lost the root's owner: %d allocated, %d runs without it\n", allocated,
              without_root_owner);
  EXPECT_GT(allocated, 10);
  EXPECT_GT(without_root_owner, 20);
}

}  // namespace
}  // namespace tstsim::delegation
