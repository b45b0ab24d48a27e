#include "sim/misbehaviour.h"

#include <algorithm>

#include "sim/attack.h"
#include "sim/core/rng.h"

namespace autocast::sim {

Misbehaviour::Misbehaviour(const scenarios::RunConfig& config) : attack_(config.attack), seed_(config.run.seed) {
  if (config.defense.plausibility) {
    const auto& d = config.defense;
    defense_ = perception::PlausibilityConfig{d.support_m, d.witnesses, d.around_m, config.perception.range_m, d.free_rays,
                                              d.ground_clear_m};
  }
}

Status Misbehaviour::set_senders(const ScenarioPlan& plan, const std::string& file) {
  for (const std::string& id : attack_.senders) {  // attack.sender: actor ids, or role:NAME for every actor of a role
    std::string ids;
    bool found = false;
    for (std::size_t k = 0; k < plan.actors.size(); ++k) {
      const ActorPlan& a = plan.actors[k];
      if (a.role == Role::kEgo) continue;
      ids += (ids.empty() ? "" : ", ") + a.id;
      if (a.id != id && id != std::string("role:") + role_name(a.role)) continue;
      state_.attacker_actors.push_back(SensorSlot{static_cast<int>(k)});
      found = true;
    }
    if (!found)
      return Error{file + ": attack.sender = '" + id + "': no such actor (the ego cannot be one); actors: " + ids +
                   "; or role:occluder, role:collider"};
  }
  return ok_status();
}

void Misbehaviour::join(SensorSlot s, const Fleet& fleet) {
  MisbehaviourState& st = state_;
  st.attacker.resize(fleet.size(), false);
  const FleetVehicle& v = fleet[s];
  const auto& a = attack_;
  st.attacker[static_cast<std::size_t>(s.value)] =
      a.kind != scenarios::AttackKind::kNone &&
      (std::find(st.attacker_actors.begin(), st.attacker_actors.end(), s) != st.attacker_actors.end() ||
       (v.background() && a.share > 0 && RngStream(seed_, "attack", static_cast<std::uint64_t>(v.id.value)).bernoulli(a.share)));
}

bool Misbehaviour::attacker(SensorSlot s) const {
  const auto k = static_cast<std::size_t>(s.value);
  return k < state_.attacker.size() && state_.attacker[k];
}

void Misbehaviour::misbehave(const Fleet& fleet, Time now, std::vector<ControlMessage>& messages, const std::vector<bool>& in_reach,
                             SensorSlot ego, VehicleId collider, const ControlPlaneConfig& control) {
  MisbehaviourState& st = state_;
  st.advertised.clear();
  for (ControlMessage& msg : messages) {
    if (!attacker(msg.sender)) continue;
    const FleetVehicle& v = fleet[msg.sender];
    const std::optional<Trajectory>& heard = v.heard[static_cast<std::size_t>(ego.value)];
    if (attack_.kind == scenarios::AttackKind::kPhantom && heard && !st.phantoms.contains(v.id.value))
      if (auto p = phantom_poses(*heard, now, attack_); !p.empty()) st.phantoms[v.id.value] = std::move(p);  // a route heard
    const auto poses = st.phantoms.find(v.id.value);
    ForgedTracks f = forge_tracks(v.tracks, attack_, collider, heard ? heard->at(now).position() : fleet[ego].state.pose.position(),
                                  poses == st.phantoms.end() ? std::span<const Pose2>{} : std::span<const Pose2>(poses->second),
                                  v.state.z_m, now);
    msg.objects = object_map(fleet, msg.sender, f.tracks, f.forged, now, control, SharedProbes{}, in_reach);
    for (std::size_t k = 0; k < f.tracks.size(); ++k)
      if (f.forged[k]) st.forged.insert({v.id.value, f.tracks[k].id.value});
    st.advertised[msg.sender.value] = std::move(f.tracks);
  }
}

const std::vector<perception::Track>& Misbehaviour::shared_tracks(const Fleet& fleet, SensorSlot s) const {
  const auto it = state_.advertised.find(s.value);
  return it == state_.advertised.end() ? fleet[s].tracks : it->second;
}

void Misbehaviour::count_defense(const PlannerInput& in, std::optional<results::DefenseCounts>& counts) {
  if (!defense_) return;
  results::DefenseCounts& c = counts ? *counts : counts.emplace();
  state_.rejected.clear();
  for (const auto& k : in.checked) {
    if (k.verdict == perception::Verdict::kOwn) continue;
    const bool bad = state_.forged.contains({k.sender.value, k.source.value}), no = perception::rejected(k.verdict);
    if (no) state_.rejected.insert({k.sender.value, k.source.value});
    (bad ? c.malicious : c.honest) += 1;
    (bad ? c.malicious_rejected : c.honest_rejected) += no ? 1 : 0;
  }
}

}  // namespace autocast::sim
