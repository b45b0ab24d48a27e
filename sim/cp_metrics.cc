#include "sim/cp_metrics.h"

#include <algorithm>
#include <cmath>

#include "sim/core/geometry.h"

namespace autocast::sim {

CpMetrics::CpMetrics(CpMetricsConfig c) : c_(c), prr_(c.prr_bin_m, c.prr_max_m) {}

void CpMetrics::add_busy(int node, Time from, Time to) {
  if (to > from) busy_[node].emplace_back(from, to);
}

void CpMetrics::end_interval(const std::vector<int>& present_nodes, Time interval, Time at,
                             results::EnvironmentAwareness::Totals awareness) {
  if (interval.ns <= 0) return;
  results::CpIntervalRow row;
  row.t_s = at.seconds();
  row.equipped = static_cast<int>(present_nodes.size());
  row.awareness_samples = awareness.samples - awareness_before_.samples;
  if (row.awareness_samples > 0) {
    row.awareness_own = (awareness.own - awareness_before_.own) / static_cast<double>(row.awareness_samples);
    row.awareness_combined = (awareness.combined - awareness_before_.combined) / static_cast<double>(row.awareness_samples);
  }
  awareness_before_ = awareness;
  row.objects_sent = sent_ - sent_before_;
  sent_before_ = sent_;
  row.objects_delivered = static_cast<std::int64_t>(ages_ms_.size() - ages_before_);
  ages_before_ = ages_ms_.size();
  double cbr_sum = 0.0;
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
    cbr_sum += ratio;
    cbr_sum_ += ratio;
    cbr_max_ = std::max(cbr_max_, ratio);
    ++cbr_samples_;
    vehicle_seconds_ += interval.seconds();
  }
  if (!present_nodes.empty()) row.cbr_mean = cbr_sum / static_cast<double>(present_nodes.size());
  series_.push_back(row);
  busy_.clear();
}

namespace {
// Headings at least min_deg apart (PET: a car in the cells another left, from another direction).
bool crossing(double a, double b, double min_deg) { return std::abs(wrap_angle(a - b)) >= min_deg * kPi / 180.0; }
std::pair<int, int> pair_key(int a, int b) { return {std::min(a, b), std::max(a, b)}; }
}  // namespace

void CpMetrics::observe_pairs(const std::vector<std::pair<int, results::MovingBox>>& vehicles, Time at) {
  const double t = at.seconds();
  // PET: a vehicle entering a cell that another crossing vehicle covered less than pet_conflict_s ago.
  for (const auto& [id, mb] : vehicles) {
    const OrientedBox2& box = mb.box;
    const double reach = std::hypot(box.length_m, box.width_m) / 2;
    const auto lo_x = static_cast<std::int64_t>(std::floor((box.center.x() - reach) / c_.pet_cell_m));
    const auto hi_x = static_cast<std::int64_t>(std::floor((box.center.x() + reach) / c_.pet_cell_m));
    const auto lo_y = static_cast<std::int64_t>(std::floor((box.center.y() - reach) / c_.pet_cell_m));
    const auto hi_y = static_cast<std::int64_t>(std::floor((box.center.y() + reach) / c_.pet_cell_m));
    for (std::int64_t cx = lo_x; cx <= hi_x; ++cx)
      for (std::int64_t cy = lo_y; cy <= hi_y; ++cy) {
        const Eigen::Vector2d centre((static_cast<double>(cx) + 0.5) * c_.pet_cell_m, (static_cast<double>(cy) + 0.5) * c_.pet_cell_m);
        if (!box.contains(centre)) continue;
        CellVisit& cell = cells_[(static_cast<std::uint64_t>(cx) << 32) ^ static_cast<std::uint32_t>(cy)];
        if (cell.vehicle >= 0 && cell.vehicle != id && t - cell.last_s <= c_.pet_conflict_s &&
            crossing(cell.heading_rad, box.heading_rad, c_.crossing_deg))
          conflicts_.insert(pair_key(cell.vehicle, id));
        cell = {id, t, box.heading_rad};
      }
  }
  const double range2 = c_.pair_range_m * c_.pair_range_m;
  for (std::size_t a = 0; a < vehicles.size(); ++a)
    for (std::size_t b = a + 1; b < vehicles.size(); ++b) {
      const auto& [ia, ma] = vehicles[a];
      const auto& [ib, mb] = vehicles[b];
      if ((ma.box.center - mb.box.center).squaredNorm() > range2) continue;
      const std::pair<int, int> key = pair_key(ia, ib);
      if (conflicts_.contains(key) && contacts_.contains(key)) continue;
      const double ttc = results::time_to_collision(ma, mb, c_.ttc_conflict_s);
      if (ttc <= c_.ttc_conflict_s) conflicts_.insert(key);
      if (ttc <= 0.0) contacts_.insert(key);
      if (headings_across(ma.box.heading_rad, mb.box.heading_rad, c_.crossing_deg) && boxes_nearer_than(ma.box, mb.box, c_.near_miss_m))
        conflicts_.insert(key);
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
  r.conflicts = static_cast<std::int64_t>(conflicts_.size());
  r.contacts = static_cast<std::int64_t>(contacts_.size());
  for (const auto& b : prr_.bins())
    if (b.intended > 0) r.prr.push_back({b.lo_m, b.hi_m, b.intended, b.received});
  r.series = series_;
  return r;
}

}  // namespace autocast::sim
