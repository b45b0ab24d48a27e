// One scenario run: builds the network, starts SUMO, places the actors from the scenario's timing,
// steps traffic, feeds the metrics, and returns everything the store keeps. `sim` is the only place
// that knows the order of stages.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "results/metrics.h"
#include "results/store.h"
#include "scenarios/scenario.h"
#include "sim/actor_plan.h"
#include "sim/clusters.h"
#include "sim/core/event_queue.h"
#include "sim/core/rng.h"
#include "sim/core/road_network.h"
#include "sim/core/status.h"

namespace autocast::sim {

struct RunOutput {
  results::RunRecord record;
  results::RunResult result;
  std::vector<results::SeriesRow> series;
  std::vector<results::ScheduleRow> schedules;
  std::vector<results::DeliveryRow> deliveries;
  std::vector<results::Contact> contacts;  // every contact between vehicles (who touched whom, when)
  int traffic_steps = 0;
  int max_vehicles = 0;   // most vehicles seen at once (sumocfg runs)
  int departed = 0;       // vehicles that entered (sumocfg runs)
  std::vector<std::string> equipped;              // SUMO-driven vehicles that got LiDAR + radio
  std::vector<results::RsuRow> rsus;              // fixed RSUs (modes single, autocast, oracle)
  std::vector<RegionRecord> regions;              // distributed AutoCast's regions (sumocfg runs, mode autocast)
};

// The run id: a digest of the scenario, its resolved parameters and the content of every file it reads
// (the resume key of a sweep).
std::string run_id(const scenarios::Scenario& sc);
std::string program_version();
// What the store keeps of a run beyond its rows: equipped vehicles, RSUs and, for --sumocfg runs, the
// network's geo reference (for `autocast export --geojson`).
results::RunExtras run_extras(const scenarios::Scenario& sc, const RunOutput& out);
// The `runs` row of a scenario before it has run: id, scenario, mode, parameters, seed, version, build.
results::RunRecord run_record(const scenarios::Scenario& sc);

// How far a run has got, for a supervising process that must say where a crash happened: the CLI runs
// each simulation in a child process (tools/supervise.h) with one of these in memory shared with it.
// Lock-free atomics only, so a process that dies mid-write leaves a readable value.
enum class RunPhase : int { kNotStarted = 0, kLoadingSumo, kSettingUp, kRunning };
struct RunProgress {
  std::atomic<int> phase{0};             // a RunPhase
  std::atomic<std::int64_t> sim_ns{0};   // the traffic time reached
  void set(RunPhase p) { phase.store(static_cast<int>(p), std::memory_order_relaxed); }
  RunPhase get() const { return static_cast<RunPhase>(phase.load(std::memory_order_relaxed)); }
};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<std::int64_t>::is_always_lock_free);

class SumoTraffic;
class Cooperation;
struct ActorCommand;
struct CooperationFrame;  // sim/cooperation.h

// A scenario run on one event queue: traffic steps, outcome sampling, fleet updates, each LiDAR's
// frames, the decision interval (control plane, RSU, data plane, fusion, planning) and the end-of-step
// check are events ordered by (time, priority, insertion). Tools and tests that need the world at some
// moment (the LiDAR view, the red-light occlusion test) step it themselves; run_scenario steps it to
// the end.
class ScenarioRun {
 public:
  // extra_sumo_args go to SUMO's command line (e.g. its SSM device, for cross-checks). *input_error
  // (when given) is set when the error is the inputs' (see run_scenario).
  // *progress (when given) follows the run's phase and traffic time.
  static Expected<std::unique_ptr<ScenarioRun>> start(const scenarios::Scenario& sc,
                                                      std::vector<std::string> extra_sumo_args = {},
                                                      bool* input_error = nullptr, RunProgress* progress = nullptr);
  ~ScenarioRun();

  // Runs the events up to and including the next traffic step's end-of-step check.
  Status step();
  bool finished() const { return finished_; }
  const WorldSnapshot& world() const;
  const RoadNetwork& network() const { return network_; }
  const ScenarioPlan& plan() const { return plan_; }
  const scenarios::Scenario& scenario() const { return sc_; }
  // Inside the cooperation loop at the latest decision interval (empty agents in mode none).
  CooperationFrame frame() const;
  // Every LiDAR frame so far: which vehicle, when the event ran, the traffic time it captured.
  struct SensorFrame {
    std::string vehicle;
    Time at;
    Time captured;
  };
  const std::vector<SensorFrame>& sensor_frames() const { return frames_; }
  // Count the CPU of every LiDAR scan from now on (a clock system call per frame; off by default),
  // and the seconds counted so far (0 without cooperation), for benchmarks.
  void measure_lidar_cpu();
  double lidar_cpu_s() const;
  // Closest ego<->collider approach so far (distance and when), as the metrics see it.
  const results::Metrics& metrics() const { return *metrics_; }
  // --sumocfg with --set ego: an error when the ego never departed (call after the last step).
  Status ego_status() const;
  // Outcome and everything the store keeps; call once, after the last step.
  RunOutput finish();

