// Per-step safety metrics of one run. The run loop hands every traffic-step WorldSnapshot to
// Metrics::observe; Metrics detects contacts between oriented boxes, tracks the closest ego<->collider
// distance, detects deadlocks and samples a time series of the scenario actors. result() turns what
// it saw into a RunResult (outcome.h). The loop owns the Metrics value; nothing here touches SUMO.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "results/outcome.h"
#include "results/ssm.h"
#include "sim/core/time.h"
#include "sim/core/world.h"

namespace autocast::results {

struct MetricsParams {
  ClassifyParams classify;           // near-miss thresholds (distance in conflict, TTC, PET)
  double stopped_speed_mps = 0.1;    // below this a vehicle counts as stopped
  double deadlock_after_s = 5.0;     // ego and collider both stopped longer than this = deadlock
  double progress_m = 0.5;           // moving this far while "stopped" is progress and restarts the clock
  double block_ahead_m = 10.0;       // a vehicle stopped within this far ahead of the other blocks it
  // true: only a contact that involves the ego is a crash (the ego's planner is what is evaluated);
  // false: any contact between an actor and anything else is a crash. Contacts are recorded either way.
  bool crash_requires_ego = true;
  double series_period_s = 0.1;      // actor states are sampled at most this often (0 = every step)
  bool series_all_vehicles = false;  // sample every vehicle, not only the scenario actors (sumocfg runs)
  // The ego against every other vehicle, not only the colliders (--sumocfg with --set ego): the
  // closest distance is to the nearest one; the surrogate safety measures are kept per pair for each
  // vehicle within ego_ssm_range_m of it (centre to centre) and the worst over the pairs decides a
  // near miss, with PET and the in-conflict distance over crossing cells only (ego_crossing_deg).
  bool ego_vs_all = false;
  double ego_ssm_range_m = 60.0;     // TTC <= 1.5 s or PET <= 1.5 s at <= 20 m/s each: within 60 m
  double ego_crossing_deg = 30.0;    // SSAM: under 30 degrees a conflict is rear-end (judged by TTC)
  bool operator==(const MetricsParams&) const = default;
};

// One actor state of the per-step time series (table `series`).
struct SeriesRow {
  double t_s = 0.0;
  std::string actor;        // SUMO id
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.0;
  bool operator==(const SeriesRow&) const = default;
};

// The start of a contact between two vehicles (boxes overlap or touch). A pair that separates and
// touches again gives a second Contact.
struct Contact {
  double t_s = 0.0;
  std::string a;            // SUMO ids, a < b by VehicleId
  std::string b;
  Role role_a = Role::kBackground;
  Role role_b = Role::kBackground;
  bool operator==(const Contact&) const = default;
};

class Metrics {
 public:
  explicit Metrics(MetricsParams params = {});

  // Call once per traffic step with increasing times.
  void observe(const WorldSnapshot& world);

  // Queries, valid at any time (the loop may stop a run early on a crash or deadlock).
  bool crashed() const { return crash_time_.has_value(); }
  std::optional<double> crash_time_s() const { return crash_time_; }
  std::optional<double> first_contact_s() const { return first_contact_; }
  // Ego and a collider blocking each other stood still for the deadlock time (a deadlock unless the
  // ego later clears the conflict area).
  bool deadlocked() const { return deadlock_time_.has_value(); }
  std::optional<double> deadlock_time_s() const { return deadlock_time_; }  // when the 5 s elapsed
  double closest_distance_m() const { return closest_m_; }                  // +inf before both appear
  std::optional<double> closest_time_s() const { return closest_t_; }
  const std::vector<Contact>& contacts() const { return contacts_; }
  const std::vector<SeriesRow>& series() const { return series_; }
  int steps() const { return steps_; }

  SsmSummary ssm() const { return ssm_.summary(); }

  // Outcome, closest distance, crash time and the surrogate safety measures; the optional
  // later-stage fields stay empty. ego_cleared: the ego reached its goal past the conflict area.
  RunResult result(bool ego_cleared) const;

 private:
  void check_contacts(const WorldSnapshot& world, double t_s);
  void update_closest(const WorldSnapshot& world, double t_s);
  void update_deadlock(const WorldSnapshot& world, double t_s);
  void sample_series(const WorldSnapshot& world, double t_s);
  void update_ssm(const WorldSnapshot& world, double t_s);

  MetricsParams params_;
  int steps_ = 0;
  std::optional<Time> last_time_;
  std::optional<Time> last_sample_;
  std::set<std::pair<int, int>> touching_;   // vehicle-id pairs in contact at the previous step
  std::vector<Contact> contacts_;
  std::optional<double> first_contact_;
  std::optional<double> crash_time_;
  double closest_m_;
  std::optional<double> closest_t_;
  SsmTracker ssm_;
  // Deadlock clock: when ego and a blocking collider were last seen both stopped, and where.
  std::optional<double> stopped_since_;
  std::vector<std::pair<double, double>> stopped_anchor_;  // ego position, then the collider's
  std::optional<double> deadlock_time_;
  std::vector<SeriesRow> series_;
};

}  // namespace autocast::results
