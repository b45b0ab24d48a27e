// The data-plane MACs a run can name (`--set radio.mac=NAME`): one interface and one table, each name
// mapped to a factory. The run's data plane (sim/data_plane.h) hands a MAC one decision interval's
// packets and collects what the medium reports; it never asks which MAC it has. The parameter schema
// (scenarios/params.cc) takes its accepted names from the table, so `autocast scenarios` and the
// `--set` checks follow it. A new MAC is a file with its class, one line in data_plane_mac.cc and its
// tests.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "radio_models/medium.h"
#include "radio_models/per.h"
#include "sim/core/status.h"
#include "sim/core/time.h"

namespace autocast::radio {

// One scheduled packet of the interval, on the MAC's clock (0 = the interval's start).
struct MacPacket {
  int sender_node = 0;
  Time frame_start{};      // the start of the scheduler's frame it belongs to
  Time start{}, end{};     // the part of the frame the scheduler gave it (central TDMA's slot)
  int bytes = 0;
  std::int64_t id = 0;     // reported back as RxOutcome::packet_id
};

struct MacSettings {
  double rate_bps = 7.2e6;
  double tx_power_dbm = 23.0;
  double bandwidth_hz = 10e6;
  Time interval = Time::from_ms(100);  // the decision interval
  int nodes = 0;                        // the medium's nodes at the start
  std::uint64_t seed = 1;               // the run's
};

class DataPlaneMac {
 public:
  virtual ~DataPlaneMac() = default;
  // The medium's nodes changed: per-node state (reservations) follows them.
  virtual void resize(int nodes) { (void)nodes; }
  virtual void reset_node(int node) { (void)node; }
  // One interval: every packet of every batch is on air in the same interval (a batch is one
  // scheduler's schedule; co-channel schedules interfere), every outcome into `sink`. The medium has
  // nothing on air before and after.
  virtual Status run_interval(Medium& medium, const std::vector<std::vector<MacPacket>>& batches, const PerModel& per,
                              const RxSink& sink) = 0;
};

using MacFactory = std::unique_ptr<DataPlaneMac> (*)(const MacSettings& settings);

// The receiver a MAC decodes with under radio.per_model = auto: the LTE-V2X MCS curve of radio.mcs,
// or the 802.11p receiver validated against Sepulcre et al. 2021 (Goubet et al.'s FER table; the
// preamble lock and the decoding over segments are the CSMA MAC's own, radio_models/csma_mac.h).
enum class AutoPer { kMcsCurve, kGoubet80211p };

struct MacEntry {
  std::string_view name;      // what --set radio.mac= accepts
  std::string_view doc;       // one line for the parameter's help
  double cbr_threshold_dbm;   // received power from which the channel counts busy (the CBR figure)
  MacFactory make;
  AutoPer auto_per = AutoPer::kMcsCurve;  // its receiver under radio.per_model = auto
};

std::span<const MacEntry> registered_macs();  // in registration order
// The entry of `name`; an Error listing the registered names when there is none.
Expected<const MacEntry*> find_mac(std::string_view name);
std::vector<std::string> mac_names();

// radio.per_model's values: "auto" (the MAC's auto_per), "logistic" (the LTE-V2X MCS curve of
// radio.mcs, what every MAC decoded with before auto) and "goubet" (Goubet et al.'s 802.11p FER table).
std::vector<std::string> per_model_names();
// The data plane's PER model for per_model (one of per_model_names()) and the MAC `mac` (a registered
// name). lte_mcs: radio.mcs; rate_bps and bandwidth_hz: the PHY's (Goubet's Eb/N0 = SINR + 10 log10(B/R)).
// Error naming the key and value when the MCS has no curve or a name is unknown.
Expected<PerModel> data_plane_per(std::string_view per_model, std::string_view mac, int lte_mcs, double rate_bps, double bandwidth_hz);

}  // namespace autocast::radio
