// The run's identity and its `runs` row (sim/run.h): run_id, run_extras, run_record, moved unchanged
// from sim/run.cc.
#include <cstdio>

#include "scenarios/sumo_files.h"
#include "sim/core/build_info.h"
#include "sim/core/rng.h"
#include "sim/run.h"

#ifndef AUTOCAST_VERSION
#define AUTOCAST_VERSION "0.0.0"
#endif

namespace autocast::sim {

std::string program_version() { return AUTOCAST_VERSION; }

std::string run_id(const scenarios::Scenario& sc) {
  const std::string key = sc.name + "\n" + sc.params.to_json();
  // Two independent 64-bit FNV-1a hashes (different salts) -> 128 bits, printed as hex.
  char hex[33];
  std::snprintf(hex, sizeof hex, "%016llx%016llx", static_cast<unsigned long long>(fnv1a64(key)),
                static_cast<unsigned long long>(fnv1a64("autocast-run\n" + key)));
  return hex;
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
  return rec;
}

}  // namespace autocast::sim
