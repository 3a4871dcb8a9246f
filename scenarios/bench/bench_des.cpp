// `tstsim bench des`: event-queue throughput (the classic hold model) on the kernel and, as the
// yardstick, on a plain std::priority_queue in the same run; simulated-network throughput.
// Wall-clock time is used only to report speed, never in results.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <functional>
#include <ostream>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "des/network.h"
#include "des/random.h"
#include "des/simulator.h"
#include "scenarios/cli/cli.h"

namespace tstsim::cli {
namespace {

// Rates are per second of this thread's CPU time, so other processes sharing the core (a busy
// 2-core machine) do not count against the figure; wall time is reported alongside.
struct Stopwatch {
  std::chrono::steady_clock::time_point wall0 = std::chrono::steady_clock::now();
  double cpu0 = cpu_now();
  static double cpu_now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
  }
  [[nodiscard]] double cpu_seconds() const { return cpu_now() - cpu0; }
  [[nodiscard]] double wall_seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  }
};

struct Rate {
  double per_cpu_second = 0.0;
  double per_wall_second = 0.0;
};

Rate rate(double count, const Stopwatch& w) {
  return {count / w.cpu_seconds(), count / w.wall_seconds()};
}

// Hold model: a constant population of pending events; each event, when it runs, schedules one
// new event a random increment later (uniform in [1, 2^20] ns).
struct Hold {
  des::Simulator* sim;
  des::RandomStream* rng;
  void operator()() const {
    sim->schedule_after(des::Time::ns(1 + static_cast<std::int64_t>(rng->next_u64() >> 44)),
                        Hold{sim, rng});
  }
};

Rate hold_events_per_second(std::size_t population, std::uint64_t events) {
  des::Simulator sim;
  des::RandomStream rng(42);
  for (std::size_t i = 0; i < population; ++i) {
    sim.schedule_at(des::Time::ns(static_cast<std::int64_t>(rng.next_u64() >> 44)),
                    Hold{&sim, &rng});
  }
  // Warm up so the heap reaches its steady shape, then measure.
  for (std::uint64_t i = 0; i < events / 10; ++i) sim.step();
  const Stopwatch w;
  for (std::uint64_t i = 0; i < events; ++i) sim.step();
  return rate(static_cast<double>(events), w);
}

// The textbook event queue the kernel is measured against: a std::priority_queue (binary heap)
// of (time, priority, insertion counter, std::function) events, popped by copy. Same hold
// model, same random stream, same population as hold_events_per_second.
class BinaryHeapQueue {
 public:
  void schedule_at(std::int64_t t_ns, std::function<void()> fn) {
    queue_.push(Event{t_ns, 0, seq_++, std::move(fn)});
  }
  void schedule_after(std::int64_t delay_ns, std::function<void()> fn) {
    schedule_at(now_ns_ + delay_ns, std::move(fn));
  }
  void step() {
    Event e = queue_.top();
    queue_.pop();
    now_ns_ = e.t_ns;
    e.fn();
  }

 private:
  struct Event {
    std::int64_t t_ns;
    int priority;
    std::uint64_t seq;
    std::function<void()> fn;
  };
  struct Later {
    bool operator()(const Event& a, const Event& b) const {
      if (a.t_ns != b.t_ns) return a.t_ns > b.t_ns;
      if (a.priority != b.priority) return a.priority > b.priority;
      return a.seq > b.seq;
    }
  };
  std::priority_queue<Event, std::vector<Event>, Later> queue_;
  std::int64_t now_ns_ = 0;
  std::uint64_t seq_ = 0;
};

struct BaselineHold {
  BinaryHeapQueue* q;
  des::RandomStream* rng;
  void operator()() const {
    q->schedule_after(1 + static_cast<std::int64_t>(rng->next_u64() >> 44), BaselineHold{q, rng});
  }
};

Rate baseline_hold_events_per_second(std::size_t population, std::uint64_t events) {
  BinaryHeapQueue q;
  des::RandomStream rng(42);
  for (std::size_t i = 0; i < population; ++i)
    q.schedule_at(static_cast<std::int64_t>(rng.next_u64() >> 44), BaselineHold{&q, &rng});
  for (std::uint64_t i = 0; i < events / 10; ++i) q.step();
  const Stopwatch w;
  for (std::uint64_t i = 0; i < events; ++i) q.step();
  return rate(static_cast<double>(events), w);
}

