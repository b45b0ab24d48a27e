// The collective-perception figures as a stage: at each decision interval, what every present equipped
// vehicle knows of the vehicles around it (the environmental awareness ratio, results/env_awareness.h,
// by ground truth), and per scheduling domain what the data plane put on air and who decoded it
// (channel busy ratio, PRR by distance, age of information, conflicts between vehicle pairs:
// sim/cp_metrics.h). It reads the fleet and the medium and changes neither; it owns the running figures.
#pragma once

#include <vector>

#include "radio_models/medium.h"
#include "results/env_awareness.h"
#include "results/outcome.h"
#include "scenarios/run_config.h"
#include "sim/core/world.h"
#include "sim/cp_metrics.h"
#include "sim/data_plane.h"
#include "sim/fleet.h"
#include "sim/rsu.h"

namespace autocast::sim {

class CpFigures {
 public:
  explicit CpFigures(const scenarios::RunConfig& c);
  // The bookkeeping's thresholds from the run's outcome and radio configuration.
  static CpMetricsConfig metrics_config(const scenarios::RunConfig& c);

  // One domain's data-plane interval: `on_air` is what the MAC put on air (DataPlane::last_on_air);
  // `objects_sent` the objects its packets carry (AutoCast: one per packet; a CPM segment: several).
  void observe_channel(const Fleet& fleet, const radio::Medium& medium, const std::vector<radio::TxRecord>& on_air,
                       const DomainProblem& dp, long long objects_sent, const std::vector<Reception>& receptions);
  // A shared object reached its receiver `age_ms` after its sender captured it.
  void add_age(double age_ms) { cp_.add_age(age_ms); }
  // At the decision interval `world.time`, after planning: every present vehicle's awareness (its own
  // tracks, its inbox, the control messages it heard within `lifetime`), then the interval's samples.
  void observe_interval(const Fleet& fleet, const WorldSnapshot& world, Time lifetime);
  // The awareness ratio and, for the same runs, the collective-perception figures.
  void fill(results::RunResult& r) const;

 private:
  void observe_environment(const Fleet& fleet, const WorldSnapshot& world, Time lifetime);
  Time interval_;
  results::EnvironmentAwareness env_;
  CpMetrics cp_;
};

}  // namespace autocast::sim
