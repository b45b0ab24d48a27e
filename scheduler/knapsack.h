// 0/1 knapsack solvers used per frame by the FPTAS and the exact per-frame scheduler (Eq. 4.5:
// DP(CxK, S_f) = max{DP(CxK \ o, S_f), H_o + DP(CxK \ o, S_f - s_o)}). Public so that tests can
// check them against brute force on their own.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "sim/core/status.h"

namespace autocast::scheduler {

struct KnapsackItem {
  std::int64_t size = 0;  // bytes, > 0
  double value = 0.0;     // >= 0
  bool operator==(const KnapsackItem&) const = default;
};

// Exact optimum by dynamic programming over capacity. Sizes and capacity are first divided by the
// gcd of all item sizes (exact: sums of multiples of g fit in C iff they fit in floor(C/g) * g), so
// 24-byte points cost capacity/24 cells. Returns the chosen item indices, ascending. Errors when
// n * (capacity/g + 1) exceeds max_cells (the DP table would be too large), naming the size.
Expected<std::vector<int>> knapsack_exact(std::span<const KnapsackItem> items, std::int64_t capacity,
                                          std::int64_t max_cells = 2'000'000'000);
std::int64_t knapsack_exact_cells(std::span<const KnapsackItem> items, std::int64_t capacity);

// FPTAS (profit scaling; Ibarra & Kim 1975, as in Vazirani, "Approximation Algorithms", §8.2, with
// the lower bound LB = max(density-greedy value, best single item) <= OPT <= 2 LB): scale values by
// K = eps * LB / n, run the exact DP over scaled profit (minimum size per profit, at most 2n/eps
// profit levels). The result is >= (1 - eps) * OPT. O(n^2 / eps) time. Errors when
// n * (2n/eps + 1) exceeds max_cells, or eps is not in (0, 1).
Expected<std::vector<int>> knapsack_fptas(std::span<const KnapsackItem> items, std::int64_t capacity, double eps,
                                          std::int64_t max_cells = 2'000'000'000);
std::int64_t knapsack_fptas_cells(std::size_t n, double eps);

}  // namespace autocast::scheduler
