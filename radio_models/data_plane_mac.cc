#include "radio_models/data_plane_mac.h"

#include <array>

#include "radio_models/csma_mac.h"
#include "radio_models/sps_bulk.h"
#include "radio_models/tdma_mac.h"
#include "sim/core/event_queue.h"

namespace autocast::radio {
namespace {

// Central TDMA (AutoCast): each packet in exactly the part of its frame the scheduler gave it; each
// batch keeps its own slots, all on one queue and medium.
class TdmaDataPlane final : public DataPlaneMac {
 public:
  explicit TdmaDataPlane(const MacSettings& s) : s_(s) {}
  Status run_interval(Medium& medium, const std::vector<std::vector<MacPacket>>& batches, const PerModel& per,
                      const RxSink& sink) override {
    TdmaParams tp;
    tp.tx_power_dbm = s_.tx_power_dbm;
    tp.rate_bps = s_.rate_bps;
    tp.bandwidth_hz = s_.bandwidth_hz;
    EventQueue q;
    std::vector<std::unique_ptr<TdmaMac>> macs;
    for (const auto& packets : batches) {
      TdmaSchedule tdma;
      tdma.interval = s_.interval;
      for (const MacPacket& p : packets) tdma.slots.push_back({p.sender_node, p.start, p.end - p.start, p.bytes, p.id});
      macs.push_back(std::make_unique<TdmaMac>(medium, q, tp, per, sink));
      AC_TRY(macs.back()->execute(tdma, Time{}));
    }
    while (q.run_next()) {}
    return ok_status();
  }

 private:
  MacSettings s_;
};

// 802.11p CSMA/CA: each sender queues its frame's objects at the frame start and contends; the
// backoff draws are per interval (epoch).
class CsmaDataPlane final : public DataPlaneMac {
 public:
  explicit CsmaDataPlane(const MacSettings& s) : s_(s) {}
  Status run_interval(Medium& medium, const std::vector<std::vector<MacPacket>>& batches, const PerModel& per,
                      const RxSink& sink) override {
    std::size_t total = 0;
    for (const auto& b : batches) total += b.size();
    CsmaParams cp;
    cp.tx_power_dbm = s_.tx_power_dbm;
    cp.rate_bps = s_.rate_bps;
    cp.bandwidth_hz = s_.bandwidth_hz;
    cp.queue_limit = static_cast<int>(total) + 1;  // the schedule is the queue: nothing replaced
    cp.epoch = ++epoch_;
    EventQueue q;
    CsmaMac mac(medium, q, cp, per, sink);
    for (const auto& packets : batches)
      for (const MacPacket& p : packets) mac.enqueue(p.sender_node, p.frame_start, p.bytes, p.id);
    while (q.run_next()) {}  // backlog past the interval runs out, but only what ends within it counts
    return ok_status();
  }

 private:
  MacSettings s_;
  std::uint64_t epoch_ = 0;
};

// LTE-V2X mode 4 SB-SPS: each sender sends its objects, in order, on the subframes it reserved; the
// reservations persist from interval to interval.
class SpsDataPlane final : public DataPlaneMac {
 public:
  explicit SpsDataPlane(const MacSettings& s) {
    SpsBulkParams sp;
    sp.rate_bps = s.rate_bps;
    sp.tx_power_dbm = s.tx_power_dbm;
    sp.bandwidth_hz = s.bandwidth_hz;
    sps_ = std::make_unique<SpsBulkMac>(s.nodes, sp, s.seed);
  }
  void resize(int nodes) override {
    if (nodes > sps_->n_nodes()) sps_->resize(nodes);
  }
  void reset_node(int node) override { sps_->reset_node(node); }
  Status run_interval(Medium& medium, const std::vector<std::vector<MacPacket>>& batches, const PerModel& per,
                      const RxSink& sink) override {
    std::vector<SpsBulkPacket> sp;
    for (const auto& packets : batches)
      for (const MacPacket& p : packets) sp.push_back({p.sender_node, p.bytes, p.id});
    sps_->run_interval(medium, sp, per, sink);
    return ok_status();
  }

 private:
  std::unique_ptr<SpsBulkMac> sps_;
};

template <class Mac>
std::unique_ptr<DataPlaneMac> make(const MacSettings& s) {
  return std::make_unique<Mac>(s);
}

// The registration: one line per MAC. CBR thresholds: 802.11p counts the channel busy from its CCA
// threshold (-85 dBm, ETSI TS 102 687 uses the same for its CBR); LTE-V2X from an S-RSSI of -94 dBm
// (ETSI TS 103 574, as our SPS MAC).
constexpr std::array kMacs{
    MacEntry{"tdma", "central TDMA in the RSU's frames (AutoCast)", -94.0, make<TdmaDataPlane>},
    MacEntry{"csma", "802.11p CSMA/CA", -85.0, make<CsmaDataPlane>, AutoPer::kGoubet80211p},
    MacEntry{"sps", "LTE-V2X mode 4 sensing-based SPS", -94.0, make<SpsDataPlane>},
};

}  // namespace

std::span<const MacEntry> registered_macs() { return kMacs; }

Expected<const MacEntry*> find_mac(std::string_view name) {
  std::string names;
  for (const MacEntry& e : kMacs) {
    if (e.name == name) return &e;
    names += (names.empty() ? "" : ", ") + std::string(e.name);
  }
  return Error{"MAC '" + std::string(name) + "': expected one of " + names};
}

std::vector<std::string> mac_names() {
  std::vector<std::string> out;
  for (const MacEntry& e : kMacs) out.emplace_back(e.name);
  return out;
}

std::vector<std::string> per_model_names() { return {"auto", "logistic", "goubet"}; }

Expected<PerModel> data_plane_per(std::string_view per_model, std::string_view mac, int lte_mcs, double rate_bps, double bandwidth_hz) {
  AC_ASSIGN_OR_RETURN(const MacEntry* entry, find_mac(mac));
  bool goubet = false;
  if (per_model == "auto") goubet = entry->auto_per == AutoPer::kGoubet80211p;
  else if (per_model == "goubet") goubet = true;
  else if (per_model != "logistic")
    return Error{"--set radio.per_model = " + std::string(per_model) + ": expected auto, logistic or goubet"};
  if (goubet) {
    auto per = PerModel::goubet_80211p(rate_bps, bandwidth_hz);
    if (!per) return Error{"--set radio.per_model = " + std::string(per_model) + " (radio.mac = " + std::string(mac) + "): " + per.error().message};
    return *per;
  }
  auto per = PerModel::logistic(RadioTech::kLteV2x, lte_mcs);
  if (!per) return Error{"--set radio.mcs = " + std::to_string(lte_mcs) + ": " + per.error().message};
  return *per;
}

}  // namespace autocast::radio
