// Modes single, autocast and oracle: every scenario actor and every background vehicle present
// senses (Embree LiDAR -> objects -> tracks); ego and collider plan and drive (planner::Agent),
// SUMO drives the background; in autocast mode the AutoCast control plane (trajectories and object
// maps with v(i,k),j and r(i,k),j, the RSU's scheduler) and data plane (scheduled object clouds over
// the chosen MAC, radio.mac = tdma | csma | sps, through the 3GPP channel, fused at the receiver) run
// every 100 ms decision interval. `sim` owns the order of these stages; each stage is its module's.
//
// Choices of ours, where the chapter is silent:
// - Only the ego fuses received objects (the collider "only uses its own sensors"); every actor
//   shares, and deliveries to every receiver are logged.
// - Planners do not use other vehicles' broadcast trajectories for conflict prediction, so a benefit
//   comes from shared perception, not from cooperative awareness; the trajectories feed relevance.
// - A received object is kept until a fresher copy arrives or it is older than 1.5 s.
// - Background vehicles broadcast a constant-velocity trajectory (we do not know SUMO's plan) and
//   are senders and receivers like the actors; they get a sensor and a radio node when they enter
//   and lose both when they leave.
// - Control messages and the schedule are decided per link without interference (as the chapter's
//   schedule assumes), whatever the data-plane MAC; only the object clouds contend under CSMA/SPS.
// - What a MAC does not deliver within the 100 ms interval is lost.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "results/outcome.h"
#include "results/store.h"
#include "scenarios/scenario.h"
#include "sim/actor_plan.h"
#include "sim/core/road_network.h"
#include "sim/core/status.h"
#include "sim/core/world.h"

namespace autocast::sim {

struct ActorCommand {
  std::size_t actor = 0;  // index into ScenarioPlan::actors
  Pose2 pose;
  double speed_mps = 0.0;
};

// Figures of the V2X planes over a run (autocast mode).
struct CooperationStats {
  double requested_reward = 0.0;   // every (object, interested receiver) the RSU knew of
  double scheduled_reward = 0.0;
  double delivered_reward = 0.0;
  long long intended = 0;          // (object, interested receiver) pairs scheduled
  long long delivered = 0;
  double latency_ms_sum = 0.0;     // scheduled latency of delivered objects
  long long fused = 0;             // shared tracks handed to the ego's planner
  double staleness_ms_sum = 0.0;
};

// A plain-data look inside the cooperation loop at the latest decision interval, for pictures
// (autocast render). Map frame throughout.
struct ReceivedObjectView {
  OrientedBox2 box;         // fitted to the received points
  std::string sender;       // actor id of the sender
  double age_s = 0.0;       // now - the sender's capture time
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

  // Which actors this drives (the rest stay on their scripted paths).
  bool drives(std::size_t actor) const;
  // Commands for the driven actors over the next traffic step of length dt.
  void commands(Time dt, std::vector<ActorCommand>& out);
  // After each traffic step: bookkeeping; on decision-interval boundaries: sense, share, plan.
  Status after_step(const WorldSnapshot& world);
  // Awareness, reaction time and V2X figures into the result; schedules and deliveries into rows.
  void fill(results::RunResult& result, std::vector<results::ScheduleRow>& schedules,
            std::vector<results::DeliveryRow>& deliveries) const;
  const CooperationStats& stats() const { return stats_; }
  // What the planning vehicles saw, held and planned at the latest decision interval.
  CooperationFrame frame() const;

  struct Impl;

 private:
  explicit Cooperation(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  CooperationStats stats_;
};

}  // namespace autocast::sim
