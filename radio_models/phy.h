// PHY rates and timings (channel.md §5): IEEE 802.11p at 10 MHz (MCS 0-7, packet duration
// T_pkt = 40 us + ceil((8 bytes + 22) / N_dbps) * 8 us, slot/SIFS/AIFS) and the LTE-V2X PC5 sidelink
// at 10 MHz (50 PRB, subchannels, transport block sizes of TS 36.213 Table 7.1.7.2.1-1).
#pragma once

#include "sim/core/status.h"
#include "sim/core/time.h"

namespace autocast::radio {

struct Ieee80211pMode {
  int mcs = 2;
  const char* modulation = "QPSK 1/2";
  double rate_mbps = 6.0;
  int data_bits_per_symbol = 48;  // N_dbps
  bool operator==(const Ieee80211pMode&) const = default;
};
Expected<Ieee80211pMode> ieee80211p_mode(int mcs);  // error outside 0..7
// channel.md §5: 40 us preamble + SIGNAL, 8 us OFDM symbols, 22 = SERVICE 16 + tail 6 bits.
Time ieee80211p_duration(int bytes, const Ieee80211pMode& mode);

struct Ieee80211pTiming {
  Time slot = Time::from_us(13);  // aSlotTime, IEEE 802.11-2016 Table 17-21, 10 MHz (channel.md §5)
  Time sifs = Time::from_us(32);  // aSIFSTime, same table
  int aifsn = 6;                  // CAM default
  int cw = 15;                    // broadcast: no retransmission, CW stays at CW_min
  // aCCATime: a preamble at or above the sensitivity makes CCA busy within 8 us at 10 MHz
  // (IEEE 802.11-2016 17.3.10.6, Table 17-21), and aRxTxTurnaroundTime < 2 us (Table 17-21): a node
  // whose transmit decision falls within cca_time + rx_tx_turnaround of another's cannot have sensed it.
  Time cca_time = Time::from_us(8);
  Time rx_tx_turnaround = Time::from_us(2);
  // AIFS[AC] = AIFSN[AC] x aSlotTime + aSIFSTime (IEEE 802.11-2016 10.22.2.4).
  Time aifs() const { return sifs + slot * aifsn; }
  Time sense_delay() const { return cca_time + rx_tx_turnaround; }
  bool operator==(const Ieee80211pTiming&) const = default;
};

// LTE-V2X: I_TBS from MCS (TS 36.213 Table 8.6.1-1 as WiLabV2Xsim findITBS.m): 0-10 -> MCS,
// 11-20 -> MCS-1, 21-28 -> MCS-2.
Expected<int> lte_itbs(int mcs);
// TBS in bits per 1 ms subframe. We carry the channel.md subset (I_TBS 5, 7, 9, 10 at N_PRB 10, 12, 20,
// 40, 48, 50): exact at those points; between them linear in N_PRB rounded down to a byte, below 10 PRB
// proportional to the 10-PRB value (TBS is close to linear in N_PRB; an approximation we state).
Expected<int> lte_tbs_bits(int itbs, int n_prb);

struct LteSidelinkConfig {
  double bandwidth_mhz = 10.0;   // channel.md default; 5 PRB per MHz (50 PRB in 10 MHz)
  int subchannel_size_prb = 10;  // 5 subchannels in 10 MHz
  int pscch_prb = 2;             // PSCCH per transmission, adjacent mode (channel.md §5)
  int mcs = 7;                   // QPSK
  int n_prb() const { return static_cast<int>(bandwidth_mhz * 5.0 + 0.5); }
  int n_subchannels() const { return subchannel_size_prb > 0 ? n_prb() / subchannel_size_prb : 0; }
  bool operator==(const LteSidelinkConfig&) const = default;
};
Status validate(const LteSidelinkConfig& c);  // bandwidth > 0, subchannel fits, MCS 0..28
// Smallest number of adjacent subchannels whose PSSCH PRBs (L*size - PSCCH) carry `bytes`.
Expected<int> lte_subchannels_needed(int bytes, const LteSidelinkConfig& c);
// PSSCH bit rate using n_subchannels (one PSCCH): TBS / 1 ms.
Expected<double> lte_rate_bps(const LteSidelinkConfig& c, int n_subchannels);
// AutoCast's data-plane figure: "LTE-Direct QPSK 10 MHz ~7.2 Mb/s" (~ I_TBS 9 over 46-48 PRB, channel.md §5).
inline constexpr double kAutoCastLteRateBps = 7.2e6;

}  // namespace autocast::radio
