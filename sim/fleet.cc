#include "sim/fleet.h"

#include <algorithm>

#include "sim/core/rng.h"

namespace autocast::sim {

Fleet::Fleet(perception::LidarConfig lidar, std::uint64_t seed, Time frame_period, bool random_phase)
    : lidar_(std::move(lidar)), seed_(seed), frame_period_(frame_period), random_phase_(random_phase) {}

// A vehicle's LiDAR noise draws from (seed, "lidar", its vehicle id) and its frame phase from
// (seed, "lidar.phase", its vehicle id), whichever slot it takes.
Expected<FleetVehicle> Fleet::equip(VehicleId id, const std::string& name, std::optional<std::size_t> actor) const {
  AC_ASSIGN_OR_RETURN(perception::Lidar lidar, perception::Lidar::create(lidar_, seed_, id));
  FleetVehicle v{id, name, actor, false, std::move(lidar), {}, {}, {}, {}, Eigen::Isometry3d::Identity(), Time{-1}, Time{}, {}, false, {}, {}, 0, measure_lidar_cpu_};
  if (random_phase_) {
    RngStream phase(seed_, "lidar.phase", static_cast<std::uint64_t>(id.value));
    v.phase = Time::from_ns(phase.uniform_int(0, frame_period_.ns - 1));
  }
  return v;
}

Status Fleet::add_actor(std::size_t actor, const std::string& name) {
  AC_CHECK_MSG(background_slot_.empty(), "actors are added before any background vehicle");
  AC_ASSIGN_OR_RETURN(FleetVehicle v, equip(VehicleId{static_cast<int>(actor)}, name, actor));
  vehicles_.push_back(std::move(v));
  actor_slots_ = vehicles_.size();
  for (auto& other : vehicles_) other.heard.resize(vehicles_.size());
  return ok_status();
}

std::optional<SensorSlot> Fleet::slot_of_actor(std::size_t actor) const {
  for (std::size_t k = 0; k < actor_slots_; ++k)
    if (vehicles_[k].actor == actor) return SensorSlot{static_cast<int>(k)};
  return std::nullopt;
}

void Fleet::set_rsu_count(int rsus) {
  AC_CHECK_MSG(rsus >= 0 && background_slot_.empty(), "RSU count " + std::to_string(rsus) + " set before any background vehicle");
  rsus_ = rsus;
}

bool EquipPolicy::equips(std::uint64_t seed, const VehicleState& v) const {
  if (!types.empty() && std::find(types.begin(), types.end(), v.vtype) == types.end() &&
      (v.sumo_vclass.empty() || std::find(types.begin(), types.end(), v.sumo_vclass) == types.end()))
    return false;
  if (penetration >= 1.0) return true;
  return RngStream(seed, "equipped", fnv1a64(v.name)).bernoulli(penetration);
}

RadioNode Fleet::node_of(SensorSlot s) const {
  const auto k = static_cast<std::size_t>(s.value);
  return RadioNode{static_cast<int>(k < actor_slots_ ? k : k + static_cast<std::size_t>(rsus_))};
}

std::optional<SensorSlot> Fleet::slot_of(RadioNode n) const {
  const int first_rsu = rsu_node().value;
  if (n.value >= first_rsu && n.value < first_rsu + rsus_) return std::nullopt;
  return SensorSlot{n.value < first_rsu ? n.value : n.value - rsus_};
}

// A background vehicle left: its slot is free, and nobody keeps what it sent or heard.
void Fleet::release(std::size_t slot) {
  FleetVehicle& gone = vehicles_[slot];
  departed_lidar_cpu_ns_ += gone.lidar_cpu_ns;
  gone.lidar_cpu_ns = 0;
  background_slot_.erase(gone.id.value);
  gone.present = false;
  gone.tracks.clear();
  gone.tracker = {};
  // An empty cloud that keeps its buffers: the next vehicle in this slot fills them (a fresh frame's
  // worth of points would be first-touched again).
  perception::PointCloud empty;
  empty.points_world.swap(gone.cloud.points_world);
  empty.tags.swap(gone.cloud.tags);
  empty.points_world.clear();
  empty.tags.clear();
  gone.cloud = std::move(empty);
  gone.inbox.clear();
  for (auto& h : gone.heard) h.reset();
  for (auto& v : vehicles_) {
    v.heard[slot].reset();
    std::erase_if(v.inbox, [&](const auto& kv) { return kv.first.first == static_cast<int>(slot); });
  }
  free_slots_.insert(std::lower_bound(free_slots_.begin(), free_slots_.end(), slot), slot);
}

void Fleet::measure_lidar_cpu() {
  measure_lidar_cpu_ = true;
  for (auto& v : vehicles_) v.measure_lidar_cpu = true;
}

double Fleet::lidar_cpu_s() const {
  std::int64_t ns = departed_lidar_cpu_ns_;
  for (const auto& v : vehicles_) ns += v.lidar_cpu_ns;
  return 1e-9 * static_cast<double>(ns);
}

Expected<FleetChanges> Fleet::update(const WorldSnapshot& world) {
  FleetChanges changes;
  std::vector<std::size_t> gone;
  for (const auto& [id, slot] : background_slot_)
    if (!world.find(VehicleId{id})) gone.push_back(slot);
  for (std::size_t slot : gone) {
    release(slot);
    changes.released.push_back(SensorSlot{static_cast<int>(slot)});
  }
  for (const VehicleState& v : world.vehicles) {
    if (v.role != Role::kBackground || background_slot_.contains(v.id.value)) continue;
    if (static_cast<std::size_t>(v.id.value) < actor_slots_) continue;  // an actor
    if (unequipped_.contains(v.id.value)) continue;
    if (!equip_policy_.equips(seed_, v)) {
      unequipped_.insert(v.id.value);
      continue;
    }
    AC_ASSIGN_OR_RETURN(FleetVehicle fv, equip(v.id, v.name, std::nullopt));
    fv.state = v;
    std::size_t slot;
    if (!free_slots_.empty()) {
      slot = free_slots_.front();
      free_slots_.erase(free_slots_.begin());
      fv.heard.resize(vehicles_.size());
      fv.cloud = std::move(vehicles_[slot].cloud);  // empty since release, with its buffers
      fv.lidar.reuse_scratch(std::move(vehicles_[slot].lidar));
      vehicles_[slot] = std::move(fv);
      changes.reused.push_back(SensorSlot{static_cast<int>(slot)});
    } else {
      slot = vehicles_.size();
      vehicles_.push_back(std::move(fv));
      for (auto& other : vehicles_) other.heard.resize(vehicles_.size());
    }
    background_slot_[v.id.value] = slot;
  }
  for (FleetVehicle& fv : vehicles_) {
    const VehicleState* v = world.find(fv.id);
    fv.present = v != nullptr && (!fv.background() || background_slot_.contains(fv.id.value));
    if (fv.present) fv.state = *v;
  }
  changes.nodes = node_count();
  return changes;
}

}  // namespace autocast::sim
