// The few things read from a user's SUMO files before SUMO loads them: which files a .sumocfg names
// (so a missing one is one clear line, not a SUMO stack of messages) and a network's <location>
// (its geo reference). Only flat attributes of known elements are read, so a small scanner does;
// SUMO itself still parses and validates everything.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sim/core/status.h"

namespace autocast::scenarios {

struct SumoConfigFiles {
  std::filesystem::path net;                       // net-file
  std::vector<std::filesystem::path> routes;       // route-files
  std::vector<std::filesystem::path> additionals;  // additional-files
};

// The files of a .sumocfg, resolved against its directory; Error naming the configuration, the
// option and the file when one is missing, or when it has no net-file.
Expected<SumoConfigFiles> read_sumocfg(const std::filesystem::path& sumocfg);

// A network's <location> element (SUMO's net.xml format).
struct NetLocation {
  double offset_x_m = 0.0, offset_y_m = 0.0;   // netOffset: map = projected + offset
  double conv[4] = {0, 0, 0, 0};               // convBoundary: xmin, ymin, xmax, ymax (map frame)
  double orig[4] = {0, 0, 0, 0};               // origBoundary: lon/lat (or projected) min, max
  std::string proj;                             // projParameter, "!" = none
};
Expected<NetLocation> read_net_location(const std::filesystem::path& net_file);

// A network's junctions (not the internal ':' ones), in file order: id, type and position (map frame).
struct NetJunction {
  std::string id;
  std::string type;  // "traffic_light", "priority", ...
  double x_m = 0.0, y_m = 0.0;
};
Expected<std::vector<NetJunction>> read_net_junctions(const std::filesystem::path& net_file);

}  // namespace autocast::scenarios
