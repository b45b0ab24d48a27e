// LTE-V2X sidelink mode 4: sensing-based semi-persistent scheduling (TS 36.213 §14.1.1.6,
// TS 36.321 §5.14.1.1, as WiLabV2Xsim BRreassignment3GPPautonomous.m implements it; channel.md §3).
// Each vehicle beacons every RRI (100 ms) on a reserved (subframe, subchannel group); it keeps it for
// a reselection counter drawn in [5, 15] transmissions, then keeps it again with probability
// keep_probability or reselects: candidates in [n+T1, n+T2] minus subframes it could not monitor
// (own transmissions, half duplex) minus resources reserved by decoded SCIs with PSSCH-RSRP above
// the threshold (raised 3 dB until >= 20 % of the candidates remain), then the 20 % with the lowest
// average S-RSSI over the 1000 ms sensing window, one picked uniformly.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "radio_models/medium.h"
#include "radio_models/per.h"
#include "radio_models/phy.h"
#include "sim/core/event_queue.h"
#include "sim/core/rng.h"

namespace autocast::radio {

struct SpsParams {
  LteSidelinkConfig phy{};               // 10 MHz, 5 subchannels of 10 PRB, MCS 7
  int packet_bytes = 190;                // 36.885 / WiLabV2Xsim Highway3GPP beacon
  double tx_power_dbm = 23.0;            // whole transmission (fixed power, not fixed PSD)
  int rri_ms = 100;                      // reservation interval = beacon period
  int t1_ms = 1;                         // selection window [n+T1, n+T2] (WiLabV2Xsim defaults)
  int t2_ms = 100;
  int sensing_window_ms = 1000;
  double rsrp_threshold_dbm = -110.0;    // initial PSSCH-RSRP threshold (per RE)
  double min_candidate_ratio = 0.2;      // 20 %
  double threshold_step_db = 3.0;
  int rc_min = 5;                        // reselection counter for RRI 100 ms
  int rc_max = 15;
  double keep_probability = 0.0;         // probResKeep in [0, 0.8]; 0 = always reselect at RC 0
  double sci_min_sinr_db = 0.0;          // SCI (PSCCH) decoded at or above this SINR (our choice)
  double cbr_threshold_dbm = -94.0;      // S-RSSI per subchannel for CBR (our choice)
};

// One candidate single-subframe resource as seen by the selecting UE.
struct SpsCandidate {
  std::int64_t subframe = 0;
  int group = 0;
  bool unmonitored = false;  // a subframe z with z + k*RRI = subframe was an own transmission
  double reserved_rsrp_dbm = -std::numeric_limits<double>::infinity();  // strongest decoded SCI reserving it
  double avg_rssi_mw = 0.0;  // S-RSSI averaged over the sensing window
};

struct SpsSelection {
  int chosen = -1;                 // index into the candidates
  double threshold_dbm = 0.0;      // final RSRP threshold
  int raises = 0;                  // number of +3 dB steps
  std::vector<int> set_a;          // survivors of the exclusion
  std::vector<int> set_b;          // lowest-RSSI 20 % of the total, chosen uniformly from here
};

// TS 36.213 §14.1.1.6 steps 4-8 on a candidate list.
SpsSelection sps_select(std::span<const SpsCandidate> c, double threshold_dbm, double min_ratio, double step_db, RngStream& rng);
// Reselection counter for RRI 100 ms: uniform in [rc_min, rc_max].
int draw_reselection_counter(const SpsParams& p, RngStream& rng);

class SpsMac {
 public:
  // Errors: bad PHY config, packet does not fit, windows inconsistent.
  static Expected<SpsParams> checked(SpsParams p);
  // `p` must have passed checked(). Vehicle v generates its first packet at phase_ms[v] (< RRI).
  SpsMac(Medium& medium, EventQueue& q, SpsParams p, PerModel per, std::vector<int> phase_ms, RxSink sink);

  // Schedules the beacon generation events of every vehicle from time 0 until `until`.
  void start(Time until);

  int subchannels_per_packet() const { return l_; }
  int groups() const { return groups_; }
  // Candidate list vehicle v would see if it selected at subframe `now_sf` (tests, diagnostics).
  std::vector<SpsCandidate> candidates(int v, std::int64_t now_sf) const;
  // Reservation of v: subframe offset within the RRI and group; -1 before its first selection.
  int reserved_group(int v) const { return veh_[v].group; }
  std::int64_t next_tx_subframe(int v) const { return veh_[v].next_tx_sf; }
  int reselection_counter(int v) const { return veh_[v].rc; }
  std::int64_t reselections(int v) const { return veh_[v].reselections; }
  // Channel busy ratio of v over the 100 subframes before now_sf (TS 36.214: share of subchannels
  // with S-RSSI above the threshold), over monitored subframes.
  double channel_busy_ratio(int v, std::int64_t now_sf) const;
  // Latencies (generation to end of transmission) of all transmissions so far, ms.
  const std::vector<double>& latencies_ms() const { return latency_ms_; }
  std::int64_t transmissions() const { return transmissions_; }

 private:
  struct Vehicle {
    int phase_ms = 0;
    int offset_ms = -1;  // tx subframe = generation subframe + offset
    int group = -1;
    int rc = 0;
    std::int64_t next_tx_sf = -1;
    std::int64_t reselections = 0;
    std::vector<double> rssi_mw;        // [window][group]
    std::vector<std::int64_t> rssi_sf;  // [window] subframe stamp of the row
    std::vector<std::int64_t> own_sf;   // [window] own transmission stamps
    std::vector<double> sci_rsrp_dbm;   // [rri][group]
    std::vector<std::int64_t> sci_sf;   // [rri][group]
  };
  void generate(int v, std::int64_t sf, Time until);
  void select(int v, std::int64_t sf);
  void on_tx_end(const TxRecord& t, std::vector<RxOutcome>& out);
  std::size_t ring(std::int64_t sf) const { return static_cast<std::size_t>(sf % p_.sensing_window_ms); }

  Medium& medium_;
  EventQueue& q_;
  SpsParams p_;
  PerModel per_;
  RxSink sink_;
  int l_ = 1;
  int groups_ = 1;
  double data_bw_hz_ = 0.0;
  int data_prb_ = 0;
  std::vector<Vehicle> veh_;
  std::vector<RngStream> rng_;
  std::vector<double> latency_ms_;
  std::int64_t transmissions_ = 0;
  std::int64_t packet_seq_ = 0;
};

}  // namespace autocast::radio
