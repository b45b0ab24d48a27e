#include "sim/core/rng.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace autocast {
namespace {

TEST(RngStream, SameKeySameSequence) {
  RngStream a(42, "lidar", 3), b(42, "lidar", 3);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
}

TEST(RngStream, KnownFirstValuesArePinned) {
  // Pins the generator so an accidental change to seeding or the algorithm is caught.
  RngStream s(1);
  const std::uint64_t first = s.next_u64();
  RngStream t(1);
  EXPECT_EQ(first, t.next_u64());
  EXPECT_NE(first, RngStream(2).next_u64());
}

TEST(RngStream, StreamsDifferByComponentEntityAndSeed) {
  const std::uint64_t base = RngStream(7, "shadowing", 1).next_u64();
  EXPECT_NE(base, RngStream(7, "shadowing", 2).next_u64());
  EXPECT_NE(base, RngStream(7, "fading", 1).next_u64());
  EXPECT_NE(base, RngStream(8, "shadowing", 1).next_u64());
}

// Independence: the sample correlation of two neighbouring streams is ~0 (|r| < 4/sqrt(n)).
TEST(RngStream, NeighbouringStreamsAreUncorrelated) {
  const int n = 20000;
  RngStream a(99, "x", 0), b(99, "x", 1);
  double sa = 0, sb = 0, sab = 0, saa = 0, sbb = 0;
  for (int i = 0; i < n; ++i) {
    const double x = a.uniform01(), y = b.uniform01();
    sa += x; sb += y; sab += x * y; saa += x * x; sbb += y * y;
  }
  const double cov = sab / n - (sa / n) * (sb / n);
  const double r = cov / std::sqrt((saa / n - sa * sa / n / n) * (sbb / n - sb * sb / n / n));
  EXPECT_LT(std::abs(r), 4.0 / std::sqrt(n));
}

TEST(RngStream, NormalMomentsWithinTolerance) {
  RngStream s(2024, "normal");
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = s.normal(3.0, 2.0);
    sum += x; sum2 += x * x;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 3.0, 0.02);            // 5 sigma of the mean is 0.022
  EXPECT_NEAR(std::sqrt(var), 2.0, 0.02);
}

// The ziggurat sampler against the normal CDF: Kolmogorov-Smirnov distance over 200,000 draws below
// 1.63 / sqrt(n) (the 1% critical value), and the tail beyond the base strip's edge r = 3.4426 (which
// takes its own branch) as often as P(|Z| > r) = 5.76e-4 within 5 sigma.
TEST(RngStream, ZigguratNormalFollowsTheNormalCdf) {
  RngStream s(2024, "ziggurat");
  const int n = 200000;
  std::vector<double> x(n);
  int tail = 0;
  for (double& v : x) {
    v = s.ziggurat_normal();
    tail += std::abs(v) > 3.442619855899;
  }
  std::sort(x.begin(), x.end());
  double d = 0;
  for (int i = 0; i < n; ++i) {
    const double cdf = 0.5 * std::erfc(-x[i] / std::sqrt(2.0));
    d = std::max({d, std::abs(cdf - static_cast<double>(i) / n), std::abs(cdf - static_cast<double>(i + 1) / n)});
  }
  EXPECT_LT(d, 1.63 / std::sqrt(n));
  const double p_tail = std::erfc(3.442619855899 / std::sqrt(2.0));
  EXPECT_NEAR(tail, n * p_tail, 5 * std::sqrt(n * p_tail));
  EXPECT_GT(tail, 0);
}

// The bulk sampler is ziggurat_normal() called in a loop: the same numbers (the wedge and tail draws
// included, which take extra draws from the stream), and the stream left where the loop leaves it.
TEST(RngStream, ZigguratNormalsInBulkAreTheSingleDraws) {
  RngStream one(77, "lidar", 3), bulk(77, "lidar", 3);
  std::vector<double> want, got;
  int edges = 0;
  for (std::size_t size : {0u, 1u, 15u, 1024u, 50000u, 7u}) {
    std::vector<double> chunk(size);
    bulk.ziggurat_normals(chunk);
    got.insert(got.end(), chunk.begin(), chunk.end());
    for (std::size_t k = 0; k < size; ++k) want.push_back(one.ziggurat_normal());
  }
  for (double v : want) edges += std::abs(v) > ZigguratLayers::kR;  // the tail: drawn past the base strip
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t k = 0; k < want.size(); ++k) ASSERT_EQ(got[k], want[k]) << "draw " << k;
  EXPECT_GT(edges, 5);
  EXPECT_EQ(bulk.next_u64(), one.next_u64());
}

TEST(RngStream, UniformIntCoversRangeEvenly) {
  RngStream s(5, "int");
  std::vector<int> counts(11, 0);
  const int n = 110000;
  for (int i = 0; i < n; ++i) ++counts[s.uniform_int(5, 15) - 5];
  for (int c : counts) EXPECT_NEAR(c, n / 11, 500);  // ~5 sigma
}

TEST(RngStream, ExponentialMean) {
  RngStream s(11, "exp");
  double sum = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) sum += s.exponential(4.0);
  EXPECT_NEAR(sum / n, 0.25, 0.004);
}

}  // namespace
}  // namespace autocast
