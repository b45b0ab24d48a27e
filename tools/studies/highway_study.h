// A highway beaconing study (TR 36.885 style): vehicles on a straight multi-lane highway closed into
// a ring (so there is no edge effect), each broadcasting `packet_bytes` at `rate_hz` through one MAC
// (LTE-V2X mode 4 SB-SPS, 802.11p CSMA/CA, or central TDMA round robin); the result is PRR vs
// distance, latency and channel busy ratio, plus the per-packet log. Every parameter is a key of
// `--set key=value` on `autocast channel-study`.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "radio_models/medium.h"
#include "radio_models/mac_kind.h"
#include "radio_models/metrics.h"
#include "radio_models/pathloss.h"
#include "sim/core/status.h"

namespace autocast::radio {

enum class PerChoice { kLogistic, kThreshold, kGoubet, kAuto };

struct HighwayStudyConfig {
  double length_m = 2000.0;             // ring length
  int lanes = 6;                        // 3 + 3 (36.885 freeway)
  double lane_width_m = 4.0;            // 36.885 freeway lane width
  double density_veh_per_km = 100.0;    // over all lanes: 0.1 veh/m
  double speed_mps = 0.0;               // 0 = static snapshot (shadowing then constant per link)
  double tx_power_dbm = 23.0;           // channel.md default
  int packet_bytes = 190;
  double rate_hz = 10.0;
  int mcs = 7;                          // LTE MCS (sps, tdma) or 802.11p MCS (csma)
  MacKind mac = MacKind::kSps;
  double duration_s = 3.0;              // simulated time
  double warmup_s = 1.0;                // not measured: fills the 1000 ms SPS sensing window
  std::uint64_t seed = 1;
  PathLossModel pathloss = PathLossModel::kTr37885Highway;
  bool probabilistic_state = true;      // TR 37.885 highway LOS probability; false = all LOS
  VehicleDensity los_density = VehicleDensity::kMedium;
  bool shadowing = true;
  bool rayleigh_fading = false;
  double freq_ghz = 5.9;
  double b1_environment_height_m = 1.0;
  bool b1_free_space_floor = false;     // UMH get_PL_SH.m floor
  double antenna_height_m = 1.5;
  double noise_figure_db = 9.0;
  double antenna_gain_dbi = 3.0;
  double bandwidth_mhz = 10.0;
  int subchannel_size_prb = 10;
  // PER model: logistic curves (default), step threshold, or, for 802.11p (csma), the FER table of
  // Goubet et al. that Sepulcre et al. 2021 use (PerModel::goubet_80211p). Key per_model; the older
  // key threshold_per=true is per_model=threshold. auto = what a scenario run decodes with under
  // radio.per_model = auto (the MAC registry's AutoPer: Goubet for csma, the logistic curve otherwise).
  PerChoice per_model = PerChoice::kLogistic;
  // csma: the preamble lock (CsmaParams::receiver_lock); false = the pre-lock model.
  bool csma_receiver_lock = true;
  // csma: decode over segments of constant interference (CsmaParams::per_over_segments); false = one
  // SINR with every overlapping frame at full power (the model before).
  bool csma_per_over_segments = true;
  double rx_sensitivity_dbm = -1000.0;  // off; -90.5 = UMH model's sensing threshold
  double keep_probability = 0.8;        // WiLabV2Xsim default probResKeep
  double rsrp_threshold_dbm = -110.0;
  double bin_m = 20.0;                  // TR 36.885 PRR bins
  double max_distance_m = 800.0;
  bool log_packets = true;
};

// Applies one "key=value". Error names the key or value and what was expected.
Status apply_setting(HighwayStudyConfig& c, std::string_view key_value);
std::vector<std::string> study_keys();
// Canonical (key, value) pairs of every parameter, for the stored JSON and the study id.
std::vector<std::pair<std::string, std::string>> study_parameters(const HighwayStudyConfig& c);

struct HighwayStudyResult {
  int vehicles = 0;
  std::int64_t packets = 0;  // transmissions generated after the warm-up
  std::vector<PrrBin> prr;
  LatencySummary latency{};
  double channel_busy_ratio = 0.0;
  int subchannels_per_packet = 0;  // SPS
  std::vector<RxOutcome> log;      // measured receptions within max_distance_m
};

Expected<HighwayStudyResult> run_highway_study(const HighwayStudyConfig& c);

}  // namespace autocast::radio
