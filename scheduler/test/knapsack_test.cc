#include "scheduler/knapsack.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "sim/core/rng.h"

namespace autocast::scheduler {
namespace {

double value_of(const std::vector<KnapsackItem>& items, const std::vector<int>& idx, std::int64_t* size = nullptr) {
  double v = 0.0;
  std::int64_t s = 0;
  for (int i : idx) { v += items[i].value; s += items[i].size; }
  if (size) *size = s;
  return v;
}

double brute(const std::vector<KnapsackItem>& items, std::int64_t cap) {
  double best = 0.0;
  for (std::uint32_t m = 0; m < (1u << items.size()); ++m) {
    std::int64_t s = 0;
    double v = 0.0;
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (m & (1u << i)) { s += items[i].size; v += items[i].value; }
    }
    if (s <= cap) best = std::max(best, v);
  }
  return best;
}

std::vector<KnapsackItem> random_items(RngStream& rng, int n, std::int64_t max_size, std::int64_t quantum) {
  std::vector<KnapsackItem> items;
  for (int i = 0; i < n; ++i) items.push_back({quantum * rng.uniform_int(1, max_size), rng.uniform(0.0, 10.0)});
  return items;
}

TEST(Knapsack, ExactEqualsBruteForce) {
  RngStream rng(11, "knapsack.test");
  for (int trial = 0; trial < 300; ++trial) {
    const int n = static_cast<int>(rng.uniform_int(0, 12));
    const std::int64_t quantum = trial % 2 ? 24 : 1;  // exercises the gcd scaling
    const auto items = random_items(rng, n, 50, quantum);
    const std::int64_t cap = quantum * rng.uniform_int(1, 200) + (trial % 3);  // not always a multiple
    auto idx = knapsack_exact(items, cap);
    ASSERT_TRUE(idx.ok());
    std::int64_t size = 0;
    const double v = value_of(items, *idx, &size);
    EXPECT_LE(size, cap);
    EXPECT_NEAR(v, brute(items, cap), 1e-9) << "trial " << trial;
  }
}

TEST(Knapsack, FptasWithinEpsilonOfOptimum) {
  RngStream rng(12, "knapsack.test");
  for (double eps : {0.5, 0.2, 0.1, 0.01}) {
    for (int trial = 0; trial < 150; ++trial) {
      const auto items = random_items(rng, static_cast<int>(rng.uniform_int(1, 12)), 60, 1);
      const std::int64_t cap = rng.uniform_int(1, 250);
      auto idx = knapsack_fptas(items, cap, eps);
      ASSERT_TRUE(idx.ok());
      std::int64_t size = 0;
      const double v = value_of(items, *idx, &size);
      const double opt = brute(items, cap);
      EXPECT_LE(size, cap);
      EXPECT_GE(v, (1.0 - eps) * opt - 1e-9) << "eps " << eps << " trial " << trial;
      EXPECT_LE(v, opt + 1e-9);
    }
  }
}

TEST(Knapsack, LimitsAndBadEpsilon) {
  const std::vector<KnapsackItem> items{{1, 1.0}, {3, 2.0}};
  EXPECT_FALSE(knapsack_exact(items, 1000, 10).ok());
  EXPECT_FALSE(knapsack_fptas(items, 10, 0.0).ok());
  EXPECT_FALSE(knapsack_fptas(items, 10, 1.0).ok());
  EXPECT_FALSE(knapsack_fptas(items, 10, 0.1, 5).ok());
  auto none = knapsack_exact(items, 0);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

}  // namespace
}  // namespace autocast::scheduler
