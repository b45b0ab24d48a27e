// The RSU (or the ego as cluster head) stage: it hears the object maps over the lossy channel
// (keeping the last one heard from a vehicle whose new map was lost), takes the vehicles within the
// scheduling domain (R/2 around it plus the guard band, speed limit x T_d) and builds the
// interval's scheduling problem (chapter 4, §4.2.2.1).
#pragma once

#include <map>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "scheduler/problem.h"
#include "sim/control_plane.h"

namespace autocast::sim {

struct RsuConfig {
  double domain_radius_m = 150.0;
  double guard_m = 1.79;  // speed limit x T_d
  // The other RSUs of the map: a vehicle strictly nearer one of them is in that RSU's domain, not
  // this one's, so domains never overlap (each schedules its own vehicles on its own channel).
  std::vector<Eigen::Vector2d> other_rsus;
};

// What the RSU last heard of each vehicle's object map.
struct RsuState {
  std::map<int, std::vector<ObjectMapEntry>> maps;  // by sender slot
  // A vehicle left: its map goes, and so do the rewards others' maps gave it.
  void forget(SensorSlot slot);
};

// Each present vehicle's map reaches the RSU with the chance `to_rsu(slot)` (one draw per message,
// in message order) or always when `own` is that vehicle (the cluster head is the RSU). Maps of
// vehicles no longer present are dropped.
void hear_object_maps(RsuState& rsu, const Fleet& fleet, const std::vector<ControlMessage>& messages,
                      std::optional<SensorSlot> own, const std::function<double(SensorSlot)>& to_rsu, RngStream& rng);

// By slot: the present vehicles within `reach_m` of one of `schedulers` (the union of the RSUs'
// domains: what any RSU's scheduling_problem below can take in).
std::vector<bool> within_reach(const Fleet& fleet, const std::vector<Eigen::Vector2d>& schedulers, double reach_m);

struct DomainProblem {
  std::vector<SensorSlot> domain;         // problem vehicle index -> slot
  scheduler::SchedulingProblem problem;   // objects of domain vehicles with >= 1 domain receiver
};

// The interval's problem: domain vehicles in slot order, their heard objects with rewards to domain
// receivers (sorted by receiver), p between domain vehicles, the given frames.
DomainProblem scheduling_problem(const RsuState& rsu, const Fleet& fleet, const Eigen::Vector2d& rsu_position,
                                 const RsuConfig& config, const LinkChance& chance, std::vector<scheduler::Frame> frames);
// The same for a domain given as its slots (ascending): a distributed AutoCast region's members
// (sim/clusters.h), whose leader schedules them.
DomainProblem scheduling_problem(const RsuState& rsu, const Fleet& fleet, std::vector<SensorSlot> domain, const LinkChance& chance,
                                 std::vector<scheduler::Frame> frames);

}  // namespace autocast::sim