// Closed-loop network load: `in_flight` messages circulate among `n` endpoints; each delivery
// sends a new 64-byte message to a random other endpoint over a jittery, lossless link.
Rate network_messages_per_second(std::uint64_t messages) {
  des::Simulator sim;
  des::LinkModel link;
  link.base_latency = des::Time::ms(2);
  link.bandwidth_bytes_per_s = 1e6;
  link.jitter = des::Time::us(500);
  des::Network net(sim, des::RandomStream::derive(7, "network"), link);
  des::RandomStream pick(11);
  constexpr int kEndpoints = 16;
  constexpr int kInFlight = 1000;
  std::uint64_t delivered = 0;
  for (int i = 0; i < kEndpoints; ++i) {
    net.add_endpoint("P" + std::to_string(i), [&](const des::Delivery& d) {
      ++delivered;
      auto to = static_cast<des::EndpointId>(pick.uniform_int(0, kEndpoints - 2));
      if (to >= d.to) ++to;
      net.send(d.to, to, des::Message{"bench", std::vector<std::uint8_t>(64)});
    });
  }
  for (int i = 0; i < kInFlight; ++i) {
    net.send(i % kEndpoints, (i + 1) % kEndpoints,
             des::Message{"bench", std::vector<std::uint8_t>(64)});
  }
  const Stopwatch w;
  while (delivered < messages && sim.step()) {
  }
  return rate(static_cast<double>(delivered), w);
}

}  // namespace

nlohmann::json bench_des(std::ostream& out) {
  constexpr std::size_t kPending = 10'000;
  constexpr std::uint64_t kEvents = 4'000'000;
  constexpr std::uint64_t kMessages = 1'000'000;
  constexpr int kReps = 5;
  // Kernel and baseline alternate, so a busy spell on the machine hits both alike.
  Rate events;
  Rate baseline;
  for (int rep = 0; rep < kReps; ++rep) {
    const Rate r = hold_events_per_second(kPending, kEvents);
    events.per_cpu_second = std::max(events.per_cpu_second, r.per_cpu_second);
    events.per_wall_second = std::max(events.per_wall_second, r.per_wall_second);
    const Rate b = baseline_hold_events_per_second(kPending, kEvents);
    baseline.per_cpu_second = std::max(baseline.per_cpu_second, b.per_cpu_second);
    baseline.per_wall_second = std::max(baseline.per_wall_second, b.per_wall_second);
  }
  const double speedup = events.per_cpu_second / baseline.per_cpu_second;
  out << "des hold model, " << kPending << " pending events, " << kEvents
      << " events per run, best of " << kReps << ": " << events.per_cpu_second / 1e6
      << " M events per CPU second (" << events.per_wall_second / 1e6 << " M per wall second)\n";
  out << "same hold model on std::priority_queue (binary heap, std::function events): "
      << baseline.per_cpu_second / 1e6 << " M events per CPU second ("
      << baseline.per_wall_second / 1e6 << " M per wall second); kernel speedup " << speedup
      << "x\n";
  Rate messages;
  for (int rep = 0; rep < kReps; ++rep) {
    const Rate r = network_messages_per_second(kMessages);
    messages.per_cpu_second = std::max(messages.per_cpu_second, r.per_cpu_second);
    messages.per_wall_second = std::max(messages.per_wall_second, r.per_wall_second);
  }
  out << "des network, 16 endpoints, 1000 messages in flight, 64 B payloads, best of " << kReps
      << ": " << messages.per_cpu_second / 1e6 << " M messages per CPU second ("
      << messages.per_wall_second / 1e6 << " M per wall second)\n";
  return {{"events_per_second", events.per_cpu_second},
          {"baseline_events_per_second", baseline.per_cpu_second},
          {"speedup_vs_binary_heap", speedup},
          {"messages_per_second", messages.per_cpu_second}};
}

}  // namespace tstsim::cli
