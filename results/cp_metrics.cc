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

}  // namespace autocast::results
