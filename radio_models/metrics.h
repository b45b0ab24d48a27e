// Radio metrics: packet reception ratio vs distance with the TR 36.885 definition (per distance bin,
// received over intended receivers: every other vehicle in the bin counts, including those that were
// transmitting themselves), latency summary and channel busy ratio averaging.
#pragma once

#include <cstdint>
#include <vector>

namespace autocast::radio {

struct PrrBin {
  double lo_m = 0.0;
  double hi_m = 0.0;
  std::int64_t intended = 0;
  std::int64_t received = 0;
  double prr() const { return intended > 0 ? static_cast<double>(received) / static_cast<double>(intended) : 0.0; }
  bool operator==(const PrrBin&) const = default;
};

class PrrCurve {
 public:
  // Bins [k*bin_m, (k+1)*bin_m) up to max_m (TR 36.885 uses 20 m bins).
  PrrCurve(double bin_m, double max_m);
  void add(double distance_m, bool delivered);
  const std::vector<PrrBin>& bins() const { return bins_; }

 private:
  double bin_m_;
  std::vector<PrrBin> bins_;
};

struct LatencySummary {
  std::int64_t count = 0;
  double mean_ms = 0.0;
  double p50_ms = 0.0;
  double p95_ms = 0.0;
  double max_ms = 0.0;
  bool operator==(const LatencySummary&) const = default;
};
LatencySummary summarize_latency(std::vector<double> latencies_ms);

}  // namespace autocast::radio
