#pragma once
// Seeded random streams, written by hand (SplitMix64 seeding, xoshiro256** generator, and the
// distributions below) so the same seed gives the same numbers with any standard library.

#include <array>
#include <cstdint>
#include <limits>
#include <string_view>

namespace tstsim::des {

/// One component's stream of pseudo-random numbers. Value type: copying it forks the sequence.
/// Derive one stream per component from the run seed and a stable name (or index) so adding a
/// component does not shift the numbers another one sees.
///
/// Also a UniformRandomBitGenerator (result_type, min(), max(), operator()).
class RandomStream final {
 public:
  using result_type = std::uint64_t;

  /// A stream whose state is expanded from `seed` with SplitMix64.
  explicit RandomStream(std::uint64_t seed) noexcept;
  /// The stream named `stream_name` of the run seeded `run_seed` (FNV-1a of the name mixed with
  /// the seed). Stable across platforms and releases: changing it changes every log.
  [[nodiscard]] static RandomStream derive(std::uint64_t run_seed,
                                           std::string_view stream_name) noexcept;
  /// The stream number `index` of the run seeded `run_seed`.
  [[nodiscard]] static RandomStream derive(std::uint64_t run_seed, std::uint64_t index) noexcept;
  /// A stream with exactly this xoshiro256** state (not all zero), for tests and checkpoints.
  [[nodiscard]] static RandomStream from_state(const std::array<std::uint64_t, 4>& state);
  /// The generator state (the cached spare normal deviate is not part of it).
  [[nodiscard]] const std::array<std::uint64_t, 4>& state() const noexcept { return s_; }

  /// 64 uniformly random bits (xoshiro256**).
  std::uint64_t next_u64() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// 32 uniformly random bits (the upper half of next_u64()).
  std::uint32_t next_u32() noexcept { return static_cast<std::uint32_t>(next_u64() >> 32); }
  /// Uniform in [0, 1), a multiple of 2^-53.
  double uniform01() noexcept { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  /// Uniform in [a, b) (a <= b; returns a when a == b).
  double uniform(double a, double b) noexcept { return a + (b - a) * uniform01(); }
  /// Uniform integer in [lo, hi], both inclusive, unbiased (Lemire's method). Requires lo <= hi.
  std::int64_t uniform_int(std::int64_t lo, std::int64_t hi);
  /// Normal deviate with mean `mean` and standard deviation `sd` >= 0 (Marsaglia polar method;
  /// deviates are produced in pairs, the second is cached for the next call).
  double normal(double mean, double sd);
  /// Exponential deviate with rate `rate` > 0 (mean 1/rate), by inverse CDF.
  double exponential(double rate);
  /// True with probability p (p <= 0: never, p >= 1: always). Always consumes one draw.
  bool bernoulli(double p) noexcept { return uniform01() < p; }

  static constexpr result_type min() noexcept { return 0; }
  static constexpr result_type max() noexcept { return std::numeric_limits<result_type>::max(); }
  result_type operator()() noexcept { return next_u64(); }

 private:
  RandomStream() noexcept = default;
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept {
    return (x << k) | (x >> (64 - k));
  }

  std::array<std::uint64_t, 4> s_{};
  double spare_normal_ = 0.0;
  bool has_spare_ = false;
};

/// One SplitMix64 step: advances `state` and returns the next output.
[[nodiscard]] std::uint64_t splitmix64(std::uint64_t& state) noexcept;

/// Natural logarithm of x > 0 computed with + - * / only (no libm), so its result is identical
/// on every IEEE-754 platform. Accurate to a few ulp; returns -inf for 0 and NaN for x < 0.
[[nodiscard]] double portable_log(double x) noexcept;

}  // namespace tstsim::des
