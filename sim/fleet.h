// The fleet stage: which vehicles are equipped (LiDAR + V2X radio) and the slots they hold. The
// scenario actors take the first slots for the whole run; a background vehicle takes a slot when it
// is first seen at a decision interval and frees it when it has left (the lowest free slot is reused
// first, so the same run gives the same slots). Only equipped background vehicles take a slot
// (EquipPolicy: market penetration and vehicle types; everyone by default). Radio nodes: actor
// slots 0..A-1, the R RSUs at A..A+R-1 (R = 1 unless set_rsu_count; 0 when no RSU stands, rsu=none), background slot s at s + R. Each vehicle's state here is owned by the run loop and read by the
// other stages; no stage reaches into another's.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "perception/fusion.h"
#include "perception/lidar.h"
#include "perception/tracking.h"
#include "sim/core/ids.h"
#include "sim/core/status.h"
#include "sim/core/trajectory.h"
#include "sim/core/world.h"

namespace autocast::sim {

struct SlotTag {};
struct NodeTag {};
using SensorSlot = StrongId<SlotTag>;  // index into Fleet::vehicles()
using RadioNode = StrongId<NodeTag>;   // index of a node in the radio medium

// Where and when each live track was first seen (track id), for the steady-velocity filter.
using FirstSeen = std::map<int, std::pair<Time, Eigen::Vector2d>>;

struct FleetVehicle {
  VehicleId id;
  std::string name;
  std::optional<std::size_t> actor;  // index into ScenarioPlan::actors; empty for background vehicles
  bool present = false;              // in the world at the latest decision interval
  perception::Lidar lidar;
  // Sensing (sim/sensing.h).
  perception::TrackerState tracker;
  FirstSeen first_seen;
  std::vector<perception::Track> tracks;
  perception::PointCloud cloud;
  Eigen::Isometry3d sensor_pose = Eigen::Isometry3d::Identity();  // at the latest frame
  Time captured{-1};                                              // time of the latest frame
  Time phase{};                                                   // frames at phase + n * period
  VehicleState state;                                             // at the latest decision interval
  bool lidar_dead = false;                                        // fault.lidar_failure: senses nothing
  // Control plane: the last trajectory heard from each other slot.
  std::vector<std::optional<Trajectory>> heard;
  // Data plane: received objects keyed by (sender slot, sender's track id).
  std::map<std::pair<int, int>, perception::SharedObject> inbox;
  // Thread CPU spent in its LiDAR scans (rays, tracing, returns), counted only when the fleet
  // measures it (benchmarks: the clock is a system call per frame); nothing else reads it.
  std::int64_t lidar_cpu_ns = 0;
  bool measure_lidar_cpu = false;

  bool background() const { return !actor.has_value(); }
};

// Which background vehicles get a LiDAR and a radio. The draw is per vehicle from (run seed,
// "equipped", its SUMO id), not from arrival order, so a vehicle is equipped or not whatever else
// is in the run.
struct EquipPolicy {
  double penetration = 1.0;            // share of vehicles equipped; 1 = all (no draw)
  std::vector<std::string> types;      // vType ids or SUMO vClasses that may be equipped; empty = any
  bool equips(std::uint64_t seed, const VehicleState& v) const;
};

// Slots that changed at an update, for the radio medium's per-node state.
struct FleetChanges {
  std::vector<SensorSlot> released;  // left: whoever kept what it sent forgets it
  std::vector<SensorSlot> reused;    // now a different vehicle: forget its links' state
  int nodes = 0;                   // the medium must have this many nodes
};

class Fleet {
 public:
  Fleet(perception::LidarConfig lidar, std::uint64_t seed, Time frame_period, bool random_phase);
  // Before the first update: which background vehicles are equipped, and how many RSU nodes there are.
  void set_equip_policy(EquipPolicy policy) { equip_policy_ = std::move(policy); }
  void set_rsu_count(int rsus);

  // A scenario actor, before any background vehicle. Its vehicle id is its index.
  Status add_actor(std::size_t actor, const std::string& name);
  // Background vehicles that entered get a slot, those that left lose theirs (and everybody forgets
  // what they sent and heard), in vehicle-id order; then every present vehicle's state is `world`'s.
  Expected<FleetChanges> update(const WorldSnapshot& world);

  std::size_t size() const { return vehicles_.size(); }
  std::size_t actor_slots() const { return actor_slots_; }
  FleetVehicle& operator[](SensorSlot s) { return vehicles_.at(static_cast<std::size_t>(s.value)); }
  const FleetVehicle& operator[](SensorSlot s) const { return vehicles_.at(static_cast<std::size_t>(s.value)); }
  std::vector<FleetVehicle>& vehicles() { return vehicles_; }
  const std::vector<FleetVehicle>& vehicles() const { return vehicles_; }
  std::optional<SensorSlot> slot_of_actor(std::size_t actor) const;

  RadioNode rsu_node(int rsu = 0) const { return RadioNode{static_cast<int>(actor_slots_) + rsu}; }
  int rsu_count() const { return rsus_; }
  RadioNode node_of(SensorSlot s) const;
  std::optional<SensorSlot> slot_of(RadioNode n) const;  // empty for an RSU
  int node_count() const { return static_cast<int>(vehicles_.size()) + rsus_; }
  // From now on count the CPU of every LiDAR scan (off by default); lidar_cpu_s() is the sum so far
  // over present and departed vehicles (benchmarks).
  void measure_lidar_cpu();
  double lidar_cpu_s() const;

 private:
  Expected<FleetVehicle> equip(VehicleId id, const std::string& name, std::optional<std::size_t> actor) const;
  void release(std::size_t slot);

  perception::LidarConfig lidar_;
  std::uint64_t seed_;
  Time frame_period_;
  bool random_phase_;
  std::vector<FleetVehicle> vehicles_;
  std::size_t actor_slots_ = 0;
  std::map<int, std::size_t> background_slot_;  // vehicle id -> slot
  std::vector<std::size_t> free_slots_;         // ascending
  EquipPolicy equip_policy_;
  std::set<int> unequipped_;                    // vehicle ids drawn out (not redrawn each update)
  int rsus_ = 1;
  std::int64_t departed_lidar_cpu_ns_ = 0;
  bool measure_lidar_cpu_ = false;
};

}  // namespace autocast::sim
