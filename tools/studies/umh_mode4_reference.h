// LTE-V2X mode 4 (SB-SPS) against published simulation results: the highway study configured like
// Gonzalez-Martin, Sepulcre, Molina-Masegosa, Gozalvez, "Analytical Models of the Performance of C-V2X
// Mode 4 Vehicular Communications", IEEE TVT 68(2), 2019 (DOI 10.1109/TVT.2018.2888704), compared with
// the PDR of their Veins-based simulator. The oracle is tools/studies/test/data/umh2019_mode4_pdr.csv
// (the line data of fig/*_PDR.fig in github.com/msepulcre/C-V2X; see the file's header). Used by
// tools/studies/test/umh_mode4_reference_test.cc and `autocast validate`.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "sim/core/status.h"
#include "tools/studies/ieee80211p_reference.h"  // PdrPoint

namespace autocast::radio {

struct Umh2019Config {
  double density_veh_per_m;  // beta
  int rate_hz;               // lambda
  int tx_power_dbm;          // Pt
  int subchannels;           // S: 4 (190 B in 10 RBs, QPSK r~0.7) or 2 (12 RBs, QPSK r~0.5)
};

// The twelve configurations of the data file (beta 0.1 / 0.2 / 0.3 veh/m; 10 Hz 20 dBm S 4 and 2;
// 10 Hz 23 dBm S 4; 20 Hz 20 dBm S 4; 190 B).
const std::vector<Umh2019Config> umh2019_configs();

std::filesystem::path umh2019_data_file(const std::filesystem::path& source_dir);

// distance (m) -> published PDR of one configuration.
Expected<std::map<int, double>> umh2019_published(const std::filesystem::path& data_file, const Umh2019Config& c);

// The highway-study settings of one configuration and seed: their propagation (WINNER+ B1 LOS at
// 5.91 GHz, h' = 1.5 m, free-space floor, 3 dB shadowing, no antenna gain, noise figure 9 dB over
// 10 MHz), sensing threshold -90.5 dBm, 190 B. Our choices: S subchannels as 50 PRB / S (12 PRB at
// LTE MCS 9 for S = 4, 25 PRB at MCS 7 for S = 2) so that one packet takes one subchannel, our logistic
// PER curve, the study's SB-SPS defaults (keep probability 0.8), a 5 km ring of 6 lanes,
// 30 m/s both ways, 10 m bins centred on the published points, 2 s measured after the 1 s sensing window.
std::vector<std::string> umh2019_settings(const Umh2019Config& c, int seed);

// Ours (seeds 1..seeds pooled) against theirs at 25, 75, ..., 475 m.
Expected<std::vector<PdrPoint>> compare_with_umh2019(const std::filesystem::path& data_file, const Umh2019Config& c,
                                                     int seeds, const std::vector<std::string>& extra = {});

}  // namespace autocast::radio
