#include "scheduler/knapsack.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace autocast::scheduler {
namespace {

// One decision bit per (item, cell) for reconstruction: n x cells bits.
class BitTable {
 public:
  BitTable(std::size_t rows, std::size_t cols) : cols_(cols), words_((rows * cols + 63) / 64, 0) {}
  void set(std::size_t r, std::size_t c) { const std::size_t b = r * cols_ + c; words_[b >> 6] |= 1ull << (b & 63); }
  bool get(std::size_t r, std::size_t c) const { const std::size_t b = r * cols_ + c; return (words_[b >> 6] >> (b & 63)) & 1ull; }

 private:
  std::size_t cols_;
  std::vector<std::uint64_t> words_;
};

std::int64_t size_gcd(std::span<const KnapsackItem> items) {
  std::int64_t g = 0;
  for (const auto& it : items) g = std::gcd(g, it.size);
  return g == 0 ? 1 : g;
}

}  // namespace

std::int64_t knapsack_exact_cells(std::span<const KnapsackItem> items, std::int64_t capacity) {
  if (items.empty() || capacity <= 0) return 0;
  return static_cast<std::int64_t>(items.size()) * (capacity / size_gcd(items) + 1);
}

Expected<std::vector<int>> knapsack_exact(std::span<const KnapsackItem> items, std::int64_t capacity,
                                          std::int64_t max_cells) {
  std::vector<int> chosen;
  if (items.empty() || capacity <= 0) return chosen;
  const std::int64_t cells = knapsack_exact_cells(items, capacity);
  if (cells > max_cells) {
    return Error{"knapsack_exact: " + std::to_string(items.size()) + " items x " + std::to_string(cells / static_cast<std::int64_t>(items.size())) +
                 " capacity cells = " + std::to_string(cells) + " > max_cells " + std::to_string(max_cells)};
  }
  const std::int64_t g = size_gcd(items);
  const auto w = static_cast<std::size_t>(capacity / g);
  std::vector<double> best(w + 1, 0.0);
  BitTable take(items.size(), w + 1);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const auto s = static_cast<std::size_t>(items[i].size / g);
    if (s > w) continue;
    const double v = items[i].value;
    for (std::size_t c = w; c >= s; --c) {
      const double cand = best[c - s] + v;
      if (cand > best[c]) { best[c] = cand; take.set(i, c); }  // strict: ties keep the earlier choice
      if (c == s) break;
    }
  }
  std::size_t c = w;
  for (std::size_t i = items.size(); i-- > 0;) {
    if (take.get(i, c)) { chosen.push_back(static_cast<int>(i)); c -= static_cast<std::size_t>(items[i].size / g); }
  }
  std::reverse(chosen.begin(), chosen.end());
  return chosen;
}

std::int64_t knapsack_fptas_cells(std::size_t n, double eps) {
  if (n == 0 || !(eps > 0.0)) return 0;
  const double levels = std::floor(2.0 * static_cast<double>(n) / eps) + 1.0;
  const double cells = static_cast<double>(n) * levels;
  return cells > 9e18 ? std::numeric_limits<std::int64_t>::max() : static_cast<std::int64_t>(cells);
}

Expected<std::vector<int>> knapsack_fptas(std::span<const KnapsackItem> items, std::int64_t capacity, double eps,
                                          std::int64_t max_cells) {
  if (!(eps > 0.0 && eps < 1.0)) return Error{"knapsack_fptas: eps = " + std::to_string(eps) + " (expected 0 < eps < 1)"};
  std::vector<int> chosen;
  // Only items that fit alone and are worth something can be part of a solution.
  std::vector<int> idx;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].size <= capacity && items[i].value > 0.0) idx.push_back(static_cast<int>(i));
  }
  if (idx.empty()) return chosen;
  const std::size_t n = idx.size();
  const std::int64_t cells = knapsack_fptas_cells(n, eps);
  if (cells > max_cells) {
    return Error{"knapsack_fptas: " + std::to_string(n) + " items at eps " + std::to_string(eps) + " need " +
                 std::to_string(cells) + " cells > max_cells " + std::to_string(max_cells)};
  }
  // Lower bound: density greedy (skipping what does not fit) or the best single item.
  std::vector<int> by_density = idx;
  std::stable_sort(by_density.begin(), by_density.end(), [&](int a, int b) {
    return items[a].value * static_cast<double>(items[b].size) > items[b].value * static_cast<double>(items[a].size);
  });
  double greedy = 0.0, vmax = 0.0;
  std::int64_t room = capacity;
  for (int i : by_density) {
    vmax = std::max(vmax, items[i].value);
    if (items[i].size <= room) { room -= items[i].size; greedy += items[i].value; }
  }
  const double lb = std::max(greedy, vmax);
  const double k = eps * lb / static_cast<double>(n);
  // Any feasible set has value <= OPT <= 2 LB, hence scaled profit <= 2 LB / K = 2n/eps.
  const auto levels = static_cast<std::size_t>(std::floor(2.0 * lb / k)) + 1;
  constexpr std::int64_t kInf = std::numeric_limits<std::int64_t>::max();
  std::vector<std::int64_t> min_size(levels, kInf);
  min_size[0] = 0;
  BitTable take(n, levels);
  for (std::size_t r = 0; r < n; ++r) {
    const KnapsackItem& it = items[idx[r]];
    const auto q = static_cast<std::size_t>(std::floor(it.value / k));
    if (q == 0 || q >= levels) continue;  // q == 0: worth < K, dropping it costs < K (within the bound)
    for (std::size_t p = levels - 1; p >= q; --p) {
      const std::int64_t base = min_size[p - q];
      if (base != kInf && base + it.size <= capacity && base + it.size < min_size[p]) {
        min_size[p] = base + it.size;
        take.set(r, p);
      }
      if (p == q) break;
    }
  }
  std::size_t p = levels - 1;
  while (p > 0 && min_size[p] == kInf) --p;
  for (std::size_t r = n; r-- > 0 && p > 0;) {
    if (take.get(r, p)) {
      chosen.push_back(idx[r]);
      p -= static_cast<std::size_t>(std::floor(items[idx[r]].value / k));
    }
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace autocast::scheduler
