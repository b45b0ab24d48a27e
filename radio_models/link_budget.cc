#include "radio_models/link_budget.h"

#include <cmath>

namespace autocast::radio {

// exp(x ln10 / 10) is the same number as 10^(x/10) and cheaper than pow in the per-link loops.
double dbm_to_mw(double dbm) { return std::exp(dbm * 0.23025850929940458); }
double mw_to_dbm(double mw) { return 10.0 * std::log10(mw); }
double thermal_noise_dbm(double bandwidth_hz, double nf_db) {
  return kThermalNoiseDbmPerHz + 10.0 * std::log10(bandwidth_hz) + nf_db;
}
double sinr_db(double signal_dbm, double interference_mw, double noise_dbm) {
  return signal_dbm - mw_to_dbm(interference_mw + dbm_to_mw(noise_dbm));
}

}  // namespace autocast::radio
