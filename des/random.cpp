#include "des/random.h"

#include <cmath>

#include "common/error.h"

namespace tstsim::des {

std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

RandomStream::RandomStream(std::uint64_t seed) noexcept {
  std::uint64_t sm = seed;
  for (auto& w : s_) w = splitmix64(sm);
  // SplitMix64 outputs are a bijection of distinct counters: four zeros cannot happen.
}

RandomStream RandomStream::derive(std::uint64_t run_seed, std::string_view stream_name) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a 64
  for (const char c : stream_name) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  std::uint64_t sm = run_seed;
  const std::uint64_t mixed = splitmix64(sm) ^ h;
  return RandomStream(mixed);
}

RandomStream RandomStream::derive(std::uint64_t run_seed, std::uint64_t index) noexcept {
  // A different constant than the name path so index k and some name never collide by design.
  std::uint64_t sm = run_seed ^ 0x5851f42d4c957f2dULL;
  const std::uint64_t a = splitmix64(sm);
  std::uint64_t sm2 = index + a;
  return RandomStream(splitmix64(sm2));
}

RandomStream RandomStream::from_state(const std::array<std::uint64_t, 4>& state) {
  TSTSIM_DEMAND_MSG((state[0] | state[1] | state[2] | state[3]) != 0,
                    "xoshiro256** state must not be all zero");
  RandomStream r;
  r.s_ = state;
  return r;
}

std::int64_t RandomStream::uniform_int(std::int64_t lo, std::int64_t hi) {
  TSTSIM_DEMAND_MSG(lo <= hi, "uniform_int: lo > hi");
  const std::uint64_t span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo);
  if (span == std::numeric_limits<std::uint64_t>::max()) {
    return static_cast<std::int64_t>(next_u64());  // the whole int64 range
  }
  const std::uint64_t s = span + 1;
  unsigned __int128 m = static_cast<unsigned __int128>(next_u64()) * s;
  auto low = static_cast<std::uint64_t>(m);
  if (low < s) {
    const std::uint64_t threshold = (0 - s) % s;
    while (low < threshold) {
      m = static_cast<unsigned __int128>(next_u64()) * s;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(lo) +
                                   static_cast<std::uint64_t>(m >> 64));
}

double RandomStream::normal(double mean, double sd) {
  TSTSIM_DEMAND_MSG(sd >= 0.0, "normal: negative standard deviation");
  if (has_spare_) {
    has_spare_ = false;
    return mean + sd * spare_normal_;
  }
  double u = 0.0;
  double v = 0.0;
  double q = 0.0;
  do {
    u = 2.0 * uniform01() - 1.0;
    v = 2.0 * uniform01() - 1.0;
    q = u * u + v * v;
  } while (q >= 1.0 || q == 0.0);
  // sqrt is correctly rounded by IEEE-754, portable_log is ours: both are platform-independent.
  const double f = std::sqrt(-2.0 * portable_log(q) / q);
  spare_normal_ = v * f;
  has_spare_ = true;
  return mean + sd * (u * f);
}

double RandomStream::exponential(double rate) {
  TSTSIM_DEMAND_MSG(rate > 0.0, "exponential: rate must be > 0");
  // 1 - u is in (0, 1]: the log is finite.
  return -portable_log(1.0 - uniform01()) / rate;
}

double portable_log(double x) noexcept {
  if (std::isnan(x) || x < 0.0) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0.0) return -std::numeric_limits<double>::infinity();
  if (std::isinf(x)) return x;
  // x = m * 2^e with m in [sqrt(1/2), sqrt(2)); frexp and ldexp are exact.
  int e = 0;
  double m = std::frexp(x, &e);  // m in [0.5, 1)
  if (m < 0.70710678118654752440) {
    m *= 2.0;
    --e;
  }
  // log(m) = 2 atanh(s) = 2 (s + s^3/3 + s^5/5 + ...), s = (m - 1) / (m + 1), |s| < 0.1716.
  const double f = m - 1.0;  // exact (Sterbenz)
  const double s = f / (f + 2.0);
  const double s2 = s * s;
  // log(1+f) = 2s + s R with R = 2 s^2 (1/3 + s^2/5 + s^4/7 + ...), evaluated as in fdlibm:
  // log(1+f) = f - (f^2/2 - s (f^2/2 + R)). Terms up to s^24/25: the rest is below 2^-60.
  static constexpr double kInvOdd[] = {1.0 / 3,  1.0 / 5,  1.0 / 7,  1.0 / 9,  1.0 / 11, 1.0 / 13,
                                       1.0 / 15, 1.0 / 17, 1.0 / 19, 1.0 / 21, 1.0 / 23, 1.0 / 25};
  double p = kInvOdd[11];
  for (int k = 10; k >= 0; --k) p = p * s2 + kInvOdd[k];
  const double big_r = 2.0 * s2 * p;
  const double hfsq = 0.5 * f * f;
  const double log_m = f - (hfsq - s * (hfsq + big_r));
  constexpr double kLn2Hi = 6.93147180369123816490e-01;  // upper bits of ln 2 (exact * e)
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  const auto de = static_cast<double>(e);
  return de * kLn2Hi + (log_m + de * kLn2Lo);
}

}  // namespace tstsim::des
