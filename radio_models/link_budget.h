// Link budget and SINR (channel.md §2): thermal noise -174 dBm/Hz + noise figure over the occupied
// bandwidth, tx power and antenna gains, and interference summed in mW over every concurrent
// transmission on the same resource.
#pragma once

namespace autocast::radio {

struct LinkBudget {
  double tx_power_dbm = 23.0;     // channel.md defaults
  double tx_gain_dbi = 3.0;
  double rx_gain_dbi = 3.0;
  double noise_figure_db = 9.0;
  bool operator==(const LinkBudget&) const = default;
};

inline constexpr double kThermalNoiseDbmPerHz = -174.0;  // kT at 290 K

double dbm_to_mw(double dbm);
double mw_to_dbm(double mw);
// -174 + 10 log10(B) + NF; 10 MHz, NF 9 dB -> -95 dBm (channel.md §2).
double thermal_noise_dbm(double bandwidth_hz, double noise_figure_db);
// S / (N + I) in dB, interference given as a linear sum in mW.
double sinr_db(double signal_dbm, double interference_mw, double noise_dbm);

}  // namespace autocast::radio
