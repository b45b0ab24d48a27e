// The AutoCast control plane (chapter 4, §4.2.1): every decision interval each equipped vehicle
// broadcasts its intended trajectory and its object map, {object, bytes, y = (1 - v(i,k),j) r(i,k),j
// per receiver j}. v(i,k),j is perception::visible with the run's extensions against the boxes i
// knows, from j's position on the trajectory i heard from j, at j's sensor height (ground-truth
// agreement: sim/test/visibility_agreement_test.cc); r(i,k),j is perception::relevance of k's track
// to j's heard trajectory. Control messages are decided per link without interference (as the
// chapter's schedule assumes), whatever the data-plane MAC.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "perception/spatial.h"
#include "sim/core/rng.h"
#include "sim/core/trajectory.h"
#include "sim/fleet.h"

namespace autocast::sim {

// One object of a vehicle's object map.
struct ObjectMapEntry {
  int track = 0;             // the owner's track id
  std::int64_t bytes = 0;    // its point-cloud payload
  std::vector<std::pair<SensorSlot, double>> rewards;  // (receiver, y > 0)
  bool operator==(const ObjectMapEntry&) const = default;
};

struct ControlMessage {
  SensorSlot sender;
  Trajectory trajectory;                 // intended, as broadcast
  std::vector<ObjectMapEntry> objects;   // every track of the sender, rewards only where y > 0
  bool operator==(const ControlMessage&) const = default;
};

struct ControlPlaneConfig {
  double lidar_range_m = 100.0;          // a receiver sees nothing farther
  perception::RelevanceConfig relevance;
  double parked_trajectory_s = 5.0;      // a parked vehicle's pose is held this long
};

// Chance that a message from one slot reaches another, without interference.
using LinkChance = std::function<double(SensorSlot from, SensorSlot to)>;

// What a vehicle broadcasts as its trajectory: a planning vehicle's nominal plan continued along its
// route to the relevance horizon (`nominal`: where it intends to go, not the stop it plans for a conflict, so what makes it stop stays relevant to it);
// a parked one its pose held; a SUMO-driven background vehicle constant velocity along its heading
// over the relevance horizon (SUMO's plan is unknown to us).
Trajectory intended_trajectory(const FleetVehicle& v, const Trajectory* nominal, Time now, const ControlPlaneConfig& config);

// Each present vehicle hears each other's broadcast with its link's chance (drawn from `rng` in
// receiver-major order) or keeps the last one it heard.
void exchange_trajectories(Fleet& fleet, const std::vector<Trajectory>& broadcast, const LinkChance& chance, RngStream& rng);

// Vehicle i's object map from its tracks and the trajectories it heard.
std::vector<ObjectMapEntry> object_map(const Fleet& fleet, SensorSlot i, Time now, const ControlPlaneConfig& config);
// Per slot j, a prepared probe of j's boxes along the trajectory j broadcast now (none where absent):
// every sender that heard that very trajectory uses it instead of making j's boxes again.
using SharedProbes = std::vector<std::optional<perception::RelevanceProbe>>;
// `in_reach` (by slot; empty: every slot) marks the vehicles some scheduler can use this interval (an
// RSU's domain, sim/rsu.h): a map is made only for them, with rewards only to them, and probes only
// of them. Nothing else reads a map.
SharedProbes shared_probes(const Fleet& fleet, const std::vector<Trajectory>& broadcast, Time now, const ControlPlaneConfig& config,
                           const std::vector<bool>& in_reach = {});
// The same for the tracks i advertises (its own, or a misbehaving sender's instead, sim/attack.h: where
// claim_needed[k], i claims that every receiver needs track k, hidden from it and relevant: y = 1),
// with the prepared probes where given (empty: each receiver's boxes made here) and `in_reach`.
std::vector<ObjectMapEntry> object_map(const Fleet& fleet, SensorSlot i, std::span<const perception::Track> tracks,
                                       const std::vector<bool>& claim_needed, Time now, const ControlPlaneConfig& config,
                                       const SharedProbes& shared, const std::vector<bool>& in_reach = {});

class WorkerPool;  // sim/parallel.h

// The whole stage: broadcasts (by slot; empty for absent slots), exchange, object maps (each vehicle's
// on `pool` when given: they read the fleet only; `in_reach` as above: a vehicle out of every
// scheduler's reach still broadcasts, with an empty map). One message per present vehicle, in slot order.
std::vector<ControlMessage> control_plane(Fleet& fleet, const std::vector<Trajectory>& broadcast, Time now,
                                          const ControlPlaneConfig& config, const LinkChance& chance, RngStream& rng,
                                          WorkerPool* pool = nullptr, const std::vector<bool>& in_reach = {});

}  // namespace autocast::sim
