#include "results/env_awareness.h"

#include <cmath>

namespace autocast::results {

void EnvironmentAwareness::observe(const PlacedVehicle& observer, const std::vector<PlacedVehicle>& everyone,
                                   const std::set<int>& own, const std::set<int>& received) {
  long long near = 0, known_own = 0, known = 0;
  for (const PlacedVehicle& v : everyone) {
    if (v.id == observer.id || std::hypot(v.x_m - observer.x_m, v.y_m - observer.y_m) > radius_m_) continue;
    ++near;
    const bool by_own = own.contains(v.id);
    known_own += by_own ? 1 : 0;
    known += by_own || received.contains(v.id) ? 1 : 0;
  }
  if (near == 0) return;  // nobody to know: no sample (a lone vehicle is not "fully aware")
  own_sum_ += static_cast<double>(known_own) / static_cast<double>(near);
  combined_sum_ += static_cast<double>(known) / static_cast<double>(near);
  ++samples_;
}

std::optional<AwarenessRatio> EnvironmentAwareness::result() const {
  if (samples_ == 0) return std::nullopt;
  const double n = static_cast<double>(samples_);
  return AwarenessRatio{radius_m_, own_sum_ / n, combined_sum_ / n, samples_};
}

}  // namespace autocast::results
