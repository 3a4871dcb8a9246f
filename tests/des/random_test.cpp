#include "des/random.h"

#include <algorithm>
#include <cmath>
#include <concepts>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>

namespace tstsim::des {
namespace {

static_assert(std::uniform_random_bit_generator<RandomStream>);

// Golden values below were produced by an independent Python port of the same algorithms
// (Python floats are IEEE doubles; no FMA), so they pin the exact bits on every platform.

TEST(RandomStream, Xoshiro256StarStarReferenceVector) {
  // The reference implementation's output for state {1, 2, 3, 4}.
  RandomStream r = RandomStream::from_state({1, 2, 3, 4});
  const std::uint64_t expected[] = {
      11520u, 0u, 1509978240u, 1215971899390074240u, 1216172134540287360u, 607988272756665600u};
  for (const std::uint64_t e : expected) EXPECT_EQ(r.next_u64(), e);
}

TEST(RandomStream, SplitMix64ReferenceValue) {
  std::uint64_t state = 0;
  EXPECT_EQ(splitmix64(state), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(state, 0x9e3779b97f4a7c15ULL);
}

TEST(RandomStream, GoldenSeededSequence) {
  RandomStream r(42);
  EXPECT_EQ(r.next_u64(), 0x15780b2e0c2ec716ULL);
  EXPECT_EQ(r.next_u64(), 0x6104d9866d113a7eULL);
  EXPECT_EQ(r.next_u64(), 0xae17533239e499a1ULL);
  EXPECT_EQ(r.next_u32(), 0xecb8ad47u);  // upper half of 0xecb8ad4703b360a1
}

TEST(RandomStream, GoldenDerivedStreams) {
  RandomStream a = RandomStream::derive(1, "network");
  EXPECT_EQ(a.next_u64(), 0x24b30a695ad01697ULL);
  EXPECT_EQ(a.next_u64(), 0x223a472c1cb49b03ULL);
  RandomStream b = RandomStream::derive(7, std::uint64_t{3});
  EXPECT_EQ(b.next_u64(), 0x6ae0566084e30eb0ULL);
  EXPECT_EQ(b.next_u64(), 0x9e9976e1134f0c2aULL);
}

TEST(RandomStream, GoldenDistributions) {
  RandomStream u(42);
  EXPECT_EQ(u.uniform01(), 0x1.5780b2e0c2ec0p-4);
  EXPECT_EQ(u.uniform01(), 0x1.84136619b444ep-2);
  EXPECT_EQ(u.uniform01(), 0x1.5c2ea66473c93p-1);
  RandomStream n(42);
  EXPECT_EQ(n.normal(0.0, 1.0), -0x1.73d2feb0fb377p-1);
  EXPECT_EQ(n.normal(0.0, 1.0), -0x1.b088028693f9cp-3);
  EXPECT_EQ(n.normal(0.0, 1.0), 0x1.c5e21f7812a4cp-3);
  RandomStream e(42);
  EXPECT_EQ(e.exponential(2.0), 0x1.66c411e559569p-5);
  EXPECT_EQ(e.exponential(2.0), 0x1.e7d36873b4ac6p-3);
  EXPECT_EQ(e.exponential(2.0), 0x1.23badb3ab7799p-1);
  RandomStream i(42);
  const std::int64_t ints[] = {-5, -1, 2, 5, 5, 3, 2, 4};
  for (const std::int64_t v : ints) EXPECT_EQ(i.uniform_int(-5, 5), v);
  RandomStream big(42);
  EXPECT_EQ(big.uniform_int(-(std::int64_t{1} << 62), std::int64_t{1} << 62), 4536090470605270834);
  EXPECT_EQ(big.uniform_int(-(std::int64_t{1} << 62), std::int64_t{1} << 62), 2487907396605487388);
}

TEST(RandomStream, SameSeedSameSequenceAndCopiesFork) {
  RandomStream a(123);
  RandomStream b(123);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
  RandomStream c = a;
  EXPECT_EQ(c.next_u64(), a.next_u64());
  EXPECT_EQ(c.state(), a.state());
}

TEST(RandomStream, DerivedStreamsAreDistinctAndStable) {
  std::set<std::uint64_t> firsts;
  const char* names[] = {"network", "faults", "P1", "P2", "operator", ""};
  for (const char* n : names) firsts.insert(RandomStream::derive(99, n).next_u64());
  for (std::uint64_t k = 0; k < 100; ++k) {
    firsts.insert(RandomStream::derive(99, k).next_u64());
  }
  firsts.insert(RandomStream::derive(100, "network").next_u64());
  EXPECT_EQ(firsts.size(), 6u + 100u + 1u);
  EXPECT_EQ(RandomStream::derive(5, "x").state(), RandomStream::derive(5, "x").state());
}

TEST(RandomStream, UniformIntIsInclusiveAndUnbiased) {
  RandomStream r(7);
  std::vector<int> counts(7, 0);
  constexpr int kDraws = 70000;
  for (int i = 0; i < kDraws; ++i) {
    const std::int64_t v = r.uniform_int(3, 9);
    ASSERT_GE(v, 3);
    ASSERT_LE(v, 9);
    ++counts[static_cast<std::size_t>(v - 3)];
  }
  // Chi-square with 6 degrees of freedom; 22.46 is the 0.999 quantile.
  double chi2 = 0.0;
  for (const int c : counts) chi2 += (c - 10000.0) * (c - 10000.0) / 10000.0;
  EXPECT_LT(chi2, 22.46);
  EXPECT_EQ(r.uniform_int(4, 4), 4);
  // The whole int64 range works and both extremes are legal.
  const std::int64_t lo = std::numeric_limits<std::int64_t>::min();
  const std::int64_t hi = std::numeric_limits<std::int64_t>::max();
  bool negative = false;
  bool positive = false;
  for (int i = 0; i < 64; ++i) {
    const std::int64_t v = r.uniform_int(lo, hi);
    negative |= v < 0;
    positive |= v > 0;
  }
  EXPECT_TRUE(negative && positive);
}

struct Moments {
  double mean = 0.0;
  double variance = 0.0;
};
template <class F>
Moments moments(int n, F draw) {
  double sum = 0.0;
  double sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = draw();
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n;
  return {mean, sum2 / n - mean * mean};
}

// Tolerances are several standard errors wide for n = 200000 with fixed seeds.
TEST(RandomStream, UniformMoments) {
  RandomStream r(1);
  const Moments m = moments(200000, [&] { return r.uniform01(); });
  EXPECT_NEAR(m.mean, 0.5, 0.003);
  EXPECT_NEAR(m.variance, 1.0 / 12.0, 0.001);
  const Moments ab = moments(200000, [&] { return r.uniform(-2.0, 6.0); });
  EXPECT_NEAR(ab.mean, 2.0, 0.03);
  EXPECT_NEAR(ab.variance, 64.0 / 12.0, 0.06);
  for (int i = 0; i < 10000; ++i) {
    const double u = r.uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
}

TEST(RandomStream, NormalMoments) {
  RandomStream r(2);
  const Moments m = moments(200000, [&] { return r.normal(3.0, 2.0); });
  EXPECT_NEAR(m.mean, 3.0, 0.02);
  EXPECT_NEAR(m.variance, 4.0, 0.06);
  // About 68.3% within one standard deviation.
  int inside = 0;
  for (int i = 0; i < 100000; ++i) inside += std::abs(r.normal(0.0, 1.0)) < 1.0 ? 1 : 0;
  EXPECT_NEAR(inside / 100000.0, 0.6827, 0.006);
  EXPECT_EQ(r.normal(5.0, 0.0), 5.0);
}

TEST(RandomStream, ExponentialMoments) {
  RandomStream r(3);
  const Moments m = moments(200000, [&] { return r.exponential(4.0); });
  EXPECT_NEAR(m.mean, 0.25, 0.003);
  EXPECT_NEAR(m.variance, 1.0 / 16.0, 0.002);
  for (int i = 0; i < 10000; ++i) ASSERT_GE(r.exponential(1.0), 0.0);
}

TEST(RandomStream, BernoulliRateAndEdges) {
  RandomStream r(4);
  int hits = 0;
  for (int i = 0; i < 100000; ++i) hits += r.bernoulli(0.3) ? 1 : 0;
  EXPECT_NEAR(hits / 100000.0, 0.3, 0.006);
  for (int i = 0; i < 1000; ++i) {
    ASSERT_FALSE(r.bernoulli(0.0));
    ASSERT_TRUE(r.bernoulli(1.0));
  }
}

TEST(RandomStream, WorksWithStandardAlgorithms) {
  RandomStream r(8);
  std::vector<int> v{1, 2, 3, 4, 5, 6, 7, 8};
  std::shuffle(v.begin(), v.end(), r);
  std::vector<int> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8}));
}

TEST(PortableLog, MatchesLibmToAnUlpOrTwo) {
  // Oracle: the platform's std::log (not bit-identical across libms, but within ~1 ulp).
  RandomStream r(10);
  for (int i = 0; i < 100000; ++i) {
    const double x = i % 2 == 0 ? std::exp(r.uniform(-700.0, 700.0)) : r.uniform(0.5, 2.0);
    const double expected = std::log(x);
    EXPECT_NEAR(portable_log(x), expected, 4.5e-16 * std::abs(expected) + 1e-300) << x;
  }
  EXPECT_EQ(portable_log(1.0), 0.0);
  EXPECT_NEAR(portable_log(2.0), 0.69314718055994530942, 1e-16);
  EXPECT_NEAR(portable_log(5e-324), -744.44007192138126, 1e-12);  // subnormal
  EXPECT_EQ(portable_log(0.0), -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(portable_log(-1.0)));
  EXPECT_EQ(portable_log(std::numeric_limits<double>::infinity()),
            std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace tstsim::des
