// The cooperation modes a run can name (`--set mode=NAME`): one interface and one table, each name
// mapped to a factory. At every decision interval the hub (sim/cooperation.cc) calls the run's mode
// between the fleet's sensing and the planners, and asks it whether the ego fuses what it received;
// it never asks which mode it has. mode = none is no cooperation at all (no hub is built), not a mode.
//
// The schema cannot include sim, so this file hands the table's names and help to it
// (scenarios::register_mode_choice) while its statics initialise, before main: `autocast scenarios`
// and the `--set mode=` check list the registered modes by themselves. sim/CMakeLists.txt compiles
// this file into every binary that links autocast_sim, so the registration is never dropped.
// A new mode is a file with its class and factory, one line in modes.cc's table and its tests.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <span>
#include <string_view>

#include "results/outcome.h"
#include "scenarios/run_config.h"
#include "sim/actor_plan.h"
#include "sim/cooperation.h"
#include "sim/core/status.h"

namespace autocast::sim {

class CooperationMode {
 public:
  virtual ~CooperationMode() = default;
  // The ego's planner fuses its inbox (objects received) with its own tracks.
  virtual bool fuses() const = 0;
  // AutoCast's V2X planes run (control plane, RSUs or regions, data plane): the run's V2X figures count.
  virtual bool shares() const = 0;
  // What the mode does at decision interval `now`, after sensing and before the planners, on the
  // hub's stages (fleet, radio, RSUs, ...).
  virtual Status interval(Cooperation::Impl& hub, Time now) = 0;
  // The data-plane MAC the mode transmits on when it is not radio.mac (mode cpm's cpm.mac).
  virtual std::optional<std::string> data_plane_mac() const { return std::nullopt; }
  // The mode's own figures into the run's result (mode cpm's CPM counts).
  virtual void fill(results::RunResult& result) const { (void)result; }
};

using ModeFactory = std::unique_ptr<CooperationMode> (*)(const scenarios::RunConfig& config, const ScenarioPlan& plan);

struct ModeEntry {
  std::string_view name;  // what --set mode= accepts
  std::string_view doc;   // its part of the parameter's help
  ModeFactory make;
};

std::span<const ModeEntry> registered_modes();  // in registration order
// The entry of `name`; an Error listing the registered names when there is none.
Expected<const ModeEntry*> find_mode(std::string_view name);

// The built-in modes' factories (sim/modes.cc).
std::unique_ptr<CooperationMode> make_single_mode(const scenarios::RunConfig& config, const ScenarioPlan& plan);
std::unique_ptr<CooperationMode> make_autocast_mode(const scenarios::RunConfig& config, const ScenarioPlan& plan);
std::unique_ptr<CooperationMode> make_oracle_mode(const scenarios::RunConfig& config, const ScenarioPlan& plan);

}  // namespace autocast::sim
