// The state of the cooperation stages (private to sim/cooperation*.cc): sim/cooperation.cc runs the
// decision interval, sim/cooperation_setup.cc builds it from the run's configuration and draws the
// render view.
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
#include "radio_models/link_budget.h"
#include "radio_models/medium.h"
#include "radio_models/per.h"
#include "results/awareness.h"
#include "results/env_awareness.h"
#include "results/v2x_stats.h"
#include "sim/clusters.h"
#include "sim/control_plane.h"
#include "sim/cooperation.h"
#include "sim/core/rng.h"
#include "sim/cp_metrics.h"
#include "sim/data_plane.h"
#include "sim/parallel.h"
#include "sim/planning.h"
#include "sim/rsu.h"
#include "sim/sensing.h"

namespace autocast::sim {

struct AgentSlot {
  std::size_t actor = 0;
  SensorSlot sensor;  // its own sensor
  planner::Agent agent;
};

struct Cooperation::Impl {
  scenarios::RunConfig config;
  const ScenarioPlan* plan = nullptr;
  std::unique_ptr<perception::Scene> scene;
  Time scene_time{-1};
  std::unique_ptr<perception::DrivableMap> map;
  std::unique_ptr<perception::ObjectExtractor> extractor;
  perception::Tracker tracker;
  SteadyVelocity steady;
  Fleet fleet;
  std::vector<std::uint64_t> tenure;  // by slot: which holder (counts joins)
  std::set<std::string> equipped;     // every vehicle that joined (SUMO ids)
  std::uint64_t joins = 0;
  std::vector<AgentSlot> agents;
  std::optional<std::size_t> ego_agent;
  SensorSlot ego_sensor{0}, collider_sensor{0};
  ControlPlaneConfig control;
  // Radio.
  std::unique_ptr<radio::Medium> medium;
  std::unique_ptr<DataPlane> data_plane;
  radio::PerModel per;
  std::vector<Eigen::Vector2d> rsus;   // fixed RSUs (none when the ego is cluster head)
  bool rsu_is_ego = false;
  std::vector<RsuState> rsu_states;     // one per RSU (one for the cluster head)
  // By slot, this interval: within some RSU's domain, so its object map can be scheduled (empty: all).
  std::vector<bool> scheduler_reach() const;
  RsuConfig rsu_config() const;  // the domain radius and guard band (no other RSUs yet)
  RngStream control_rng{1};
  // Distributed AutoCast (sim/clusters.h): --sumocfg runs in mode autocast, for the vehicles outside
  // every RSU domain. Each region's leader is its scheduler; the two channels are shared by all regions.
  bool distributed = false;
  ClusterConfig cluster_config;
  ClusterState clusters;
  std::map<int, RsuState> region_states;  // by region id: what its leader heard
  std::vector<RegionRecord> region_log;    // every region of the run, by id
  RngStream cluster_rng{2};                // the leaders' hearing and schedule broadcasts
  std::uint64_t region_intervals = 0;
  std::unique_ptr<WorkerPool> pool;  // the per-vehicle stages (config.execution.threads)
  std::uint64_t intervals = 0;
  // Outcome bookkeeping.
  results::Awareness awareness;
  results::EnvironmentAwareness env_awareness;
  CpMetrics cp;  // collective-perception figures (sim/cp_metrics_stage.cc)
  results::V2xStats stats;
  std::vector<results::ScheduleRow> schedule_rows;
  std::vector<results::DeliveryRow> delivery_rows;
  Time last_decision{-1};
  // Misbehaving senders (sim/attack.h) and the plausibility defence.
  std::vector<SensorSlot> attacker_actors;                  // from attack.sender
  std::vector<bool> attacker;                               // by slot
  std::map<int, std::vector<Pose2>> phantoms;               // by attacker vehicle id: fixed once chosen
  std::map<int, std::vector<perception::Track>> advertised; // by slot: what an attacker sends this interval
  std::set<std::pair<int, int>> forged;                     // (sender vehicle id, track id) ever forged
  std::set<std::pair<int, int>> rejected;                   // ... that the ego's defence rejected last

  Impl(const scenarios::RunConfig& c, perception::LidarConfig lidar, Time period, radio::PerModel p)
      : config(c), fleet(std::move(lidar), c.run.seed, period, c.perception.phase == scenarios::LidarPhase::kRandom), per(p),
        pool(std::make_unique<WorkerPool>(c.execution.threads)),
        env_awareness(c.equip.awareness_radius_m), cp(cp_metrics_config(c)) {}
  static CpMetricsConfig cp_metrics_config(const scenarios::RunConfig& c);

  bool sharing() const { return config.mode == scenarios::Mode::kAutocast; }
  bool fuses() const { return config.mode == scenarios::Mode::kAutocast || config.mode == scenarios::Mode::kOracle; }
  // The link's chance without interference: what the RSU plans with and what decides control messages
  // (the chapter's schedule is interference-free; under CSMA/SPS the data plane's real SINR differs).
  double delivery_probability(RadioNode tx, RadioNode rx) const {
    const double signal = medium->rx_power_dbm(tx.value, rx.value, config.radio.tx_power_dbm);
    return 1.0 - per.per(radio::sinr_db(signal, 0.0, medium->noise_dbm(config.radio.bandwidth_hz)));
  }
  // A control message (trajectory, object map) gets through: the link's chance, less fault.control_loss.
  double control_chance(RadioNode tx, RadioNode rx) const {
    return delivery_probability(tx, rx) * (1.0 - config.fault.control_loss);
  }
  double chance(SensorSlot from, SensorSlot to) const { return delivery_probability(fleet.node_of(from), fleet.node_of(to)); }
  void update_antennas();
  void autocast_interval(Time now);
  Status share_objects(Time now, const std::vector<ControlMessage>& messages);
  Status schedule_domain(Time now, std::size_t r, std::uint64_t interval);
  // One domain's interval, split so co-channel regions can go on air together: the problem's
  // schedule, which members got it (drawn from rng; `own` always has it) and the packets; then the
  // receptions into the inboxes. Returns the deliveries to receivers the object was scheduled for.
  struct PlannedDomain {
    DomainProblem dp;
    std::vector<Packet> packets;
  };
  Expected<std::optional<PlannedDomain>> plan_domain(Time now, DomainProblem dp, RadioNode scheduler_node, std::optional<SensorSlot> own,
                                                     std::uint64_t scheduler_seed, RngStream& rng);
  long long deliver(Time now, const PlannedDomain& p, const std::vector<Reception>& receptions, std::uint64_t interval);
  Status distributed_interval(Time now, const std::vector<ControlMessage>& messages);
  void oracle(Time now);
  void oracle_to(SensorSlot receiver, Time now);
  void plan_agents(Time now);
  void observe_environment(const WorldSnapshot& world, Time now);  // sim/env_awareness_stage.cc
  // sim/cp_metrics_stage.cc: one domain's data-plane interval, then the decision interval's samples.
  void observe_channel(const DomainProblem& dp, const std::vector<Packet>& packets, const std::vector<Reception>& receptions);
  void observe_interval(const WorldSnapshot& world);
  void fail_lidar(SensorSlot s);
  Eigen::Isometry3d shared_pose(const FleetVehicle& s, std::uint64_t interval) const;
  Trajectory broadcast_of(SensorSlot s, Time now) const;
  void mark_attacker(SensorSlot s);
  void misbehave(Time now, std::vector<ControlMessage>& messages, const std::vector<bool>& in_reach);
  const std::vector<perception::Track>& shared_tracks(SensorSlot s) const;
  void count_defense(const PlannerInput& in);
};

}  // namespace autocast::sim
