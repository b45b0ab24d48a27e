// Bookkeeping of the collective-perception figures (results/cp_metrics.h) over a run: the data
// plane reports what went on air and who got it, the decision interval reports who was present.
// Plain values in, one summary out; no SUMO, no Embree, so it is tested on its own.
#pragma once

#include <map>
#include <set>
#include <unordered_map>
#include <utility>
#include <vector>

#include "radio_models/metrics.h"
#include "results/cp_metrics.h"
#include "results/env_awareness.h"
#include "results/ssm.h"
#include "sim/core/time.h"

namespace autocast::sim {

struct CpMetricsConfig {
  double prr_bin_m = 25.0;           // PRR vs distance bins (Sepulcre et al. plot 25 m steps)
  double prr_max_m = 1000.0;
  double cbr_threshold_dbm = -94.0;  // S-RSSI above which the channel counts busy (ETSI TS 103 574 CBR, as our SPS MAC)
  double ttc_conflict_s = 1.5;       // outcome.ttc_s: SSAM's threshold
  double pair_range_m = 60.0;        // pairs farther apart are not checked (TTC <= 1.5 s needs < 2 x 1.5 s x 20 m/s)
  double pet_conflict_s = 1.5;       // outcome.pet_s
  double near_miss_m = 2.0;          // outcome.near_miss_m
  // PET and the distance rule count only where the two headings differ by at least this much: a car
  // following another through the same cells at 1 s is no conflict (SSAM's crossing/rear-end split).
  double crossing_deg = 30.0;
  double pet_cell_m = 0.5;           // raster of the swept paths (coarser than results/ssm.h's 0.25 m:
                                     // one map-wide raster for every vehicle, bounded by road area)
};

class CpMetrics {
 public:
  explicit CpMetrics(CpMetricsConfig c = {});

  // One vehicle's decoding of one data-plane packet sent by another vehicle `distance_m` away.
  void add_reception(double distance_m, bool delivered) { prr_.add(distance_m, delivered); }
  // A shared object arrived `age_ms` after its sender's LiDAR captured it.
  void add_age(double age_ms) { ages_ms_.push_back(age_ms); }
  // A vehicle put an object on air.
  void add_sent(long long n = 1) { sent_ += n; }
  // Receiver `node` heard a packet at >= the CBR threshold during [from, to) of the current interval.
  void add_busy(int node, Time from, Time to);
  // End of a decision interval of length `interval`: one CBR sample per present equipped node (its
  // busy share, overlapping packets counted once), and their presence time.
  // `at` is the interval's time and `awareness` the environmental awareness's running totals after it.
  void end_interval(const std::vector<int>& present_nodes, Time interval, Time at = {},
                    results::EnvironmentAwareness::Totals awareness = {});
  // The equipped vehicles at a decision interval `at` (id, box moving at its velocity): a pair is a
  // conflict, as the outcome classes define a near miss, when its TTC <= ttc_conflict_s, or its PET
  // over a cell both crossed <= pet_conflict_s (headings crossing_deg apart), or its boxes came within
  // near_miss_m on crossing paths (headings crossing_deg apart and not opposite); a contact when the
  // boxes touched.
  void observe_pairs(const std::vector<std::pair<int, results::MovingBox>>& vehicles, Time at = {});

  results::CollectivePerception result() const;
  const CpMetricsConfig& config() const { return c_; }

 private:
  CpMetricsConfig c_;
  radio::PrrCurve prr_;
  std::vector<double> ages_ms_;
  long long sent_ = 0;
  double vehicle_seconds_ = 0.0;
  std::map<int, std::vector<std::pair<Time, Time>>> busy_;  // this interval, by node
  long long cbr_samples_ = 0;
  double cbr_sum_ = 0.0, cbr_max_ = 0.0;
  std::set<std::pair<int, int>> conflicts_, contacts_;     // vehicle id pairs (lower first)
  std::vector<results::CpIntervalRow> series_;
  struct CellVisit {
    int vehicle = -1;
    double last_s = 0.0;   // the latest interval it covered the cell
    double heading_rad = 0.0;
  };
  std::unordered_map<std::uint64_t, CellVisit> cells_;     // the latest vehicle over each raster cell
  long long sent_before_ = 0;                               // at the previous interval's end
  std::size_t ages_before_ = 0;
  results::EnvironmentAwareness::Totals awareness_before_;
};

}  // namespace autocast::sim
