// The run's identity and its `runs` row (sim/run.h): run_id, run_extras, run_record.

#include "scenarios/sumo_files.h"
#include "sim/core/build_info.h"
#include "sim/core/digest.h"
#include "sim/run.h"

#ifndef AUTOCAST_VERSION
#define AUTOCAST_VERSION "0.0.0"
#endif

namespace autocast::sim {

std::string program_version() { return AUTOCAST_VERSION; }

std::string run_id(const scenarios::Scenario& sc) {
  // What was simulated: the scenario (a built-in by name; a user's .sumocfg by content alone, so the
  // same files in another folder are the same run), the resolved parameters and every input's digest.
  std::string key = (sc.sumocfg.empty() ? sc.name : std::string("sumocfg")) + "\n" + sc.params.to_json();
  for (const InputFile& f : sc.inputs) key += "\n" + f.role + " " + f.digest;
  return digest_hex(key);
}

results::RunExtras run_extras(const scenarios::Scenario& sc, const RunOutput& out) {
  results::RunExtras extras{out.equipped, out.rsus, std::nullopt};
  if (!sc.sumocfg.empty())
    if (auto loc = scenarios::read_net_location(sc.sumocfg_net))
      extras.geo = results::GeoReference{loc->proj, loc->offset_x_m, loc->offset_y_m};
  return extras;
}

results::RunRecord run_record(const scenarios::Scenario& sc) {
  results::RunRecord rec;
  rec.run_id = run_id(sc);
  rec.scenario = sc.name;
  rec.mode = sc.config.mode;
  rec.params_json = sc.params.to_json();
  rec.seed = sc.config.run.seed;
  rec.program_version = program_version();
  rec.build = build_source();
  rec.inputs = sc.inputs;
  return rec;
}

}  // namespace autocast::sim
