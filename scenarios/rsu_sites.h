// `--set rsu=A;B;...` on a --sumocfg run, resolved against its network before anything runs: a
// junction id is that junction's position, x,y is taken as it is, geo:LAT,LON goes through the
// network's <location> (UTM + netOffset, results/geojson.h). Every site must lie inside the
// network's convBoundary. Errors name the key, the value and the item (the CLI exits 2).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "scenarios/run_config.h"
#include "sim/core/status.h"

namespace autocast::scenarios {

Expected<std::vector<RsuSite>> resolve_rsu_sites(const std::vector<RsuItem>& items, const std::string& value,
                                                 const std::filesystem::path& net_file, const std::string& where = "--set");

}  // namespace autocast::scenarios