 private:
  // Same-time events run in this order.
  enum Priority : int { kTraffic = 0, kOutcome = 1, kFleet = 2, kSensorFrame = 3, kDecision = 4, kStepEnd = 9 };
  ScenarioRun() = default;
  void traffic_step();
  void end_of_step();
  void join_fleet();
  void sensor_frame(std::size_t slot, std::uint64_t tenure);
  void sense_pending();
  void fail(Status st);
  void take_over_ego();

  scenarios::Scenario sc_;
  std::unique_ptr<SumoTraffic> traffic_;
  RoadNetwork network_;
  ScenarioPlan plan_;
  std::unique_ptr<results::Metrics> metrics_;
  std::unique_ptr<Cooperation> coop_;  // modes single, autocast, oracle
  EventQueue queue_;
  Status status_ = ok_status();        // the first error an event met
  RunOutput out_;
  std::vector<SensorFrame> frames_;
  struct PendingFrame {
    std::size_t slot;
    std::uint64_t tenure;
  };
  std::vector<PendingFrame> pending_frames_;  // frames due now, sensed together by sense_pending()
  bool frames_flush_due_ = false;
  Time step_{};
  Time end_{};
  std::vector<bool> done_;
  std::vector<std::size_t> entered_;   // actors (a source's stream cars) that entered this step
  std::vector<ActorCommand> commands_;
  std::optional<Time> stop_at_;
  bool finished_ = false;
  bool step_done_ = false;
  bool first_decision_ = true;
  bool ego_cleared_ = false;           // the ego reached its goal past the conflict point
  std::optional<RngStream> background_rng_;
  double background_rate_per_s_ = 0.0;
  double next_background_s_ = 1e300;
  int background_count_ = 0;
  std::map<std::string, bool> background_alive_;  // background_count: name -> seen in the world yet
  double wall_start_s_ = 0.0;
  RunProgress* progress_ = nullptr;    // not owned; may be null
  std::set<std::string> departed_;     // sumocfg runs: every vehicle seen
  // --sumocfg with --set ego: actor 0 is that SUMO vehicle; SUMO drives it until the first decision
  // interval after it departs, the planner from then on.
  bool sumo_ego_ = false;
  bool ego_driving_ = false;
  bool ego_frames_ = false;            // its LiDAR frames are scheduled
  double ego_last_s_m_ = 0.0;          // where along its route it was last placed
  double ego_length_m_ = 0.0;
};

// The network and world at the first traffic step where `stop` holds (or at the end of the run).
struct SceneAt {
  RoadNetwork network;
  WorldSnapshot world;
  ScenarioPlan plan;
};
Expected<SceneAt> scene_when(const scenarios::Scenario& sc,
                             const std::function<bool(const WorldSnapshot&, const ScenarioPlan&)>& stop);
Expected<SceneAt> scene_at(const scenarios::Scenario& sc, double t_s);

// --set ego, checked before a run: only with --sumocfg and a mode that senses (single, autocast,
// oracle), and the id must be in the configuration's route (or additional) files as a vehicle or
// trip, or as FLOW.N of a flow, departing no later than timeout_s where the files say when (a fixed
// depart, or a flow's begin + N periods). Whether a vehicle of a random flow departs in time is only
// known at the end: run_scenario fails then.
Status check_sumocfg_ego(const scenarios::Scenario& sc);

// Runs one scenario to its end (timeout, or both ego and collider done). Errors (SUMO, network,
// placement) come back as Error; the caller records a failed run. *input_error (when given) tells
// whether the run failed on its inputs: SUMO could not load the configuration or one of its files (a
// .poly.xml that does not parse), a building polygon's height is not a number, or the --set ego vehicle
// never departed. The CLI treats those as bad input (exit 2), the rest as a failed run. *progress (when
// given) follows the run's phase and traffic time.
Expected<RunOutput> run_scenario(const scenarios::Scenario& sc, bool* input_error = nullptr, RunProgress* progress = nullptr);

}  // namespace autocast::sim
