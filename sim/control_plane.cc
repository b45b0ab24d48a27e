#include "sim/control_plane.h"

#include "sim/parallel.h"

namespace autocast::sim {

Trajectory intended_trajectory(const FleetVehicle& v, const Trajectory* nominal, Time now, const ControlPlaneConfig& config) {
  if (nominal && !nominal->empty()) return *nominal;
  Trajectory t;
  const Pose2 p = v.state.pose;
  if (!v.background() || v.state.speed_mps <= 0.0) {
    t.waypoints = {{p, now, 0.0}, {p, now + Time::from_seconds(config.parked_trajectory_s), 0.0}};
    return t;
  }
  const double horizon_s = config.relevance.horizon_s;
  const Eigen::Vector2d ahead = p.position() + v.state.speed_mps * horizon_s * p.forward();
  t.waypoints = {{p, now, v.state.speed_mps},
                 {{ahead.x(), ahead.y(), p.heading_rad}, now + Time::from_seconds(horizon_s), v.state.speed_mps}};
  return t;
}

void exchange_trajectories(Fleet& fleet, const std::vector<Trajectory>& broadcast, const LinkChance& chance, RngStream& rng) {
  auto& vs = fleet.vehicles();
  for (std::size_t i = 0; i < vs.size(); ++i) {
    if (!vs[i].present) continue;
    for (std::size_t j = 0; j < vs.size(); ++j) {
      if (i == j || !vs[j].present) continue;
      if (rng.bernoulli(chance(SensorSlot{static_cast<int>(j)}, SensorSlot{static_cast<int>(i)}))) vs[i].heard[j] = broadcast[j];
    }
  }
}

std::vector<ObjectMapEntry> object_map(const Fleet& fleet, SensorSlot i, Time now, const ControlPlaneConfig& config) {
  return object_map(fleet, i, fleet[i].tracks, {}, now, config, SharedProbes{});
}

namespace {
bool reachable(const std::vector<bool>& in_reach, std::size_t slot) { return in_reach.empty() || in_reach[slot]; }
}  // namespace

SharedProbes shared_probes(const Fleet& fleet, const std::vector<Trajectory>& broadcast, Time now, const ControlPlaneConfig& config,
                           const std::vector<bool>& in_reach) {
  const auto& vs = fleet.vehicles();
  SharedProbes shared(vs.size());
  for (std::size_t j = 0; j < vs.size() && j < broadcast.size(); ++j) {
    if (!vs[j].present || broadcast[j].empty() || !reachable(in_reach, j)) continue;
    shared[j].emplace(broadcast[j], vs[j].state.length_m, vs[j].state.width_m, now, config.relevance);
    shared[j]->prepare();
  }
  return shared;
}

std::vector<ObjectMapEntry> object_map(const Fleet& fleet, SensorSlot i, std::span<const perception::Track> tracks,
                                       const std::vector<bool>& claim_needed, Time now, const ControlPlaneConfig& config,
                                       const SharedProbes& shared, const std::vector<bool>& in_reach) {
  const auto& vs = fleet.vehicles();
  if (!reachable(in_reach, static_cast<std::size_t>(i.value))) return {};
  const FleetVehicle& vi = fleet[i];
  const std::vector<perception::KnownBox> known =
      perception::known_boxes(tracks, vi.state, vi.sensor_pose.translation().head<2>());
  // Per receiver j, once for all of i's tracks: j's boxes along the trajectory i heard (relevance)
  // and where j's sensor is. y = (1 - v) r, so visibility (the costlier test) runs only where r holds.
  struct Receiver {
    std::size_t j;
    const perception::RelevanceProbe* shared;  // j's boxes for the trajectory i heard, made once for all senders
    std::optional<perception::RelevanceProbe> own;  // else i's own (i heard an older trajectory of j)
    perception::ViewerSensor viewer;
    perception::Relevance relevance(const perception::RelevanceProbe::Target& k) { return shared ? shared->relevance(k) : own->relevance(k); }
  };
  std::vector<Receiver> receivers;
  for (std::size_t j = 0; j < vs.size(); ++j) {
    if (static_cast<int>(j) == i.value || !vi.heard[j] || !reachable(in_reach, j)) continue;
    const Trajectory& tj = *vi.heard[j];
    // j's sensor height from its current state: a vehicle that joined has no frame of its own yet.
    const double sensor_z = vs[j].lidar.sensor_pose(vs[j].state).translation().z();
    Receiver rx{j, nullptr, std::nullopt, perception::ViewerSensor{tj.at(now).position(), sensor_z, config.lidar_range_m}};
    if (j < shared.size() && shared[j] && shared[j]->trajectory() == tj) rx.shared = &*shared[j];
    else rx.own.emplace(tj, vs[j].state.length_m, vs[j].state.width_m, now, config.relevance);
    receivers.push_back(std::move(rx));
  }
  std::vector<ObjectMapEntry> map;
  map.reserve(tracks.size());
  for (std::size_t k = 0; k < tracks.size(); ++k) {
    const perception::Track& tr = tracks[k];
    ObjectMapEntry e{tr.id.value, tr.payload_bytes, {}};
    const bool lie = k < claim_needed.size() && claim_needed[k];
    const perception::RelevanceProbe::Target target(tr, config.relevance);
    for (Receiver& rx : receivers) {
      if (tr.truth_vehicle == vs[rx.j].id) continue;  // j itself: it needs no picture of itself
      const bool r = lie || rx.relevance(target).can_collide;
      if (!r) continue;
      const bool v = !lie && perception::visible(known, k, rx.viewer, perception::VisibilityConfig::extended());
      if (!v) e.rewards.emplace_back(SensorSlot{static_cast<int>(rx.j)}, 1.0);
    }
    map.push_back(std::move(e));
  }
  return map;
}

std::vector<ControlMessage> control_plane(Fleet& fleet, const std::vector<Trajectory>& broadcast, Time now,
                                          const ControlPlaneConfig& config, const LinkChance& chance, RngStream& rng,
                                          WorkerPool* pool, const std::vector<bool>& in_reach) {
  exchange_trajectories(fleet, broadcast, chance, rng);
  std::vector<ControlMessage> out;
  for (std::size_t i = 0; i < fleet.size(); ++i) {
    const SensorSlot slot{static_cast<int>(i)};
    if (fleet[slot].present) out.push_back({slot, broadcast[i], {}});
  }
  const SharedProbes shared = shared_probes(fleet, broadcast, now, config, in_reach);
  const auto map_of = [&](std::size_t m) {
    const SensorSlot i = out[m].sender;
    out[m].objects = object_map(fleet, i, fleet[i].tracks, {}, now, config, shared, in_reach);
  };
  // A handful of object maps take microseconds each: cheaper inline than waking a worker.
  constexpr std::size_t kMinParallelMaps = 8;
  if (pool) pool->for_each(out.size(), map_of, kMinParallelMaps);
  else for (std::size_t m = 0; m < out.size(); ++m) map_of(m);
  return out;
}

}  // namespace autocast::sim
