// The cooperation hub: the stages of one decision interval wired together, for every cooperation
// mode (single, autocast, oracle, ...: sim/modes.h, which says what the interval shares). Every
// scenario actor and every background vehicle present senses (sim/sensing.h); ego and collider plan
// and drive (planner::Agent), SUMO drives the background; in autocast mode the control plane
// (sim/control_plane.h), the RSU (sim/rsu.h), the scheduler and the data plane (sim/data_plane.h)
// run every decision interval and the ego fuses what arrives (sim/planning.h). The run loop
// (sim/run.cc) puts each call on its event queue; this class owns the stages' state.
//
// Choices of ours, where the chapter is silent:
// - Only the ego fuses received objects (the collider "only uses its own sensors"); every actor
//   shares, and deliveries to every receiver are logged.
// - Planners do not use other vehicles' broadcast trajectories for conflict prediction unless
//   planner.use_trajectories is set, so by default a benefit comes from shared perception, not from
//   cooperative awareness; the trajectories feed relevance.
// - A received object is kept until a fresher copy arrives or it is older than fusion.inbox_lifetime_s.
// - Background vehicles broadcast a constant-velocity trajectory (we do not know SUMO's plan) and
//   are senders and receivers like the actors; they get a sensor and a radio node at the first
//   decision interval they are in the world and lose both when they leave.
// - Objects delivered in an interval reach the receiver at that interval's planning (the chapter's
//   delivery within T_d); a MAC's events run on a queue of the interval's own.
// - A user's SUMO configuration (--sumocfg) has no actors (but the --set ego, actor 0, once it
//   departed: add_ego): the equipped share of SUMO's vehicles
//   (penetration, equipped_types) are the background vehicles above. RSUs stand at every
//   traffic-light junction (the net's centre when there is none); a vehicle belongs to the nearest
//   RSU's domain, and each domain is scheduled on its own channel (no interference between domains:
//   an RSU's channel is its own). Vehicles outside every RSU domain run distributed AutoCast
//   (sim/clusters.h, §4.5): grid cells on two alternating channels, a leader per region scheduling
//   it; all regions on one channel transmit together on the one medium (they interfere), the other
//   channel's regions never reach them. rsu = none / a list changes where RSUs stand. In oracle
//   mode every equipped vehicle gets every object relevant to it.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "results/outcome.h"
#include "results/store.h"
#include "scenarios/scenario.h"
#include "sim/actor_plan.h"
#include "sim/clusters.h"
#include "sim/core/road_network.h"
#include "sim/core/status.h"
#include "sim/core/world.h"
#include "sim/fleet.h"

namespace autocast::sim {

struct ActorCommand {
  std::size_t actor = 0;  // index into ScenarioPlan::actors
  Pose2 pose;
  double speed_mps = 0.0;
};
// A plain-data look inside the cooperation loop at the latest decision interval, for pictures
// (autocast render). Map frame throughout.
struct ReceivedObjectView {
  OrientedBox2 box;         // fitted to the received points
  std::string sender;       // actor id of the sender
  double age_s = 0.0;       // now - the sender's capture time
  bool rejected = false;    // by the plausibility defence (defense.plausibility)
};

struct PlanningAgentView {
  std::string actor;                           // actor id ("ego", "collider")
  Role role = Role::kBackground;
  Eigen::Vector2d sensor{0, 0};                // LiDAR position
  std::vector<Eigen::Vector2d> visible_area;   // free-space polygon of its own LiDAR scan
  std::vector<Eigen::Vector2d> planned_path;   // planned trajectory, waypoint positions
  std::vector<OrientedBox2> own_tracks;        // what its own sensor tracks
  bool fuses_shared = false;                   // hands received objects to its planner
  std::vector<ReceivedObjectView> received;    // objects held from other vehicles (when it fuses)
};

struct CooperationFrame {
  Time time{-1};                               // the decision interval; negative before the first
  std::vector<PlanningAgentView> agents;
};

class Cooperation {
 public:
  static Expected<std::unique_ptr<Cooperation>> create(const scenarios::Scenario& sc, const RoadNetwork& net,
                                                       const ScenarioPlan& plan);
  ~Cooperation();

  // --sumocfg with --set ego: the reserved ego (actor 0, its slot from the start) has departed; from
  // now on its planner drives it along `route_lanes` (with the junction lanes) at up to
  // target_speed_mps, and it fuses received objects outside mode single, like a scenario's ego.
  Status add_ego(const RoadNetwork& net, const std::vector<std::string>& route_lanes, const VehicleState& now,
                 double target_speed_mps);
  // Which actors this drives (the rest stay on their scripted paths).
  bool drives(std::size_t actor) const;
  // Commands for the driven actors over the next traffic step of length dt.
  void commands(Time dt, std::vector<ActorCommand>& out);

  // The stages, in the order the run loop calls them at a decision interval:
  // vehicles join and leave the fleet; returns the slots that joined (their frames start now).
  Expected<std::vector<SensorSlot>> update_fleet(const WorldSnapshot& world);
  // Time of slot's first frame at or after t (its LiDAR's phase and period).
  Time next_frame(SensorSlot slot, Time t) const;
  Time frame_period() const;
  // Who holds the slot now (a frame event of an earlier holder is dropped), and its name.
  std::uint64_t tenure(SensorSlot slot) const;
  const std::string& vehicle_name(SensorSlot slot) const;
  // One LiDAR frame of slot, on the latest traffic snapshot; false when the vehicle is gone.
  Expected<bool> sense(SensorSlot slot, const WorldSnapshot& world);
  // The same for several slots at once, on the run's worker pool (threads): each slot's frame
  // touches only that vehicle's sensor, tracker and tracks, so the result is sense() slot by slot.
  // sensed[i] is sense(slots[i])'s value.
  Status sense_all(std::span<const SensorSlot> slots, const WorldSnapshot& world, std::vector<bool>& sensed);
  // Control plane, RSU, data plane, fusion and planning.
  Status decide(const WorldSnapshot& world);

  // Awareness, reaction time and V2X figures into the result; schedules and deliveries into rows.
  void fill(results::RunResult& result, std::vector<results::ScheduleRow>& schedules,
            std::vector<results::DeliveryRow>& deliveries) const;
  // What the planning vehicles saw, held and planned at the latest decision interval.
  CooperationFrame frame() const;
  // Where the fixed RSUs stand (none when the ego is cluster head), map frame.
  std::vector<Eigen::Vector2d> rsu_positions() const;
  // Distributed AutoCast's regions of the run, by id (--sumocfg runs in mode autocast).
  std::vector<RegionRecord> regions() const;
  // SUMO ids of the SUMO-driven vehicles that got a sensor slot during the run (the equipped ones), sorted.
  std::vector<std::string> equipped_vehicles() const;
  // Count the CPU of LiDAR scans from now on; the seconds so far, every vehicle's (bench/scale).
  void measure_lidar_cpu();
  double lidar_cpu_s() const;

  struct Impl;

 private:
  explicit Cooperation(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace autocast::sim
