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

struct MacEntry {
  std::string_view name;      // what --set radio.mac= accepts
  std::string_view doc;       // one line for the parameter's help
  double cbr_threshold_dbm;   // received power from which the channel counts busy (the CBR figure)
  MacFactory make;
};

std::span<const MacEntry> registered_macs();  // in registration order
// The entry of `name`; an Error listing the registered names when there is none.
Expected<const MacEntry*> find_mac(std::string_view name);
std::vector<std::string> mac_names();

}  // namespace autocast::radio
