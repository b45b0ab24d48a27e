#include "sim/modes.h"

#include <array>
#include <string>

#include "scenarios/params.h"
#include "sim/cooperation_impl.h"
#include "sim/cpm.h"
#include "sim/oracle.h"

namespace autocast::sim {
namespace {

// Own sensors only: nothing is shared, the planners see their own tracks.
class SingleMode final : public CooperationMode {
 public:
  bool fuses() const override { return false; }
  bool shares() const override { return false; }
  Status interval(Cooperation::Impl&, Time) override { return ok_status(); }
};

// AutoCast (chapter 4): every present vehicle broadcasts its trajectory and object map (misbehaving
// senders forge theirs, sim/misbehaviour.h), the RSUs (or regions) schedule, the data plane delivers.
class AutocastMode final : public CooperationMode {
 public:
  bool fuses() const override { return true; }
  bool shares() const override { return true; }
  Status interval(Cooperation::Impl& m, Time now) override {
    std::vector<Trajectory> broadcast(m.fleet.size());
    for (std::size_t j = 0; j < m.fleet.size(); ++j)
      if (m.fleet.vehicles()[j].present) broadcast[j] = m.broadcast_of(SensorSlot{static_cast<int>(j)}, now);
    const auto chance = [&m](SensorSlot from, SensorSlot to) { return m.control_chance(m.fleet.node_of(from), m.fleet.node_of(to)); };
    const std::vector<bool> in_reach = m.scheduler_reach();
    auto messages = control_plane(m.fleet, broadcast, now, m.control, chance, m.control_rng, m.pool.get(), in_reach);
    m.misbehaviour.misbehave(m.fleet, now, messages, in_reach, m.ego_sensor, m.has_collider() ? m.fleet[m.collider_sensor].id : VehicleId{},
                             m.control);
    return m.share_objects(now, messages);
  }
};

// The upper bound: every relevant object delivered at once, without loss (sim/oracle.h).
class OracleMode final : public CooperationMode {
 public:
  explicit OracleMode(const OracleConfig& c) : oracle_(c) {}
  bool fuses() const override { return true; }
  bool shares() const override { return false; }
  Status interval(Cooperation::Impl& m, Time now) override {
    oracle_.deliver(m.fleet, m.ego_sensor, now, [&m, now](SensorSlot s) { return m.broadcast_of(s, now); });
    return ok_status();
  }

 private:
  Oracle oracle_;
};

// The registration: one line per mode.
constexpr std::array kModes{
    ModeEntry{"single", "own sensors", make_single_mode},
    ModeEntry{"autocast", "shared objects", make_autocast_mode},
    ModeEntry{"oracle", "every relevant object delivered instantly", make_oracle_mode},
    ModeEntry{"cpm", "ETSI collective perception messages (TS 103 324) on cpm.mac", make_cpm_mode},
};

// Hands the names to the parameter schema before main (see sim/modes.h).
const bool kRegistered = [] {
  for (const ModeEntry& e : kModes) scenarios::register_mode_choice(std::string(e.name), std::string(e.doc));
  return true;
}();

}  // namespace

std::unique_ptr<CooperationMode> make_single_mode(const scenarios::RunConfig&, const ScenarioPlan&) { return std::make_unique<SingleMode>(); }

std::unique_ptr<CooperationMode> make_autocast_mode(const scenarios::RunConfig&, const ScenarioPlan&) {
  return std::make_unique<AutocastMode>();
}

std::unique_ptr<CooperationMode> make_oracle_mode(const scenarios::RunConfig& c, const ScenarioPlan& plan) {
  OracleConfig oc;
  oc.relevance.horizon_s = c.cooperation.relevance_horizon_s;  // as the control plane's (Cooperation::create)
  oc.relevance.time_slack_s = c.cooperation.relevance_slack_s;
  // A SUMO configuration (no actors, or a --set ego among SUMO's traffic): every equipped vehicle receives.
  oc.every_vehicle = plan.actors.empty() || !c.equip.ego.empty();
  return std::make_unique<OracleMode>(oc);
}

std::span<const ModeEntry> registered_modes() {
  (void)kRegistered;
  return kModes;
}

Expected<const ModeEntry*> find_mode(std::string_view name) {
  std::string names;
  for (const ModeEntry& e : kModes) {
    if (e.name == name) return &e;
    names += (names.empty() ? "" : ", ") + std::string(e.name);
  }
  return Error{"mode '" + std::string(name) + "': expected one of " + names};
}

}  // namespace autocast::sim
