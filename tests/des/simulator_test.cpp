#include "des/simulator.h"

#include <algorithm>
#include <array>
#include <functional>
#include <memory>
#include <stdexcept>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "des/random.h"

namespace tstsim::des {
namespace {

TEST(Simulator, RunsEventsInTimeOrderAndSetsTheClock) {
  Simulator sim;
  std::vector<std::int64_t> seen;
  for (const int ms : {30, 10, 20}) {
    sim.schedule_at(Time::ms(ms), [&] { seen.push_back(sim.now().count_ns()); });
  }
  EXPECT_EQ(sim.pending(), 3u);
  EXPECT_EQ(sim.run(), RunStatus::kQueueEmpty);
  EXPECT_EQ(seen, (std::vector<std::int64_t>{10'000'000, 20'000'000, 30'000'000}));
  EXPECT_EQ(sim.now(), Time::ms(30));
  EXPECT_EQ(sim.pending(), 0u);
  EXPECT_EQ(sim.events_executed(), 3u);
}

TEST(Simulator, LowerPriorityValueRunsFirstAtEqualTime) {
  Simulator sim;
  std::vector<int> seen;
  sim.schedule_at(
      Time::ms(1), [&] { seen.push_back(1); }, 1);
  sim.schedule_at(
      Time::ms(1), [&] { seen.push_back(-1); }, -1);
  sim.schedule_at(Time::ms(1), [&] { seen.push_back(0); });
  sim.schedule_at(
      Time::ns(999'999), [&] { seen.push_back(99); }, 99);  // earlier time wins
  sim.run();
  EXPECT_EQ(seen, (std::vector<int>{99, -1, 0, 1}));
}

TEST(Simulator, TiesRunInInsertionOrder) {
  Simulator sim;
  std::vector<int> seen;
  for (int i = 0; i < 2000; ++i) sim.schedule_at(Time::s(1), [&seen, i] { seen.push_back(i); });
  sim.run();
  ASSERT_EQ(seen.size(), 2000u);
  for (int i = 0; i < 2000; ++i) EXPECT_EQ(seen[static_cast<std::size_t>(i)], i);
}

TEST(Simulator, EventScheduledForNowRunsAfterThoseAlreadyQueuedForNow) {
  Simulator sim;
  std::vector<int> seen;
  sim.schedule_at(Time::ms(5), [&] {
    seen.push_back(1);
    sim.schedule_after(Time::zero(), [&] { seen.push_back(3); });
  });
  sim.schedule_at(Time::ms(5), [&] { seen.push_back(2); });
  sim.run();
  EXPECT_EQ(seen, (std::vector<int>{1, 2, 3}));
}

// Oracle: a stable sort of (time, priority) over insertion order, with random cancellations
// and events scheduled from inside handlers.
TEST(Simulator, MatchesStableSortOracleWithCancellations) {
  Simulator sim;
  RandomStream rng(2024);
  struct Rec {
    std::int64_t time;
    int priority;
    int id;
  };
  std::vector<Rec> expected;
  std::vector<int> seen;
  std::vector<EventHandle> handles;
  for (int id = 0; id < 20000; ++id) {
    const std::int64_t t = rng.uniform_int(0, 500);  // many ties on purpose
    const int prio = static_cast<int>(rng.uniform_int(-2, 2));
    handles.push_back(sim.schedule_at(
        Time::ns(t), [&seen, id] { seen.push_back(id); }, prio));
    expected.push_back({t, prio, id});
  }
  std::vector<bool> cancelled(expected.size(), false);
  for (int k = 0; k < 15000; ++k) {  // enough to trigger heap compaction
    const auto i = static_cast<std::size_t>(rng.uniform_int(0, 19999));
    EXPECT_EQ(sim.cancel(handles[i]), !cancelled[i]);
    cancelled[i] = true;
  }
  std::vector<Rec> live;
  for (const Rec& r : expected) {
    if (!cancelled[static_cast<std::size_t>(r.id)]) live.push_back(r);
  }
  EXPECT_EQ(sim.pending(), live.size());
  std::stable_sort(live.begin(), live.end(), [](const Rec& a, const Rec& b) {
    return std::tie(a.time, a.priority) < std::tie(b.time, b.priority);
  });
  sim.run();
  ASSERT_EQ(seen.size(), live.size());
  for (std::size_t i = 0; i < live.size(); ++i) EXPECT_EQ(seen[i], live[i].id) << i;
}

TEST(Simulator, HoldModelMatchesOracleOrder) {
  // Each event reschedules itself: the run order must be nondecreasing in (time, priority).
  Simulator sim;
  RandomStream rng(5);
  std::vector<std::pair<std::int64_t, int>> seen;
  std::function<void(int)> arm = [&](int prio) {
    sim.schedule_after(
        Time::ns(rng.uniform_int(0, 50)),
        [&, prio] {
          seen.emplace_back(sim.now().count_ns(), prio);
          if (seen.size() < 50000) arm(prio);
        },
        prio);
  };
  for (int i = 0; i < 1000; ++i) arm(i % 3);
  sim.run();
  ASSERT_GE(seen.size(), 50000u);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
}

TEST(Simulator, CancelPreventsTheEventAndIsIdempotent) {
  Simulator sim;
  int ran = 0;
  EventHandle a = sim.schedule_at(Time::ms(1), [&] { ran += 1; });
  EventHandle b = sim.schedule_at(Time::ms(2), [&] { ran += 10; });
  EXPECT_TRUE(sim.is_pending(a));
  EXPECT_TRUE(sim.cancel(a));
  EXPECT_FALSE(sim.is_pending(a));
  EXPECT_FALSE(sim.cancel(a));
  EXPECT_EQ(sim.pending(), 1u);
  EXPECT_EQ(sim.run(), RunStatus::kQueueEmpty);
  EXPECT_EQ(ran, 10);
  EXPECT_FALSE(sim.cancel(b));  // already ran
  EXPECT_FALSE(sim.cancel(EventHandle{}));
  EXPECT_FALSE(sim.cancel(EventHandle{12345, 0}));
}

TEST(Simulator, StaleHandleDoesNotCancelTheSlotsNextEvent) {
  Simulator sim;
  int ran = 0;
  EventHandle old = sim.schedule_at(Time::ms(1), [&] { ++ran; });
  sim.run();
  EventHandle reused = sim.schedule_at(Time::ms(2), [&] { ran += 100; });
  EXPECT_EQ(old.slot, reused.slot);  // the slot pool reuses it...
  EXPECT_FALSE(sim.cancel(old));     // ...but the generation differs
  EXPECT_TRUE(sim.is_pending(reused));
  sim.run();
  EXPECT_EQ(ran, 101);
}

TEST(Simulator, HandlerCanCancelALaterEventAtTheSameTime) {
  Simulator sim;
  std::vector<int> seen;
  EventHandle second;
  sim.schedule_at(Time::ms(1), [&] {
    seen.push_back(1);
    EXPECT_TRUE(sim.cancel(second));
  });
  second = sim.schedule_at(Time::ms(1), [&] { seen.push_back(2); });
  sim.run();
  EXPECT_EQ(seen, std::vector<int>{1});
}

TEST(Simulator, RunningEventIsNoLongerPending) {
  Simulator sim;
  EventHandle self;
  bool cancelled_self = true;
  self = sim.schedule_at(Time::ms(1), [&] { cancelled_self = sim.cancel(self); });
  sim.run();
  EXPECT_FALSE(cancelled_self);
}

TEST(Simulator, CancelReleasesCapturedStateImmediately) {
  Simulator sim;
  auto token = std::make_shared<int>(7);
  EventHandle h = sim.schedule_at(Time::ms(1), [token] { (void)*token; });
  EXPECT_EQ(token.use_count(), 2);
  sim.cancel(h);
  EXPECT_EQ(token.use_count(), 1);
}

TEST(Simulator, RunUntilIncludesEventsAtTheBoundAndSetsTheClock) {
  Simulator sim;
  std::vector<int> seen;
  for (const int ms : {10, 20, 30})
    sim.schedule_at(Time::ms(ms), [&seen, ms] { seen.push_back(ms); });
  EXPECT_EQ(sim.run_until(Time::ms(20)), RunStatus::kTimeReached);
  EXPECT_EQ(seen, (std::vector<int>{10, 20}));
  EXPECT_EQ(sim.now(), Time::ms(20));
  EXPECT_EQ(sim.pending(), 1u);
  EXPECT_EQ(sim.run_until(Time::ms(25)), RunStatus::kTimeReached);
  EXPECT_EQ(sim.now(), Time::ms(25));
  EXPECT_EQ(seen.size(), 2u);
  EXPECT_EQ(sim.run_until(Time::ms(29) + Time::us(999)), RunStatus::kTimeReached);
  EXPECT_EQ(seen.size(), 2u);  // one nanosecond... one microsecond short
  EXPECT_EQ(sim.next_event_time(), Time::ms(30));
  EXPECT_EQ(sim.run(), RunStatus::kQueueEmpty);
  EXPECT_EQ(seen, (std::vector<int>{10, 20, 30}));
  // On an empty queue the clock still advances to the bound.
  EXPECT_EQ(sim.run_until(Time::s(2)), RunStatus::kTimeReached);
  EXPECT_EQ(sim.now(), Time::s(2));
  EXPECT_EQ(sim.next_event_time(), Time::max());
}

TEST(Simulator, RunUntilNowRunsEventsScheduledForNow) {
  Simulator sim;
  int ran = 0;
  sim.schedule_at(Time::zero(), [&] { ++ran; });
  EXPECT_EQ(sim.run_until(Time::zero()), RunStatus::kTimeReached);
  EXPECT_EQ(ran, 1);
}

TEST(Simulator, StepRunsOneEventAtATime) {
  Simulator sim;
  EXPECT_FALSE(sim.step());
  int ran = 0;
  sim.schedule_at(Time::ms(1), [&] { ++ran; });
  EventHandle c = sim.schedule_at(Time::ms(2), [&] { ran += 100; });
  sim.schedule_at(Time::ms(3), [&] { ++ran; });
  sim.cancel(c);
  EXPECT_TRUE(sim.step());
  EXPECT_EQ(ran, 1);
  EXPECT_EQ(sim.now(), Time::ms(1));
  EXPECT_TRUE(sim.step());  // skips the cancelled event
  EXPECT_EQ(ran, 2);
  EXPECT_EQ(sim.now(), Time::ms(3));
  EXPECT_FALSE(sim.step());
}

TEST(Simulator, StopFromInsideAHandler) {
  Simulator sim;
  std::vector<int> seen;
  sim.schedule_at(Time::ms(1), [&] { seen.push_back(1); });
  sim.schedule_at(Time::ms(2), [&] {
    seen.push_back(2);
    sim.stop();
  });
  sim.schedule_at(Time::ms(2), [&] { seen.push_back(3); });
  sim.schedule_at(Time::ms(9), [&] { seen.push_back(9); });
  EXPECT_EQ(sim.run(), RunStatus::kStopped);
  EXPECT_EQ(seen, (std::vector<int>{1, 2}));
  EXPECT_EQ(sim.now(), Time::ms(2));
  EXPECT_EQ(sim.pending(), 2u);
  // run_until stopped by a handler keeps the clock at the stopping event.
  sim.schedule_at(Time::ms(5), [&] { sim.stop(); });
  EXPECT_EQ(sim.run_until(Time::ms(100)), RunStatus::kStopped);
  EXPECT_EQ(sim.now(), Time::ms(5));
  EXPECT_EQ(seen, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(sim.run(), RunStatus::kQueueEmpty);
  EXPECT_EQ(seen, (std::vector<int>{1, 2, 3, 9}));
}

TEST(Simulator, StopOutsideARunIsDiscarded) {
  Simulator sim;
  int ran = 0;
  sim.schedule_at(Time::ms(1), [&] { ++ran; });
  sim.stop();
  EXPECT_EQ(sim.run(), RunStatus::kQueueEmpty);
  EXPECT_EQ(ran, 1);
}

TEST(Simulator, PeriodicTimerFiresAtExactMultiples) {
  Simulator sim;
  std::vector<std::int64_t> fired;
  const TimerHandle t = sim.every(Time::ms(10), [&] { fired.push_back(sim.now().count_ns()); });
  EXPECT_TRUE(sim.is_active(t));
  EXPECT_EQ(sim.run_until(Time::ms(100)), RunStatus::kTimeReached);
  ASSERT_EQ(fired.size(), 10u);  // 10, 20, ..., 100 (the bound included)
  for (std::size_t i = 0; i < fired.size(); ++i) {
    EXPECT_EQ(fired[i], static_cast<std::int64_t>(i + 1) * 10'000'000);
  }
  EXPECT_EQ(sim.pending(), 1u);  // the next firing
  EXPECT_TRUE(sim.cancel(t));
  EXPECT_FALSE(sim.is_active(t));
  EXPECT_FALSE(sim.cancel(t));
  EXPECT_EQ(sim.pending(), 0u);
  EXPECT_EQ(sim.run(), RunStatus::kQueueEmpty);
  EXPECT_EQ(fired.size(), 10u);
}

TEST(Simulator, TimerFromAGivenStartCancelsItselfFromItsHandler) {
  Simulator sim;
  std::vector<std::int64_t> fired;
  TimerHandle t;
  t = sim.every_from(Time::ms(5), Time::ms(10), [&] {
    fired.push_back(sim.now().count_ns() / 1'000'000);
    if (fired.size() == 3) {
      EXPECT_TRUE(sim.cancel(t));
    }
  });
  EXPECT_EQ(sim.run(), RunStatus::kQueueEmpty);
  EXPECT_EQ(fired, (std::vector<std::int64_t>{5, 15, 25}));
  EXPECT_FALSE(sim.is_active(t));
  // The timer slot is reused; the old handle stays stale.
  int n = 0;
  const TimerHandle u = sim.every(Time::ms(1), [&] { ++n; });
  EXPECT_EQ(u.index, t.index);
  EXPECT_FALSE(sim.cancel(t));
  EXPECT_TRUE(sim.is_active(u));
  sim.run_until(Time::ms(30));
  EXPECT_EQ(n, 5);  // 26..30 ms
}

TEST(Simulator, TimersInterleaveWithEventsByPriority) {
  Simulator sim;
  std::vector<int> seen;
  sim.every(
      Time::ms(10), [&] { seen.push_back(1); }, 1);
  sim.schedule_at(
      Time::ms(10), [&] { seen.push_back(0); }, 0);
  sim.run_until(Time::ms(10));
  EXPECT_EQ(seen, (std::vector<int>{0, 1}));
}

TEST(Simulator, ScheduleBeyondTheEndOfTimeThrows) {
  Simulator sim;
  sim.schedule_at(Time::ms(1), [] {});
  sim.run();
  EXPECT_THROW(sim.schedule_after(Time::max(), [] {}), std::overflow_error);
  EXPECT_NO_THROW(sim.schedule_at(Time::max(), [] {}));
}

TEST(Simulator, HandlersMayBeMoveOnlyOrLarge) {
  Simulator sim;
  int sum = 0;
  auto owned = std::make_unique<int>(5);
  sim.schedule_at(Time::ms(1), [&sum, p = std::move(owned)] { sum += *p; });
  std::array<std::int64_t, 32> big{};  // 256 bytes: stored on the heap
  big[31] = 37;
  sim.schedule_at(Time::ms(2), [&sum, big] { sum += static_cast<int>(big[31]); });
  std::function<void()> f = [&sum] { sum += 1000; };
  sim.schedule_at(Time::ms(3), f);
  sim.run();
  EXPECT_EQ(sum, 1042);
}

TEST(Simulator, HandlerMoveAndReset) {
  auto token = std::make_shared<int>(1);
  Handler a = [token] { ++*token; };
  Handler b = std::move(a);
  EXPECT_FALSE(static_cast<bool>(a));  // NOLINT(bugprone-use-after-move): moved-from is empty
  ASSERT_TRUE(static_cast<bool>(b));
  b();
  EXPECT_EQ(*token, 2);
  EXPECT_EQ(token.use_count(), 2);
  b.reset();
  EXPECT_EQ(token.use_count(), 1);
}

TEST(SimulatorDeathTest, SchedulingInThePastIsAnInvariantViolation) {
  EXPECT_DEATH(
      {
        Simulator sim;
        sim.schedule_at(Time::ms(5), [] {});
        sim.run();
        sim.schedule_at(Time::ms(4), [] {});
      },
      "before now");
}

TEST(RunStatus, Names) {
  EXPECT_EQ(to_string(RunStatus::kQueueEmpty), "queue_empty");
  EXPECT_EQ(to_string(RunStatus::kTimeReached), "time_reached");
  EXPECT_EQ(to_string(RunStatus::kStopped), "stopped");
}

}  // namespace
}  // namespace tstsim::des
