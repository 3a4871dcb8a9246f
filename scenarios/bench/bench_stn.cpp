// `tstsim bench stn`: full STN check on 10,000 variables / 50,000 constraints (target <= 50 ms)
// and the median incremental add-and-check on a 200-variable / 1,000-constraint network
// (target <= 20 us).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <ostream>
#include <vector>

#include "des/random.h"
#include "scenarios/cli/cli.h"
#include "tst/stn.h"

namespace tstsim::cli {
namespace {

constexpr std::int64_t kSecond = 1'000'000'000;

// A consistent network: a hidden schedule t[] within 10 h; each constraint v - u <= t[v] - t[u]
// + slack, with slack >= 0, plus every variable within [0, 10 h] of the origin.
struct Network {
  tst::Stn stn;
  std::vector<std::int64_t> hidden;
};

Network make_network(int vars, int constraints, std::uint64_t seed) {
  des::RandomStream rng(seed);
  Network net;
  net.hidden.push_back(0);
  const std::int64_t horizon = 36'000 * kSecond;
  for (int i = 0; i < vars - 1; ++i) {
    net.stn.add_variable("v" + std::to_string(i + 1));
    net.hidden.push_back(rng.uniform_int(0, horizon));
  }
  int added = 0;
  for (int i = 1; i < vars && added + 1 < constraints; ++i, added += 2) {
    net.stn.add_interval(tst::kOrigin, i, 0, horizon);
  }
  for (; added < constraints; ++added) {
    const auto u = static_cast<tst::VarId>(rng.uniform_int(1, vars - 1));
    const auto v = static_cast<tst::VarId>(rng.uniform_int(1, vars - 1));
    const std::int64_t slack = rng.uniform_int(0, 600 * kSecond);
    net.stn.add_constraint(u, v, net.hidden[v] - net.hidden[u] + slack);
  }
  return net;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

using Clock = std::chrono::steady_clock;
double elapsed_us(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

}  // namespace

nlohmann::json bench_stn(std::ostream& out) {
  // Full check, large network.
  Network big = make_network(10'000, 50'000, 1);
  std::vector<double> full_ms;
  bool consistent = true;
  for (int rep = 0; rep < 7; ++rep) {
    const auto t0 = Clock::now();
    const tst::StnResult r = big.stn.check();
    const auto t1 = Clock::now();
    consistent = consistent && r.consistent;
    full_ms.push_back(elapsed_us(t0, t1) / 1000.0);
  }
  const double full_check_ms = median(full_ms);
  out << "full check, 10000 variables / 50000 constraints: " << full_check_ms
      << " ms median of 7 (target <= 50 ms)" << (consistent ? "" : " [UNEXPECTED: inconsistent]")
      << '\n';

  // Incremental add-and-check, small network; each added constraint is removed again (not
  // timed) so every measurement sees the same network size.
  Network small = make_network(200, 1'000, 2);
  (void)small.stn.is_consistent();  // establish the incremental state
  des::RandomStream rng(3);
  std::vector<double> add_us;
  int accepted = 0;
  const int kOps = 20'000;
  add_us.reserve(kOps);
  for (int op = 0; op < kOps; ++op) {
    const auto u = static_cast<tst::VarId>(rng.uniform_int(1, 199));
    const auto v = static_cast<tst::VarId>(rng.uniform_int(1, 199));
    // Tight constraints (up to 5 min tighter than the hidden schedule allows): many move part
    // of the current solution, some are rejected with a witness.
    const std::int64_t slack = rng.uniform_int(-300 * kSecond, 60 * kSecond);
    const std::int64_t w = small.hidden[v] - small.hidden[u] + slack;
    const auto t0 = Clock::now();
    const tst::AddResult r = small.stn.add_and_check(u, v, w);
    const auto t1 = Clock::now();
    add_us.push_back(elapsed_us(t0, t1));
    if (r.consistent) {
      ++accepted;
      small.stn.remove_constraint(r.ids[0]);
    }
  }
  const double add_check_us = median(add_us);
  std::vector<double> sorted = add_us;
  std::sort(sorted.begin(), sorted.end());
  const double add_p90_us = sorted[sorted.size() * 9 / 10];
  std::vector<double> small_full_us;
  for (int rep = 0; rep < 21; ++rep) {
    const auto t0 = Clock::now();
    (void)small.stn.check();
    small_full_us.push_back(elapsed_us(t0, Clock::now()));
  }
  const double small_full = median(small_full_us);
  out << "add-and-check, 200 variables / 1000 constraints: " << add_check_us << " us median of "
      << kOps << " (target <= 20 us); " << accepted << " accepted, " << (kOps - accepted)
      << " rejected with a witness; p90 " << add_p90_us << " us\n";
  out << "full check of the same small network: " << small_full << " us median (incremental is "
      << (add_check_us > 0 ? small_full / add_check_us : 0.0) << "x faster)\n";
  return {{"full_check_ms", full_check_ms}, {"add_check_us", add_check_us},
          {"add_check_p90_us", add_p90_us}, {"full_check_small_us", small_full},
          {"add_accepted", accepted},       {"add_rejected", kOps - accepted}};
}

}  // namespace tstsim::cli
