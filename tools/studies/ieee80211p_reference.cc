#include "tools/studies/ieee80211p_reference.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "tools/studies/highway_study.h"

namespace autocast::radio {

const std::vector<Sepulcre2021Config>& sepulcre2021_configs() {
  static const std::vector<Sepulcre2021Config> configs = {{0.06, 10, 190}, {0.06, 10, 500}, {0.12, 10, 190},
                                                          {0.12, 10, 500}, {0.06, 25, 190}, {0.12, 25, 190}};
  return configs;
}

std::filesystem::path sepulcre2021_data_file(const std::filesystem::path& source_dir) {
  return source_dir / "tools/studies/test/data/sepulcre2021_80211p_pdr.csv";
}

Expected<std::map<int, double>> published_pdr(const std::filesystem::path& data_file, const std::string& columns,
                                              const std::vector<double>& key, const std::string& which) {
  std::ifstream in(data_file);
  if (!in.good()) return Error{data_file.string() + ": cannot read the published PDR data"};
  const std::size_t fields = static_cast<std::size_t>(std::count(columns.begin(), columns.end(), ',')) + 1;
  std::map<int, double> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::vector<std::string> f(fields);
    for (auto& x : f) std::getline(ss, x, ',');
    try {
      bool match = true;
      for (std::size_t k = 0; k < key.size(); ++k) match = match && std::abs(std::stod(f[k]) - key[k]) < 1e-9;
      if (match) out[std::stoi(f[fields - 2])] = std::stod(f[fields - 1]);
    } catch (const std::exception&) {
      return Error{data_file.string() + ": line '" + line + "': expected " + columns};
    }
  }
  if (out.empty()) return Error{data_file.string() + ": no rows for " + which};
  return out;
}

Expected<std::map<int, double>> sepulcre2021_published(const std::filesystem::path& data_file, const Sepulcre2021Config& c) {
  return published_pdr(data_file, "beta,rate_hz,payload_B,distance_m,pdr",
                       {c.density_veh_per_m, static_cast<double>(c.rate_hz), static_cast<double>(c.payload_bytes)},
                       std::to_string(c.density_veh_per_m) + " veh/m, " + std::to_string(c.rate_hz) + " Hz, " +
                           std::to_string(c.payload_bytes) + " B");
}

std::vector<std::string> sepulcre2021_settings(const Sepulcre2021Config& c, int seed) {
  return {"mac=csma", "mcs=2", "tx_power_dbm=23", "rate_hz=" + std::to_string(c.rate_hz),
          // 30 B of MAC/LLC headers on top of the payload, as their H = 30 B. per_model=auto: the
          // receiver a scenario run with radio.mac=csma decodes with (Goubet et al.'s table, as theirs).
          "packet_bytes=" + std::to_string(c.payload_bytes + 30),
          "density_veh_per_km=" + std::to_string(c.density_veh_per_m * 1000.0), "length_m=5000",
          "speed_mps=30", "duration_s=3", "warmup_s=0.5", "seed=" + std::to_string(seed), "pathloss=tr36885-b1",
          "link_state=los",
          "freq_ghz=5.89", "antenna_height_m=1.5", "b1_environment_height_m=0.5", "b1_free_space_floor=true",
          "shadowing=true", "antenna_gain_dbi=0", "noise_figure_db=9", "bandwidth_mhz=10",
          "rx_sensitivity_dbm=-85", "per_model=auto", "bin_m=10", "max_distance_m=400", "log_packets=false"};
}

Expected<std::vector<PdrPoint>> compare_pooled_pdr(const std::string& what, const std::filesystem::path& data_file,
                                                   const std::map<int, double>& theirs,
                                                   const std::function<std::vector<std::string>(int seed)>& settings,
                                                   int seeds, const std::vector<std::string>& extra, int max_distance_m) {
  std::vector<PrrBin> pooled;
  for (int seed = 1; seed <= seeds; ++seed) {
    HighwayStudyConfig hc;
    for (const auto& s : settings(seed)) AC_TRY(apply_setting(hc, s));
    for (const auto& s : extra) AC_TRY(apply_setting(hc, s));
    AC_ASSIGN_OR_RETURN(const HighwayStudyResult res, run_highway_study(hc));
    if (pooled.empty()) pooled.resize(res.prr.size());
    if (pooled.size() != res.prr.size()) return Error{what + ": the seeds gave different distance bins"};
    for (std::size_t i = 0; i < pooled.size(); ++i) {
      pooled[i].lo_m = res.prr[i].lo_m;
      pooled[i].hi_m = res.prr[i].hi_m;
      pooled[i].intended += res.prr[i].intended;
      pooled[i].received += res.prr[i].received;
    }
  }
  std::vector<PdrPoint> out;
  for (int d = 25; d <= max_distance_m; d += 50) {
    double ours = -1.0;
    for (const auto& b : pooled)
      if (b.lo_m <= d && d < b.hi_m) ours = b.prr();
    const auto it = theirs.find(d);
    if (it == theirs.end()) return Error{data_file.string() + ": no published PDR at " + std::to_string(d) + " m"};
    out.push_back({d, ours, it->second});
  }
  return out;
}

Expected<std::vector<PdrPoint>> compare_with_sepulcre2021(const std::filesystem::path& data_file,
                                                          const Sepulcre2021Config& c, int seeds,
                                                          const std::vector<std::string>& extra) {
  AC_ASSIGN_OR_RETURN(const auto theirs, sepulcre2021_published(data_file, c));
  return compare_pooled_pdr("802.11p reference", data_file, theirs, [&](int seed) { return sepulcre2021_settings(c, seed); },
                            seeds, extra, 375);
}

}  // namespace autocast::radio
