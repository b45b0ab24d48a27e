// Statistics against published values: Wilson intervals (Newcombe 1998, Table I, method 3), Fisher's
// exact test (R's fisher.test TeaTasting example, exact hypergeometric tables), Holm's order, t quantiles, power.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "results/stats.h"

namespace autocast::results {
namespace {

struct WilsonCase {
  int k, n;
  double low, high;  // as published, 4 decimals
};

TEST(Stats, WilsonMatchesNewcombe1998) {
  // Newcombe, "Two-sided confidence intervals for the single proportion", Stat. Med. 17 (1998),
  // Table I, method 3 (score interval without continuity correction).
  const WilsonCase cases[] = {{81, 263, 0.2553, 0.3662}, {15, 148, 0.0624, 0.1605}, {0, 20, 0.0, 0.1611}, {1, 29, 0.0061, 0.1718}};
  for (const auto& c : cases) {
    const Interval i = wilson_interval(c.k, c.n);
    EXPECT_NEAR(i.low, c.low, 5e-5) << c.k << "/" << c.n;
    EXPECT_NEAR(i.high, c.high, 5e-5) << c.k << "/" << c.n;
  }
  // Symmetry k <-> n - k, and no runs = know nothing.
  const Interval a = wilson_interval(2, 5), b = wilson_interval(3, 5);
  EXPECT_NEAR(a.low, 1 - b.high, 1e-12);
  EXPECT_EQ(wilson_interval(0, 0), (Interval{0.0, 1.0}));
}

TEST(Stats, FisherMatchesKnownTables) {
  // Fisher's tea tasting (R: fisher.test(TeaTasting, alternative = "greater"), p = 0.2429 = 17/70):
  // 3 of 4 guessed "milk first" correctly against 1 of 4 wrongly.
  EXPECT_NEAR(fisher_greater(1, 4, 3, 4), 17.0 / 70.0, 1e-12);
  // All 5 candidate runs crash, no baseline run does: 1 / C(10, 5).
  EXPECT_NEAR(fisher_greater(0, 5, 5, 5), 1.0 / 252.0, 1e-12);
  EXPECT_NEAR(fisher_greater_min(0, 5, 5, 5), 1.0 / 252.0, 1e-12);
  // Equal counts: P(X >= 3) for X ~ H(N = 10, K = 6, n = 5) = (120 + 60 + 6) / 252.
  EXPECT_NEAR(fisher_greater(3, 5, 3, 5), 186.0 / 252.0, 1e-12);
  // A fall: p = 1.
  EXPECT_NEAR(fisher_greater(5, 5, 0, 5), 1.0, 1e-12);
  // Margins with no event on either side can never be significant.
  EXPECT_DOUBLE_EQ(fisher_greater_min(0, 5, 0, 5), 1.0);
  // 0/10 against 8/10: C(10, 8) / C(20, 8) = 45 / 125970.
  EXPECT_NEAR(fisher_greater(0, 10, 8, 10), 45.0 / 125970.0, 1e-15);
}

TEST(Stats, HolmStepsDownInOrder) {
  // Holm (1979): sorted 0.005, 0.01, 0.03, 0.04 -> 4 x 0.005, 3 x 0.01, 2 x 0.03, max(0.06, 0.04).
  const std::vector<double> p = {0.01, 0.04, 0.03, 0.005};
  const auto adj = holm_adjust(p);
  ASSERT_EQ(adj.size(), 4u);
  EXPECT_NEAR(adj[3], 0.02, 1e-15);
  EXPECT_NEAR(adj[0], 0.03, 1e-15);
  EXPECT_NEAR(adj[2], 0.06, 1e-15);
  EXPECT_NEAR(adj[1], 0.06, 1e-15);  // monotone: never below an earlier step
  // At alpha 0.05 the first two are rejected, the step-down stops at 0.03 > 0.05 / 2.
  int rejected = 0;
  for (double a : adj) rejected += a <= 0.05;
  EXPECT_EQ(rejected, 2);
  EXPECT_NEAR(holm_adjust({0.9, 0.8})[0], 1.0, 1e-15);  // capped at 1
  EXPECT_TRUE(holm_adjust({}).empty());
}

TEST(Stats, MeanIntervalUsesStudentT) {
  const auto m = mean_interval({1.0, 2.0, 3.0, 4.0, 5.0});
  EXPECT_DOUBLE_EQ(m.mean, 3.0);
  ASSERT_TRUE(m.ci95);
  // s = sqrt(2.5), t(4) = 2.776: 3 -+ 2.776 * sqrt(2.5 / 5).
  EXPECT_NEAR(m.ci95->high, 3.0 + 2.776 * std::sqrt(0.5), 1e-9);
  EXPECT_FALSE(mean_interval({2.0}).ci95);
  EXPECT_NEAR(t975(30), 2.042, 1e-9);
  EXPECT_NEAR(t975(60), 2.000, 1e-3);   // table: 2.000
  EXPECT_NEAR(t975(120), 1.980, 1e-3);  // table: 1.980
}

TEST(Stats, PowerIsExact) {
  // 0 -> 1 with 5 runs per side: the only table is 0/5 vs 5/5, p = 1/252, rejected at 0.01 not 0.001.
  EXPECT_NEAR(fisher_power(0.0, 1.0, 5, 5, 0.01), 1.0, 1e-12);
  EXPECT_NEAR(fisher_power(0.0, 1.0, 5, 5, 0.001), 0.0, 1e-12);
  // From 0 at level 0.01, 5 per side: rejects only 5/5 (0/5 vs 4/5 gives 5/210): power = p^5.
  EXPECT_NEAR(fisher_power(0.0, 0.9, 5, 5, 0.01), std::pow(0.9, 5), 1e-12);
  const auto r = smallest_detected_rate(0.0, 5, 0.01, 0.8);
  ASSERT_TRUE(r);
  EXPECT_NEAR(*r, 0.96, 1e-12);  // 0.95^5 = 0.774 < 0.8 <= 0.96^5 = 0.815
  EXPECT_FALSE(smallest_detected_rate(0.0, 5, 0.001, 0.8));
}

TEST(Stats, RunsForHalfWidth) {
  // At share 0.5 the half-width is about z / (2 sqrt(n)): +-5 points needs 384 runs (z^2/(4 * 0.0025) - z^2 ~ 380.3).
  const auto n = runs_for_half_width(0.5, 0.05);
  ASSERT_TRUE(n);
  const Interval at = wilson_interval(*n / 2, *n);
  EXPECT_LE((at.high - at.low) / 2, 0.05 + 1e-12);
  EXPECT_GT(*n, 370);
  EXPECT_LT(*n, 390);
  EXPECT_FALSE(runs_for_half_width(0.5, 1e-6, 1000));
}

}  // namespace
}  // namespace autocast::results
