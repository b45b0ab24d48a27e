// A run's fingerprint (as OMNeT++'s fingerprint tests): a 128-bit hash over what happened, the
// actors' sampled trajectories and every delivery decision, so a change that moves behaviour
// without changing the outcome is visible in `regress`. Positions enter at 0.1 mm, headings at
// 1e-4 rad, speeds at 1 mm/s, times at 1 ms: the same binary on the same machine gives the same
// fingerprint; Embree picks its ray kernels by CPU, so another processor may differ in the last bits.
#pragma once

#include <string>
#include <vector>

#include "results/metrics.h"
#include "results/store.h"

namespace autocast::results {

std::string fingerprint(const std::vector<SeriesRow>& series, const std::vector<DeliveryRow>& deliveries);

}  // namespace autocast::results
