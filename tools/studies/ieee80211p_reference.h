// 802.11p CSMA/CA against published simulation results: the highway study configured like Sepulcre,
// Gonzalez-Martin, Gozalvez, Molina-Masegosa, Coll-Perales, "Analytical Models of the Performance of
// IEEE 802.11p Vehicle to Vehicle Communications", IEEE TVT, Nov. 2021 (DOI 10.1109/TVT.2021.3124708),
// compared with their simulation's PDR at every 50 m from 25 to 375 m. The oracle is
// tools/studies/test/data/sepulcre2021_80211p_pdr.csv: the line data of simulations/PDR_*.fig in
// github.com/msepulcre/IEEE802.11p-model (see the file's header). Used by
// tools/studies/test/ieee80211p_reference_test.cc and `autocast validate`.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "sim/core/status.h"

namespace autocast::radio {

inline constexpr double kSepulcre2021TolPdr = 0.05;  // |ours - theirs| at each compared distance

struct Sepulcre2021Config {
  double density_veh_per_m;
  int rate_hz;
  int payload_bytes;
};

// The six configurations of the data file: two densities, two payloads at 10 Hz, and 190 B at 25 Hz
// (the paper's PDR-vs-distance figures at 6 Mb/s, 23 dBm).
const std::vector<Sepulcre2021Config>& sepulcre2021_configs();

// The data file in a source tree.
std::filesystem::path sepulcre2021_data_file(const std::filesystem::path& source_dir);

// distance (m) -> published PDR of one configuration; Error when the file cannot be read or holds
// no row of the configuration.
Expected<std::map<int, double>> sepulcre2021_published(const std::filesystem::path& data_file, const Sepulcre2021Config& c);

// The highway-study settings (`key=value`) of one configuration and seed, as their model80211p.m /
// get_PL_SH.m describe the set-up. Our choices: a 5 km ring of 6 lanes (no edge effect; vehicles
// placed uniformly at random), 30 m/s in both directions, 10 m distance bins centred on the published
// points, 2.5 s measured after 0.5 s.
std::vector<std::string> sepulcre2021_settings(const Sepulcre2021Config& c, int seed);

struct PdrPoint {
  int distance_m = 0;
  double ours = 0.0;
  double theirs = 0.0;
  bool operator==(const PdrPoint&) const = default;
};

// distance (m) -> published PDR of the rows of a CSV (`columns`: key fields, then distance_m, pdr) whose
// first key.size() fields equal `key`; Error naming the file when it cannot be read, a line does not
// parse, or no row matches (`which` describes the configuration). Shared by both comparisons.
Expected<std::map<int, double>> published_pdr(const std::filesystem::path& data_file, const std::string& columns,
                                              const std::vector<double>& key, const std::string& which);

// Ours against a published curve: the highway study run with settings(seed) then `extra` for seeds
// 1..seeds, the seeds' distance bins pooled, compared at 25, 75, ... <= max_distance_m. `what` names the
// comparison and `data_file` the published data in errors. Shared by the 802.11p and mode-4 comparisons.
Expected<std::vector<PdrPoint>> compare_pooled_pdr(const std::string& what, const std::filesystem::path& data_file,
                                                   const std::map<int, double>& theirs,
                                                   const std::function<std::vector<std::string>(int seed)>& settings,
                                                   int seeds, const std::vector<std::string>& extra, int max_distance_m);

// Ours (seeds 1..seeds pooled: vehicles in one direction keep their spacing, so one placement's
// geometry stays frozen, and its luck moves a curve by up to 0.03) against theirs at 25, 75, ..., 375 m.
// `extra` settings go after the configuration's (e.g. "csma_receiver_lock=false").
Expected<std::vector<PdrPoint>> compare_with_sepulcre2021(const std::filesystem::path& data_file,
                                                          const Sepulcre2021Config& c, int seeds,
                                                          const std::vector<std::string>& extra = {});

}  // namespace autocast::radio
