// Packet error rate as a function of SINR (channel.md §2). Two models:
//  - logistic in dB per (technology, MCS, scenario), fitted through the 90/50/10/1 % crossing points
//    of WiLabV2Xsim's PER tables listed in channel.md §2b (we carry only those crossing points, not
//    the GPL tables): PER(s) = 1 / (1 + exp(k (s - s50))) with one slope k below and one above s50,
//    k_low from the 90 % point, k_high by least squares in logit space over the 10 % and 1 % points;
//  - a step threshold: PER = 1 below gamma_min, 0 above (channel.md §2a).
#pragma once

#include <array>
#include <span>
#include <string>

#include "sim/core/status.h"

namespace autocast::radio {

enum class RadioTech { kLteV2x, kIeee80211p };
enum class PerScenario { kHighwayLos, kHighwayNlos, kUrbanLos };
const char* radio_tech_name(RadioTech t);
const char* per_scenario_name(PerScenario s);

// One row of channel.md §2b: SINR (dB) where PER crosses 0.9, 0.5, 0.1, 0.01.
struct PerReference {
  RadioTech tech = RadioTech::kLteV2x;
  int mcs = 0;
  int bytes = 0;
  PerScenario scenario = PerScenario::kHighwayLos;
  std::array<double, 4> sinr_db{};
  bool operator==(const PerReference&) const = default;
};
inline constexpr std::array<double, 4> kPerCrossings = {0.9, 0.5, 0.1, 0.01};
std::span<const PerReference> per_reference_table();

struct LogisticPer {
  double sinr50_db = 0.0;
  double slope_low_per_db = 1.0;   // k for s < s50
  double slope_high_per_db = 1.0;  // k for s >= s50
  double per(double sinr_db) const;
  double sinr_for_per(double per) const;  // inverse, per in (0,1)
  bool operator==(const LogisticPer&) const = default;
};
LogisticPer fit_logistic(const PerReference& ref);

enum class PerKind { kLogistic, kThreshold, kTable };

// A frame error rate table over Eb/N0 (dB), linear in FER between points, flat beyond the ends.
struct FerTable {
  static constexpr int kPoints = 8;
  std::array<double, kPoints> ebno_db{};
  std::array<double, kPoints> fer{};
  double ebno_offset_db = 0.0;  // Eb/N0 = SINR + this (10 log10(B / R_d))
  double per(double sinr_db) const;
};

class PerModel {
 public:
  // Logistic curve for (tech, mcs, scenario); falls back to the HighwayLOS curve of that MCS when the
  // scenario has none. Error lists the MCS that have a curve.
  static Expected<PerModel> logistic(RadioTech tech, int mcs, PerScenario scenario = PerScenario::kHighwayLos);
  // Step model: LTE gamma_min = 2^(eta/0.37) - 1 with eta = bits / (1 ms * n_prb * 180 kHz)
  // (WiLabV2Xsim findRBsBeaconSINRmin.m, implementation loss 0.37; our reading of eta as the spectral
  // efficiency over the data PRBs); 802.11p: u-blox thresholds of SINRmin11p.m per MCS.
  static Expected<PerModel> threshold_lte(int bytes, int n_data_prb);
  static Expected<PerModel> threshold_80211p(int mcs);
  static PerModel threshold_db(double gamma_min_db);
  // 802.11p FER vs Eb/N0 of Goubet et al., "Low-complexity scalable iterative algorithms for IEEE
  // 802.11p receivers", IEEE TVT 64(9) 2015, Fig. 14 (L = 1), as read off by Sepulcre et al.,
  // "Analytical models of the performance of IEEE 802.11p V2V communications", IEEE TVT 2021
  // (msepulcre/IEEE802.11p-model, get_FER.m): FER 1 up to 5 dB, 0.4 at 10, 1.5e-2 at 15, 4e-3 at 20,
  // 3e-3 at 25, 2e-3 at 30, 1e-3 at 35 dB and beyond; Eb/N0 = SINR + 10 log10(B / R_d) (their eq. 24).
  // The same curve for every packet size and MCS, as there. Error unless both rates are > 0.
  static Expected<PerModel> goubet_80211p(double data_rate_bps, double bandwidth_hz);

  double per(double sinr_db) const;
  PerKind kind() const { return kind_; }
  const LogisticPer& curve() const { return curve_; }
  double threshold_db() const { return threshold_db_; }

 private:
  PerKind kind_ = PerKind::kThreshold;
  LogisticPer curve_{};
  double threshold_db_ = 0.0;
  FerTable table_{};
};

}  // namespace autocast::radio
