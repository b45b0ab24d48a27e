#include "results/stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace autocast::results {

Interval wilson_interval(int k, int n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double nn = n, p = static_cast<double>(k) / nn, z2 = z * z;
  const double centre = (p + z2 / (2 * nn)) / (1 + z2 / nn);
  const double half = z / (1 + z2 / nn) * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::string percent_with_interval(double share, const Interval& ci, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f%% [%.*f, %.*f]", decimals, 100.0 * share, decimals, 100.0 * ci.low, decimals,
                100.0 * ci.high);
  return buf;
}

double t975(int df) {
  // Exact to 3 decimals for df <= 30 (standard tables); beyond, the Cornish-Fisher expansion in 1/df,
  // which is within 1e-3 of the table at df = 30 and closer above.
  static const double kTable[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                  2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                  2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (df < 1) df = 1;
  if (df <= 30) return kTable[df - 1];
  const double z = kZ95, d = df;
  return z + (z * z * z + z) / (4 * d) + (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96 * d * d);
}

MeanInterval mean_interval(const std::vector<double>& v) {
  MeanInterval m;
  m.n = static_cast<int>(v.size());
  if (v.empty()) return m;
  m.mean = std::accumulate(v.begin(), v.end(), 0.0) / m.n;
  if (m.n < 2) return m;
  double ss = 0.0;
  for (double x : v) ss += (x - m.mean) * (x - m.mean);
  const double half = t975(m.n - 1) * std::sqrt(ss / (m.n - 1) / m.n);
  m.ci95 = Interval{m.mean - half, m.mean + half};
  return m;
}

namespace {

double log_choose(int n, int k) { return std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0); }

// P(X = x) for X hypergeometric: x events among n_c draws from N runs holding K events.
double hypergeom(int x, int N, int K, int n_c) {
  return std::exp(log_choose(K, x) + log_choose(N - K, n_c - x) - log_choose(N, n_c));
}

double binom(int k, int n, double p) {
  if (p <= 0.0) return k == 0 ? 1.0 : 0.0;
  if (p >= 1.0) return k == n ? 1.0 : 0.0;
  return std::exp(log_choose(n, k) + k * std::log(p) + (n - k) * std::log1p(-p));
}

}  // namespace

double fisher_greater(int k_b, int n_b, int k_c, int n_c) {
  const int N = n_b + n_c, K = k_b + k_c;
  const int hi = std::min(K, n_c);
  double p = 0.0;
  for (int x = k_c; x <= hi; ++x) p += hypergeom(x, N, K, n_c);
  return std::min(1.0, p);
}

double fisher_greater_min(int k_b, int n_b, int k_c, int n_c) {
  const int N = n_b + n_c, K = k_b + k_c;
  return std::min(1.0, hypergeom(std::min(K, n_c), N, K, n_c));
}

std::vector<double> holm_adjust(const std::vector<double>& p) {
  const std::size_t m = p.size();
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<double> adj(m);
  double running = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    running = std::max(running, std::min(1.0, static_cast<double>(m - i) * p[order[i]]));
    adj[order[i]] = running;
  }
  return adj;
}

double fisher_power(double p_b, double p_c, int n_b, int n_c, double level) {
  double power = 0.0;
  for (int kb = 0; kb <= n_b; ++kb) {
    const double wb = binom(kb, n_b, p_b);
    if (wb == 0.0) continue;
    for (int kc = 0; kc <= n_c; ++kc)
      if (fisher_greater(kb, n_b, kc, n_c) <= level) power += wb * binom(kc, n_c, p_c);
  }
  return power;
}

std::optional<double> smallest_detected_rate(double p_b, int n, double level, double power) {
  for (int step = static_cast<int>(std::ceil(p_b * 100.0 - 1e-9)) + 1; step <= 100; ++step) {
    const double p_c = step / 100.0;
    if (fisher_power(p_b, p_c, n, n, level) >= power) return p_c;
  }
  return std::nullopt;
}

std::optional<int> runs_for_half_width(double share, double half_width, int max_n) {
  const double z2 = kZ95 * kZ95;
  const auto half = [&](int n) {
    const double nn = n;
    return kZ95 / (1 + z2 / nn) * std::sqrt(share * (1 - share) / nn + z2 / (4 * nn * nn));
  };
  if (half(max_n) > half_width) return std::nullopt;
  int lo = 1, hi = max_n;  // the half-width falls with n: bisect for the first n that meets it
  while (lo < hi) {
    const int mid = lo + (hi - lo) / 2;
    if (half(mid) <= half_width) hi = mid;
    else lo = mid + 1;
  }
  return lo;
}

}  // namespace autocast::results
