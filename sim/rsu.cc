#include "sim/rsu.h"

#include <algorithm>

namespace autocast::sim {

void RsuState::forget(SensorSlot slot) {
  maps.erase(slot.value);
  for (auto& [owner, entries] : maps)
    for (auto& e : entries) std::erase_if(e.rewards, [&](const auto& r) { return r.first == slot; });
}

void hear_object_maps(RsuState& rsu, const Fleet& fleet, const std::vector<ControlMessage>& messages,
                      std::optional<SensorSlot> own, const std::function<double(SensorSlot)>& to_rsu, RngStream& rng) {
  for (std::size_t i = 0; i < fleet.size(); ++i)
    if (!fleet.vehicles()[i].present) rsu.maps.erase(static_cast<int>(i));
  for (const ControlMessage& m : messages)
    if (m.sender == own || rng.bernoulli(to_rsu(m.sender))) rsu.maps[m.sender.value] = m.objects;
}

std::vector<bool> within_reach(const Fleet& fleet, const std::vector<Eigen::Vector2d>& schedulers, double reach_m) {
  std::vector<bool> in(fleet.size(), false);
  for (std::size_t i = 0; i < fleet.size(); ++i) {
    const FleetVehicle& v = fleet.vehicles()[i];
    in[i] = v.present && std::any_of(schedulers.begin(), schedulers.end(),
                                     [&](const Eigen::Vector2d& s) { return (v.state.pose.position() - s).norm() <= reach_m; });
  }
  return in;
}

DomainProblem scheduling_problem(const RsuState& rsu, const Fleet& fleet, const Eigen::Vector2d& rsu_position,
                                 const RsuConfig& config, const LinkChance& chance, std::vector<scheduler::Frame> frames) {
  std::vector<SensorSlot> domain;
  for (std::size_t i = 0; i < fleet.size(); ++i) {
    const FleetVehicle& v = fleet.vehicles()[i];
    const double d = (v.state.pose.position() - rsu_position).norm();
    if (!v.present || d > config.domain_radius_m + config.guard_m) continue;
    if (std::any_of(config.other_rsus.begin(), config.other_rsus.end(),
                    [&](const Eigen::Vector2d& o) { return (v.state.pose.position() - o).norm() < d; }))
      continue;
    domain.push_back(SensorSlot{static_cast<int>(i)});
  }
  return scheduling_problem(rsu, fleet, std::move(domain), chance, std::move(frames));
}

DomainProblem scheduling_problem(const RsuState& rsu, const Fleet& fleet, std::vector<SensorSlot> domain, const LinkChance& chance,
                                 std::vector<scheduler::Frame> frames) {
  DomainProblem out;
  out.domain = std::move(domain);
  std::vector<int> index(fleet.size(), -1);  // slot -> problem vehicle index
  for (std::size_t d = 0; d < out.domain.size(); ++d) index[static_cast<std::size_t>(out.domain[d].value)] = static_cast<int>(d);
  scheduler::SchedulingProblem& problem = out.problem;
  for (SensorSlot s : out.domain) problem.vehicles.push_back(fleet[s].id);
  for (SensorSlot s : out.domain) {
    auto it = rsu.maps.find(s.value);
    if (it == rsu.maps.end()) continue;
    for (const ObjectMapEntry& e : it->second) {
      scheduler::SchedObject o;
      o.owner = index[static_cast<std::size_t>(s.value)];
      o.id = ObjectId{e.track};
      o.size_bytes = std::max<std::int64_t>(e.bytes, 1);
      for (const auto& [j, y] : e.rewards)
        if (index[static_cast<std::size_t>(j.value)] >= 0) o.interests.push_back({index[static_cast<std::size_t>(j.value)], y});
      std::sort(o.interests.begin(), o.interests.end(), [](const auto& a, const auto& b) { return a.receiver < b.receiver; });
      if (o.interests.empty()) continue;
      problem.objects.push_back(std::move(o));
    }
  }
  const std::size_t c = out.domain.size();
  problem.p.assign(c * c, 0.0);
  for (std::size_t a = 0; a < c; ++a)
    for (std::size_t b = 0; b < c; ++b) problem.p[a * c + b] = a == b ? 1.0 : chance(out.domain[a], out.domain[b]);
  problem.frames = std::move(frames);
  return out;
}

}  // namespace autocast::sim
