#include "sim/cp_metrics.h"

#include <algorithm>

namespace autocast::sim {

CpMetrics::CpMetrics(CpMetricsConfig c) : c_(c), prr_(c.prr_bin_m, c.prr_max_m) {}

void CpMetrics::add_busy(int node, Time from, Time to) {
  if (to > from) busy_[node].emplace_back(from, to);
}

void CpMetrics::end_interval(const std::vector<int>& present_nodes, Time interval) {
  if (interval.ns <= 0) return;
  for (int node : present_nodes) {
    Time busy{};
    if (auto it = busy_.find(node); it != busy_.end()) {
      auto& spans = it->second;
      std::sort(spans.begin(), spans.end());
      // Union of the spans, clipped to the interval (a CSMA backlog may run past its end).
      Time cursor{};
      for (auto [from, to] : spans) {
        from = std::max(from, cursor);
        to = std::min(to, interval);
        if (to > from) {
          busy = busy + (to - from);
          cursor = to;
        }
      }
    }
    const double ratio = busy.seconds() / interval.seconds();
    cbr_sum_ += ratio;
    cbr_max_ = std::max(cbr_max_, ratio);
    ++cbr_samples_;
    vehicle_seconds_ += interval.seconds();
  }
  busy_.clear();
}

void CpMetrics::observe_pairs(const std::vector<std::pair<int, results::MovingBox>>& vehicles) {
  const double range2 = c_.pair_range_m * c_.pair_range_m;
  for (std::size_t a = 0; a < vehicles.size(); ++a)
    for (std::size_t b = a + 1; b < vehicles.size(); ++b) {
      const auto& [ia, ma] = vehicles[a];
      const auto& [ib, mb] = vehicles[b];
      if ((ma.box.center - mb.box.center).squaredNorm() > range2) continue;
      const std::pair<int, int> key{std::min(ia, ib), std::max(ia, ib)};
      if (conflicts_.contains(key) && contacts_.contains(key)) continue;
      const double ttc = results::time_to_collision(ma, mb, c_.ttc_conflict_s);
      if (ttc <= c_.ttc_conflict_s) conflicts_.insert(key);
      if (ttc <= 0.0) contacts_.insert(key);
    }
}

results::CollectivePerception CpMetrics::result() const {
  results::CollectivePerception r;
  r.objects_sent = sent_;
  r.vehicle_seconds = vehicle_seconds_;
  const radio::LatencySummary aoi = radio::summarize_latency(ages_ms_);
  r.aoi_samples = aoi.count;
  r.aoi_mean_ms = aoi.mean_ms;
  r.aoi_p95_ms = aoi.p95_ms;
  r.aoi_max_ms = aoi.max_ms;
  r.cbr_samples = cbr_samples_;
  r.cbr_mean = cbr_samples_ > 0 ? cbr_sum_ / static_cast<double>(cbr_samples_) : 0.0;
  r.cbr_max = cbr_max_;
  r.ttc_conflicts = static_cast<std::int64_t>(conflicts_.size());
  r.contacts = static_cast<std::int64_t>(contacts_.size());
  for (const auto& b : prr_.bins())
    if (b.intended > 0) r.prr.push_back({b.lo_m, b.hi_m, b.intended, b.received});
  return r;
}

}  // namespace autocast::sim
