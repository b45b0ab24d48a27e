// The state of the cooperation hub (private to sim/cooperation*.cc): sim/cooperation.cc runs the
// decision interval, sim/cooperation_sharing.cc the RSUs' domains, sim/cooperation_setup.cc builds it
// from the run's configuration and draws the render view. The hub holds what the decision interval
// hands from stage to stage (fleet, radio, RSUs, planners, the run's rows); every stage with a
// concern of its own owns its state in its own file: fault injection (sim/faults.h), misbehaving
// senders and the defence (sim/misbehaviour.h), distributed regions (sim/distributed.h), the
// collective-perception figures (sim/cp_figures.h), and the run's cooperation mode (sim/modes.h; the
// oracle mode owns the oracle stage, sim/oracle.h).
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <vector>

#include "perception/objects.h"
#include "perception/scene.h"
#include "perception/tracking.h"
#include "planner/agent.h"
#include "planner/arrival_sync.h"
#include "radio_models/link_budget.h"
#include "radio_models/medium.h"
#include "radio_models/per.h"
#include "scheduler/registry.h"
#include "results/awareness.h"
#include "results/v2x_stats.h"
#include "sim/control_plane.h"
#include "sim/cooperation.h"
#include "sim/core/rng.h"
#include "sim/cp_figures.h"
#include "sim/data_plane.h"
#include "sim/distributed.h"
#include "sim/domains.h"
#include "sim/faults.h"
#include "sim/misbehaviour.h"
#include "sim/modes.h"
#include "sim/parallel.h"
#include "sim/planning.h"
#include "sim/rsu.h"
#include "sim/sensing.h"

namespace autocast::sim {

struct AgentSlot {
  std::size_t actor = 0;
  SensorSlot sensor;  // its own sensor
  planner::Agent agent;
  std::optional<planner::ArrivalSyncState> sync;  // sync = "ego": its speed follows the ego's arrival
  Time enter{};          // it plans from then on (a source's stream car enters later: ActorPlan::enter)
  bool planned = false;  // it drives once it has a plan; until then the script places it
};

// Sensing's shared parts: the scene every LiDAR traces (committed once per traffic time), the
// drivable map, object extraction and tracking.
struct SensingStage {
  std::unique_ptr<perception::Scene> scene;
  Time scene_time{-1};
  std::unique_ptr<perception::DrivableMap> map;
  std::unique_ptr<perception::ObjectExtractor> extractor;
  perception::Tracker tracker;
  SteadyVelocity steady;
  Status update_scene(const WorldSnapshot& world);
  SensingContext context() const { return SensingContext{*scene, *extractor, tracker, steady}; }
};

// Where the schedulers stand: fixed RSUs (their states, one per RSU), or the ego as cluster head.
struct RsuStage {
  std::vector<Eigen::Vector2d> rsus;   // fixed RSUs (none when the ego is cluster head)
  bool rsu_is_ego = false;
  std::vector<RsuState> states;        // one per RSU (one for the cluster head)
  std::uint64_t intervals = 0;         // decision intervals the RSUs served
};

// What the run keeps of the V2X planes: the reward and delivery figures and the rows.
struct V2xLog {
  results::V2xStats stats;
  std::vector<results::ScheduleRow> schedule_rows;
  std::vector<results::DeliveryRow> delivery_rows;
};

struct Cooperation::Impl final : DomainScheduler {
  scenarios::RunConfig config;
  const ScenarioPlan* plan = nullptr;
  SensingStage sensing;
  Fleet fleet;
  std::vector<std::uint64_t> tenure;  // by slot: which holder (counts joins)
  std::set<std::string> equipped;     // every vehicle that joined (SUMO ids)
  std::uint64_t joins = 0;
  std::vector<AgentSlot> agents;
  std::optional<std::size_t> ego_agent;
  SensorSlot ego_sensor{0}, collider_sensor{0};
  ControlPlaneConfig control;
  planner::ArrivalSyncParams sync;  // for the agents with sync = "ego"
  // Radio.
  std::unique_ptr<radio::Medium> medium;
  std::unique_ptr<DataPlane> data_plane;
  radio::PerModel per;
  RsuStage rsu;
  const scheduler::SchedulerEntry* schedule_with = nullptr;  // config.cooperation.scheduler, looked up once
  RngStream control_rng{1};
  std::unique_ptr<WorkerPool> pool;  // the per-vehicle stages (config.execution.threads)
  // The stages that own their state.
  FaultInjection faults;
  Misbehaviour misbehaviour;
  std::unique_ptr<CooperationMode> mode;          // config.mode's (sim/modes.h)
  std::optional<DistributedRegions> distributed;  // --sumocfg runs whose mode shares
  CpFigures figures;
  // Outcome bookkeeping.
  results::Awareness awareness;
  V2xLog log;
  Time last_decision{-1};

  Impl(const scenarios::RunConfig& c, perception::LidarConfig lidar, Time period, radio::PerModel p)
      : config(c), fleet(std::move(lidar), c.run.seed, period, c.perception.phase == scenarios::LidarPhase::kRandom), per(p),
        pool(std::make_unique<WorkerPool>(c.execution.threads)), faults(c.fault, c.run.seed), misbehaviour(c), figures(c) {}

  bool has_collider() const;  // a --sumocfg ego has none: slot 0 is the ego itself
  // The link's chance without interference: what the RSU plans with and what decides control messages
  // (the chapter's schedule is interference-free; under CSMA/SPS the data plane's real SINR differs).
  double delivery_probability(RadioNode tx, RadioNode rx) const {
    const double signal = medium->rx_power_dbm(tx.value, rx.value, config.radio.tx_power_dbm);
    return 1.0 - per.per(radio::sinr_db(signal, 0.0, medium->noise_dbm(config.radio.bandwidth_hz)));
  }
  // A control message (trajectory, object map) gets through: the link's chance, less fault.control_loss.
  double control_chance(RadioNode tx, RadioNode rx) const { return faults.control_chance(delivery_probability(tx, rx)); }

  // DomainScheduler (sim/domains.h), for the RSUs' domains and distributed AutoCast's regions.
  double control_chance(SensorSlot from, RadioNode to) const override { return control_chance(fleet.node_of(from), to); }
  double chance(SensorSlot from, SensorSlot to) const override {
    return delivery_probability(fleet.node_of(from), fleet.node_of(to));
  }
  Expected<std::optional<PlannedDomain>> plan_domain(Time now, DomainProblem dp, RadioNode scheduler_node, std::optional<SensorSlot> own,
                                              std::uint64_t scheduler_seed, RngStream& rng) override;
  Expected<std::vector<std::vector<Reception>>> transmit_together(const std::vector<const PlannedDomain*>& domains) override;
  long long deliver(Time now, const PlannedDomain& p, const std::vector<Reception>& receptions, std::uint64_t interval) override;

  void update_antennas();
  Status share_objects(Time now, const std::vector<ControlMessage>& messages);
  Status schedule_domain(Time now, std::size_t r, std::uint64_t interval);
  // By slot, this interval: within some RSU's domain, so its object map can be scheduled (empty: all).
  std::vector<bool> scheduler_reach() const;
  RsuConfig rsu_config() const;  // the domain radius and guard band (no other RSUs yet)
  void plan_agents(Time now);
  void sync_to_ego(AgentSlot& a);
  Trajectory broadcast_of(SensorSlot s, Time now) const;
};

}  // namespace autocast::sim
