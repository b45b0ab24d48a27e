#include "tools/studies/umh_mode4_reference.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "tools/studies/highway_study.h"

namespace autocast::radio {

const std::vector<Umh2019Config> umh2019_configs() {
  std::vector<Umh2019Config> out;
  for (double beta : {0.1, 0.2, 0.3})
    for (const Umh2019Config c : {Umh2019Config{beta, 10, 20, 4}, Umh2019Config{beta, 10, 20, 2},
                                  Umh2019Config{beta, 10, 23, 4}, Umh2019Config{beta, 20, 20, 4}})
      out.push_back(c);
  return out;
}

std::filesystem::path umh2019_data_file(const std::filesystem::path& source_dir) {
  return source_dir / "tools/studies/test/data/umh2019_mode4_pdr.csv";
}

Expected<std::map<int, double>> umh2019_published(const std::filesystem::path& data_file, const Umh2019Config& c) {
  return published_pdr(data_file, "beta,rate_hz,tx_power_dbm,subchannels,payload_bytes,distance_m,pdr",
                       {c.density_veh_per_m, static_cast<double>(c.rate_hz), static_cast<double>(c.tx_power_dbm),
                        static_cast<double>(c.subchannels)},
                       "beta " + std::to_string(c.density_veh_per_m) + ", " + std::to_string(c.rate_hz) + " Hz, " +
                           std::to_string(c.tx_power_dbm) + " dBm, S " + std::to_string(c.subchannels));
}

std::vector<std::string> umh2019_settings(const Umh2019Config& c, int seed) {
  // MCS 9 (QPSK, the highest QPSK index) puts 190 B into one 12-PRB subchannel as their S = 4 does.
  return {"mac=sps", c.subchannels == 4 ? "mcs=9" : "mcs=7", "tx_power_dbm=" + std::to_string(c.tx_power_dbm), "rate_hz=" + std::to_string(c.rate_hz),
          "packet_bytes=190", "density_veh_per_km=" + std::to_string(c.density_veh_per_m * 1000.0), "length_m=5000",
          "lanes=6", "speed_mps=30", "duration_s=3", "warmup_s=1", "seed=" + std::to_string(seed),
          "pathloss=tr36885-b1", "link_state=los", "freq_ghz=5.91", "antenna_height_m=1.5", "b1_environment_height_m=0",
          "b1_free_space_floor=true", "shadowing=true", "antenna_gain_dbi=0", "noise_figure_db=9", "bandwidth_mhz=10",
          "subchannel_size_prb=" + std::to_string(c.subchannels == 4 ? 12 : 25), "rx_sensitivity_dbm=-90.5",
          "bin_m=10", "max_distance_m=500", "log_packets=false"};
}

Expected<std::vector<PdrPoint>> compare_with_umh2019(const std::filesystem::path& data_file, const Umh2019Config& c,
                                                     int seeds, const std::vector<std::string>& extra) {
  AC_ASSIGN_OR_RETURN(const auto theirs, umh2019_published(data_file, c));
  return compare_pooled_pdr("mode-4 reference", data_file, theirs, [&](int seed) { return umh2019_settings(c, seed); }, seeds,
                            extra, 475);
}

}  // namespace autocast::radio
