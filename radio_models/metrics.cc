#include "radio_models/metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "sim/core/check.h"

namespace autocast::radio {

PrrCurve::PrrCurve(double bin_m, double max_m) : bin_m_(bin_m) {
  AC_CHECK(bin_m > 0.0 && max_m > 0.0);
  const int n = static_cast<int>(std::ceil(max_m / bin_m - 1e-9));
  for (int k = 0; k < n; ++k) bins_.push_back({k * bin_m, (k + 1) * bin_m, 0, 0});
}

void PrrCurve::add(double d, bool delivered) {
  if (d < 0.0) return;
  const auto k = static_cast<std::size_t>(d / bin_m_);
  if (k >= bins_.size()) return;
  ++bins_[k].intended;
  if (delivered) ++bins_[k].received;
}

LatencySummary summarize_latency(std::vector<double> v) {
  LatencySummary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.count = static_cast<std::int64_t>(v.size());
  s.mean_ms = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  const auto q = [&](double p) { return v[static_cast<std::size_t>(std::floor(p * static_cast<double>(v.size() - 1)))]; };
  s.p50_ms = q(0.5);
  s.p95_ms = q(0.95);
  s.max_ms = v.back();
  return s;
}

}  // namespace autocast::radio
