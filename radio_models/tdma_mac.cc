#include "radio_models/tdma_mac.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace autocast::radio {

Time tdma_slot_duration(int bytes, double rate_bps) {
  return Time::from_us(static_cast<std::int64_t>(std::ceil(8.0 * bytes / rate_bps * 1e6)));
}

TdmaSchedule round_robin_schedule(const std::vector<int>& senders, int bytes, double rate_bps, std::int64_t first_packet_id) {
  TdmaSchedule s;
  const Time d = tdma_slot_duration(bytes, rate_bps);
  Time t{};
  for (int v : senders) {
    s.slots.push_back({v, t, d, bytes, first_packet_id++});
    t += d;
  }
  return s;
}

TdmaMac::TdmaMac(Medium& medium, EventQueue& q, TdmaParams params, PerModel per, RxSink sink)
    : medium_(medium), q_(q), params_(params), per_(per), sink_(std::move(sink)) {}

Status TdmaMac::execute(const TdmaSchedule& s, Time start) {
  std::vector<TdmaSlot> sorted = s.slots;
  std::sort(sorted.begin(), sorted.end(), [](const TdmaSlot& a, const TdmaSlot& b) { return a.offset < b.offset; });
  for (std::size_t k = 0; k < sorted.size(); ++k) {
    const TdmaSlot& sl = sorted[k];
    if (sl.sender < 0 || sl.sender >= medium_.n_nodes())
      return Error{"TDMA slot " + std::to_string(k) + ": sender " + std::to_string(sl.sender) + " is not a node"};
    if (sl.offset < Time{} || sl.duration <= Time{} || sl.offset + sl.duration > s.interval)
      return Error{"TDMA slot " + std::to_string(k) + " at " + std::to_string(sl.offset.ns) +
                   " ns does not fit in the " + std::to_string(s.interval.ns) + " ns interval"};
    if (k > 0 && sorted[k - 1].offset + sorted[k - 1].duration > sl.offset)
      return Error{"TDMA slots overlap at offset " + std::to_string(sl.offset.ns) + " ns"};
  }
  for (const TdmaSlot& sl : sorted) {
    TxRequest r;
    r.sender = sl.sender;
    r.start = start + sl.offset;
    r.duration = sl.duration;
    r.tx_power_dbm = params_.tx_power_dbm;
    r.bandwidth_hz = params_.bandwidth_hz;
    r.bytes = sl.bytes;
    r.packet_id = sl.packet_id;
    r.generated = start;
    r.per = &per_;
    schedule_transmission(q_, medium_, r, [this](const TxRecord&, std::vector<RxOutcome>& out) {
      if (sink_) for (const auto& o : out) sink_(o);
    });
  }
  return ok_status();
}

}  // namespace autocast::radio
