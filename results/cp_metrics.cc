#include "results/cp_metrics.h"

namespace autocast::results {

std::optional<double> CollectivePerception::prr_between(double lo_m, double hi_m) const {
  std::int64_t intended = 0, received = 0;
  for (const auto& b : prr)
    if (b.lo_m >= lo_m && b.hi_m <= hi_m) {
      intended += b.intended;
      received += b.received;
    }
  if (intended == 0) return std::nullopt;
  return static_cast<double>(received) / static_cast<double>(intended);
}

int CpmFigures::objects_quantile(double share) const {
  std::int64_t total = 0;
  for (std::int64_t n : objects_histogram) total += n;
  if (total == 0) return 0;
  std::int64_t seen = 0;
  for (std::size_t k = 0; k < objects_histogram.size(); ++k) {
    seen += objects_histogram[k];
    if (static_cast<double>(seen) >= share * static_cast<double>(total)) return static_cast<int>(k);
  }
  return static_cast<int>(objects_histogram.size()) - 1;
}

}  // namespace autocast::results
