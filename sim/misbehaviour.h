// Misbehaving senders (attack.*) and the ego's plausibility defence (defense.*), as one stage: who
// attacks (attack.sender names actors, attack.share draws background vehicles), what each attacker
// advertises and sends in place of its honest tracks (the forging itself is sim/attack.h), and the
// defence's verdicts at the ego, counted by whether the object was forged. The stage keeps its own
// state (MisbehaviourState); the hub asks it for the tracks a sender shares and for the last verdicts.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "perception/plausibility.h"
#include "perception/tracking.h"
#include "results/v2x_stats.h"
#include "scenarios/run_config.h"
#include "sim/actor_plan.h"
#include "sim/control_plane.h"
#include "sim/core/status.h"
#include "sim/fleet.h"
#include "sim/planning.h"

namespace autocast::sim {

struct MisbehaviourState {
  std::vector<SensorSlot> attacker_actors;                   // from attack.sender
  std::vector<bool> attacker;                                // by slot
  std::map<int, std::vector<Pose2>> phantoms;                // by attacker vehicle id: fixed once chosen
  std::map<int, std::vector<perception::Track>> advertised;  // by slot: what an attacker sends this interval
  std::set<std::pair<int, int>> forged;                      // (sender vehicle id, track id) ever forged
  std::set<std::pair<int, int>> rejected;                    // ... that the ego's defence rejected last
};

class Misbehaviour {
 public:
  explicit Misbehaviour(const scenarios::RunConfig& config);
  // attack.sender resolved on the plan's actors (an actor id, or role:NAME for every actor of a role;
  // never the ego). An unknown one is an error naming `file`, the value and the actors there are.
  Status set_senders(const ScenarioPlan& plan, const std::string& file);

  // A vehicle took slot s (a newcomer or a reused slot): whether it attacks, drawn per vehicle id
  // (seed, "attack", id) for background vehicles.
  void join(SensorSlot s, const Fleet& fleet);
  bool attacker(SensorSlot s) const;
  // Each attacker's object map and what it will send, in place of its honest ones: `ego` is whose
  // route phantoms follow and "away from" is reckoned from; `collider` (invalid: none) is the target of
  // withhold and shift.
  void misbehave(const Fleet& fleet, Time now, std::vector<ControlMessage>& messages, const std::vector<bool>& in_reach,
                 SensorSlot ego, VehicleId collider, const ControlPlaneConfig& control);
  // The tracks slot s sends this interval: an attacker's forged ones, else its own.
  const std::vector<perception::Track>& shared_tracks(const Fleet& fleet, SensorSlot s) const;

  // The plausibility check's configuration when defense.plausibility is on, else null.
  const perception::PlausibilityConfig* defense() const { return defense_ ? &*defense_ : nullptr; }
  // The defence's verdicts on the ego's input into `counts` (only with the defence on); they become the
  // ones rejected() answers for.
  void count_defense(const PlannerInput& in, std::optional<results::DefenseCounts>& counts);
  // Whether the ego's defence rejected sender's track `source` at the latest decision interval.
  bool rejected(VehicleId sender, TrackId source) const { return state_.rejected.contains({sender.value, source.value}); }
  const MisbehaviourState& state() const { return state_; }

 private:
  scenarios::AttackConfig attack_;
  std::uint64_t seed_ = 1;
  std::optional<perception::PlausibilityConfig> defense_;
  MisbehaviourState state_;
};

}  // namespace autocast::sim
