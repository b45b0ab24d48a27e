// Centrally scheduled TDMA (AutoCast data plane): executes a given schedule of slots in each
// decision interval; only a slot's assigned sender transmits, in its slot.
#pragma once

#include <cstdint>
#include <vector>

#include "radio_models/medium.h"
#include "radio_models/per.h"
#include "radio_models/phy.h"
#include "sim/core/event_queue.h"
#include "sim/core/status.h"

namespace autocast::radio {

struct TdmaSlot {
  int sender = -1;
  Time offset{};    // from the interval start
  Time duration{};
  int bytes = 0;
  std::int64_t packet_id = -1;
  bool operator==(const TdmaSlot&) const = default;
};

struct TdmaSchedule {
  Time interval = Time::from_ms(100);  // AutoCast decision interval
  std::vector<TdmaSlot> slots;
  bool operator==(const TdmaSchedule&) const = default;
};

struct TdmaParams {
  double tx_power_dbm = 23.0;
  double bandwidth_hz = 10e6;
  double rate_bps = kAutoCastLteRateBps;  // AutoCast LTE-Direct QPSK ~7.2 Mb/s (channel.md §5)
};

// Slot duration of `bytes` at `rate_bps`, rounded up to a microsecond.
Time tdma_slot_duration(int bytes, double rate_bps);
// One slot per sender, back to back from offset 0 (a beaconing schedule for studies and tests).
TdmaSchedule round_robin_schedule(const std::vector<int>& senders, int bytes, double rate_bps, std::int64_t first_packet_id);

class TdmaMac {
 public:
  TdmaMac(Medium& medium, EventQueue& q, TdmaParams params, PerModel per, RxSink sink);
  // Validates the schedule (senders exist, slots inside the interval and disjoint) and schedules
  // its transmissions starting at interval_start.
  Status execute(const TdmaSchedule& s, Time interval_start);

 private:
  Medium& medium_;
  EventQueue& q_;
  TdmaParams params_;
  PerModel per_;
  RxSink sink_;
};

}  // namespace autocast::radio
