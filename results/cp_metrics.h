// The collective-perception figures of a run (issue 14 item 4), as V2X studies of collective
// perception report them (e.g. ETSI TR 103 562 and the Artery / ms-van3t CPM studies): how old
// shared objects are when they arrive, how many objects each vehicle puts on air, how busy the
// channel is, how packet reception falls with distance, and how often equipped vehicles came close
// to a collision. The environmental awareness ratio is results/env_awareness.h.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace autocast::results {

// Packets of the data plane that reached (or not) every other vehicle at a distance in [lo, hi):
// TR 36.885's PRR, every other equipped vehicle counts as an intended receiver.
struct PrrDistanceBin {
  double lo_m = 0.0;
  double hi_m = 0.0;
  std::int64_t intended = 0;
  std::int64_t received = 0;
  bool operator==(const PrrDistanceBin&) const = default;
};

// One decision interval of a run (table cp_series): the figures over time.
struct CpIntervalRow {
  double t_s = 0.0;
  int equipped = 0;                  // equipped vehicles present
  std::int64_t awareness_samples = 0;  // of them, those with someone within the awareness radius
  double awareness_own = 0.0;        // their mean shares (0 without a sample)
  double awareness_combined = 0.0;
  double cbr_mean = 0.0;             // over the equipped vehicles present
  std::int64_t objects_sent = 0;
  std::int64_t objects_delivered = 0;
  bool operator==(const CpIntervalRow&) const = default;
};

struct CollectivePerception {
  std::int64_t objects_sent = 0;     // objects put on air by vehicles (AutoCast: point clouds; CPM: object entries)
  double vehicle_seconds = 0.0;      // equipped vehicles present x time (the rate's denominator)
  // Age of information of shared objects at delivery: arrival - the sender's LiDAR capture time.
  std::int64_t aoi_samples = 0;
  double aoi_mean_ms = 0.0;
  double aoi_p95_ms = 0.0;
  double aoi_max_ms = 0.0;
  // Channel busy ratio: per equipped vehicle and decision interval, the share of the interval in
  // which some other vehicle's data-plane packet reached it at >= the CBR threshold (control
  // messages are not on the modelled channel); mean and max over those samples.
  std::int64_t cbr_samples = 0;
  double cbr_mean = 0.0;
  double cbr_max = 0.0;
  // Surrogate safety between equipped vehicles (any pair, not only ego-collider), as the outcome
  // classes define a near miss: pairs whose TTC <= outcome.ttc_s, or whose PET over a cell both crossed
  // <= outcome.pet_s (headings >= 30 degrees apart), or that came within outcome.near_miss_m on crossing
  // paths; and pairs that touched. Sampled every decision interval (sim/cp_metrics.h).
  std::int64_t conflicts = 0;
  std::int64_t contacts = 0;
  std::vector<PrrDistanceBin> prr;   // by distance; bins that had an intended receiver
  std::vector<CpIntervalRow> series; // every decision interval, in time order

  double objects_per_vehicle_s() const { return vehicle_seconds > 0 ? objects_sent / vehicle_seconds : 0.0; }
  // PRR over the bins within [lo, hi) (empty when no intended receiver there).
  std::optional<double> prr_between(double lo_m, double hi_m) const;
  bool operator==(const CollectivePerception&) const = default;
};

// The ETSI collective perception messages of a run (mode cpm, sim/cpm.h): how many CPMs the
// equipped vehicles generated, how many objects each carried and how many bytes went on air.
struct CpmFigures {
  std::int64_t messages = 0;         // CPMs generated (a segmented CPM counts once)
  std::int64_t segments = 0;         // packets on air (segments; one per unsegmented CPM)
  std::int64_t objects = 0;          // perceived objects over all CPMs
  std::int64_t bytes = 0;            // on air: every segment's UPER octets plus cpm.overhead_bytes
  std::int64_t with_sensor_info = 0; // CPMs that carried the sensor information container
  double vehicle_seconds = 0.0;      // equipped vehicles present x time
  std::vector<std::int64_t> objects_histogram;  // [k] = CPMs with k objects
  double messages_per_vehicle_s() const { return vehicle_seconds > 0 ? messages / vehicle_seconds : 0.0; }
  double bytes_per_vehicle_s() const { return vehicle_seconds > 0 ? bytes / vehicle_seconds : 0.0; }
  double objects_per_message() const { return messages > 0 ? static_cast<double>(objects) / static_cast<double>(messages) : 0.0; }
  // The k below which `share` of the CPMs' object counts lie (0 <= share <= 1), from the histogram.
  int objects_quantile(double share) const;
  bool operator==(const CpmFigures&) const = default;
};

}  // namespace autocast::results
