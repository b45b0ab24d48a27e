// Statistics over repetitions (seeds) of a configuration: interval estimates for class shares and
// means, Fisher's exact test for a rise in a rate, Holm's step-down correction, and the exact power
// of that test. Pure functions of counts; used by `report` and `regress`.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace autocast::results {

inline constexpr double kZ95 = 1.959963984540054;  // two-sided 95% normal quantile

struct Interval {
  double low = 0.0;
  double high = 0.0;
  bool operator==(const Interval&) const = default;
};

// Wilson score interval (without continuity correction) for k successes in n trials at normal
// quantile z; {0, 1} when n == 0. Keeps inside [0, 1] and is not degenerate at k = 0 or k = n,
// unlike the Wald interval, which matters for 5-repetition shares.
Interval wilson_interval(int k, int n, double z = kZ95);

// A share and its interval as the tables print them, in percent with `decimals` places:
// "53.6% [45.7, 61.3]".
std::string percent_with_interval(double share, const Interval& ci, int decimals = 1);

// Student-t 97.5% quantile for df degrees of freedom (df >= 1).
double t975(int df);
struct MeanInterval {
  int n = 0;
  double mean = 0.0;
  std::optional<Interval> ci95;  // t interval; empty when n < 2
  bool operator==(const MeanInterval&) const = default;
};
MeanInterval mean_interval(const std::vector<double>& values);

// One-sided Fisher exact test for "the candidate's rate is higher": baseline k_b of n_b, candidate k_c
// of n_c; P(X >= k_c) for X hypergeometric with the table's margins.
double fisher_greater(int k_b, int n_b, int k_c, int n_c);
// The smallest p-value fisher_greater can give with these margins (all k_b + k_c events in the
// candidate as far as they fit): a comparison whose minimum exceeds alpha can never be significant.
double fisher_greater_min(int k_b, int n_b, int k_c, int n_c);

// Holm's step-down procedure: adjusted p-values (min(1, max over the first i sorted of (m-j+1) p_j)),
// in the input order. A comparison is significant at alpha when its adjusted p-value <= alpha.
std::vector<double> holm_adjust(const std::vector<double>& p);

// Exact power of fisher_greater at level `level` for true rates p_b (baseline) and p_c (candidate)
// with n_b and n_c runs: the sum of the binomial probabilities of the tables it rejects.
double fisher_power(double p_b, double p_c, int n_b, int n_c, double level);
// The smallest candidate rate (on a 0.01 grid above p_b) whose rise fisher_greater detects with at
// least `power` at `level` with n runs per side; empty when even rate 1 is not detected.
std::optional<double> smallest_detected_rate(double p_b, int n, double level, double power = 0.8);

// The fewest runs at which the Wilson interval around an observed share `share` has a half-width
// ((high - low) / 2) of at most `half_width`, searched up to max_n; empty beyond.
std::optional<int> runs_for_half_width(double share, double half_width, int max_n = 1000000);

}  // namespace autocast::results
