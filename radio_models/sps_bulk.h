// LTE-V2X mode 4 sensing-based SPS carrying bulk payloads (the AutoCast data plane over mode 4). The
// beaconing SpsMac reserves one resource per RRI for a fixed-size beacon; object point clouds need
// many transport blocks per 100 ms, so here a vehicle reserves as many single-subframe resources per
// RRI as its payload needs (whole 10 MHz band per TB, so a resource is a subframe; our choice),
// selected with the same TS 36.213 §14.1.1.6 steps (sps_select) on what it sensed in the previous
// RRI: resources whose SCI it decoded with PSSCH-RSRP above the threshold are excluded, unmonitored
// subframes (its own transmissions, half duplex) too, and it picks among the lowest-S-RSSI 20 %.
// It keeps its resources for a reselection counter in [5, 15] RRIs (TS 36.321 §5.14.1.1) and
// reselects all of them when the counter expires or its payload no longer fits. Senders never
// sense each other within an RRI, so two that picked the same subframe collide at every receiver.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "radio_models/medium.h"
#include "radio_models/per.h"
#include "radio_models/phy.h"
#include "radio_models/sps_mac.h"
#include "sim/core/rng.h"

namespace autocast::radio {

struct SpsBulkParams {
  double rate_bps = kAutoCastLteRateBps;  // PSSCH rate over the band: a TB carries rate x 1 ms
  double tx_power_dbm = 23.0;
  double bandwidth_hz = 10e6;
  int n_prb = 50;                      // 10 MHz; PSSCH-RSRP is per resource element of these PRBs
  int subframes_per_rri = 100;         // RRI 100 ms of 1 ms subframes: the candidate resources
  double rsrp_threshold_dbm = -110.0;  // SpsParams defaults (WiLabV2Xsim)
  double min_candidate_ratio = 0.2;
  double threshold_step_db = 3.0;
  int rc_min = 5;
  int rc_max = 15;
  double keep_probability = 0.0;
  double sci_min_sinr_db = 0.0;        // SCI decoded at or above this SINR (our choice, as SpsParams)
};

// One packet handed to the MAC for this RRI; a sender's packets go out in the order given.
struct SpsBulkPacket {
  int sender = -1;
  int bytes = 0;
  std::int64_t packet_id = -1;
};

class SpsBulkMac {
 public:
  SpsBulkMac(int n_nodes, SpsBulkParams p, std::uint64_t seed);
  int n_nodes() const { return static_cast<int>(nodes_.size()); }
  // Nodes come and go with the vehicles (as Medium::resize / reset_node).
  void resize(int n_nodes);
  void reset_node(int i);

  // One RRI from time 0: (re)selection, then every TB through the medium. A packet reaches a receiver
  // when all its TBs do (outcome: its last TB's end, the worst TB's SINR); packets that do not fit in
  // the RRI are not sent and get no outcome. The medium must have n_nodes() nodes and nothing on air.
  void run_interval(Medium& medium, std::span<const SpsBulkPacket> packets, const PerModel& per, const RxSink& sink);

  int bytes_per_tb() const;
  const std::vector<int>& reserved(int node) const { return nodes_[node].reserved; }
  std::int64_t reselections() const { return reselections_; }

 private:
  struct Node {
    std::vector<int> reserved;  // subframes, ascending
    int rc = 0;
    std::vector<double> rssi_mw;        // sensed in the previous RRI, per subframe
    std::vector<double> sci_rsrp_dbm;   // strongest decoded reservation per subframe (-inf: none)
    std::vector<std::uint8_t> own;      // transmitted there (unmonitored)
    RngStream rng{1};
  };
  Node fresh_node(int i) const;
  void select(int v, int k);

  SpsBulkParams p_;
  std::uint64_t seed_;
  std::vector<Node> nodes_;
  std::int64_t reselections_ = 0;
};

}  // namespace autocast::radio
