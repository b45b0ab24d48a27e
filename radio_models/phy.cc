#include "radio_models/phy.h"

#include <string>

namespace autocast::radio {

Expected<Ieee80211pMode> ieee80211p_mode(int mcs) {
  // channel.md §5 (IEEE 802.11 Cl. 17 half clock; N_dbps from WiLabV2Xsim packetDuration11p.m).
  static constexpr Ieee80211pMode kModes[] = {
      {0, "BPSK 1/2", 3.0, 24},   {1, "BPSK 3/4", 4.5, 36},   {2, "QPSK 1/2", 6.0, 48},
      {3, "QPSK 3/4", 9.0, 72},   {4, "16QAM 1/2", 12.0, 96}, {5, "16QAM 3/4", 18.0, 144},
      {6, "64QAM 2/3", 24.0, 192}, {7, "64QAM 3/4", 27.0, 216}};
  if (mcs < 0 || mcs > 7) return Error{"802.11p MCS " + std::to_string(mcs) + " out of range (expected 0..7)"};
  return kModes[mcs];
}

Time ieee80211p_duration(int bytes, const Ieee80211pMode& mode) {
  const long bits = 8L * bytes + 22;
  const long symbols = (bits + mode.data_bits_per_symbol - 1) / mode.data_bits_per_symbol;
  return Time::from_us(40 + 8 * symbols);
}

Expected<int> lte_itbs(int mcs) {
  if (mcs < 0 || mcs > 28) return Error{"LTE MCS " + std::to_string(mcs) + " out of range (expected 0..28)"};
  if (mcs <= 10) return mcs;
  if (mcs <= 20) return mcs - 1;
  return mcs - 2;
}

Expected<int> lte_tbs_bits(int itbs, int n_prb) {
  // TS 36.213 Table 7.1.7.2.1-1 subset (channel.md §5).
  static constexpr int kPrb[] = {10, 12, 20, 40, 48, 50};
  struct Row { int itbs; int tbs[6]; };
  static constexpr Row kRows[] = {{5, {872, 1032, 1736, 3496, 4264, 4392}},
                                  {7, {1224, 1480, 2472, 4968, 5992, 6200}},
                                  {9, {1544, 1864, 3112, 6200, 7480, 7992}},
                                  {10, {1736, 2088, 3496, 6968, 8504, 8760}}};
  const Row* row = nullptr;
  for (const auto& r : kRows) if (r.itbs == itbs) row = &r;
  if (!row) return Error{"no transport block sizes carried for I_TBS " + std::to_string(itbs) +
                         " (we carry I_TBS 5, 7, 9, 10, i.e. MCS 5, 7, 9, 10, 11)"};
  if (n_prb <= 0 || n_prb > 50)
    return Error{"N_PRB " + std::to_string(n_prb) + " out of range (expected 1..50)"};
  if (n_prb < kPrb[0]) return (row->tbs[0] * n_prb / kPrb[0]) / 8 * 8;
  for (int i = 0; i < 6; ++i) {
    if (n_prb == kPrb[i]) return row->tbs[i];
    if (n_prb < kPrb[i + 1]) {
      const int lo = row->tbs[i], hi = row->tbs[i + 1];
      const int v = lo + (hi - lo) * (n_prb - kPrb[i]) / (kPrb[i + 1] - kPrb[i]);
      return v / 8 * 8;
    }
  }
  return row->tbs[5];
}

Status validate(const LteSidelinkConfig& c) {
  if (!(c.bandwidth_mhz > 0.0)) return Error{"bandwidth_mhz = " + std::to_string(c.bandwidth_mhz) + " must be > 0"};
  if (c.n_prb() > 50) return Error{"bandwidth_mhz = " + std::to_string(c.bandwidth_mhz) +
                                    " needs more than 50 PRB; transport block sizes are carried up to 50 PRB (10 MHz)"};
  if (c.subchannel_size_prb <= c.pscch_prb || c.subchannel_size_prb > c.n_prb())
    return Error{"subchannel_size_prb = " + std::to_string(c.subchannel_size_prb) + " must exceed the PSCCH (" +
                 std::to_string(c.pscch_prb) + " PRB) and fit in " + std::to_string(c.n_prb()) + " PRB"};
  AC_TRY(lte_itbs(c.mcs));
  return ok_status();
}

Expected<int> lte_subchannels_needed(int bytes, const LteSidelinkConfig& c) {
  AC_TRY(validate(c));
  if (bytes <= 0) return Error{"packet size " + std::to_string(bytes) + " B must be > 0"};
  auto itbs = lte_itbs(c.mcs);
  for (int l = 1; l <= c.n_subchannels(); ++l) {
    AC_ASSIGN_OR_RETURN(const int tbs, lte_tbs_bits(*itbs, l * c.subchannel_size_prb - c.pscch_prb));
    if (tbs >= 8 * bytes) return l;
  }
  return Error{"packet of " + std::to_string(bytes) + " B does not fit in one subframe at LTE MCS " +
               std::to_string(c.mcs) + " with " + std::to_string(c.n_subchannels()) + " subchannels"};
}

Expected<double> lte_rate_bps(const LteSidelinkConfig& c, int n_subchannels) {
  AC_TRY(validate(c));
  if (n_subchannels < 1 || n_subchannels > c.n_subchannels())
    return Error{"n_subchannels " + std::to_string(n_subchannels) + " out of range 1.." + std::to_string(c.n_subchannels())};
  AC_ASSIGN_OR_RETURN(const int tbs,
                      lte_tbs_bits(*lte_itbs(c.mcs), n_subchannels * c.subchannel_size_prb - c.pscch_prb));
  return tbs * 1000.0;
}

}  // namespace autocast::radio
