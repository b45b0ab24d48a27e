#include "sim/data_plane.h"

#include <algorithm>

#include "radio_models/csma_mac.h"
#include "radio_models/tdma_mac.h"
#include "sim/core/event_queue.h"

namespace autocast::sim {

std::vector<Packet> packets_of(const scheduler::SchedulingProblem& problem, const scheduler::Schedule& schedule,
                               const std::vector<int>& owner_node, const std::vector<bool>& sends) {
  std::vector<Packet> out;
  const auto timing = scheduler::schedule_timing(problem, schedule);
  std::vector<Time> frame_start(problem.frames.size() + 1, Time{});
  for (std::size_t f = 0; f < problem.frames.size(); ++f) frame_start[f + 1] = frame_start[f] + problem.frames[f].duration;
  Time previous_end{};
  int previous_frame = -1;
  for (const auto& t : timing) {
    const Time start = t.frame == previous_frame ? previous_end : frame_start[static_cast<std::size_t>(t.frame)];
    previous_end = t.end;
    previous_frame = t.frame;
    const int owner = problem.objects[static_cast<std::size_t>(t.object)].owner;
    if (!sends[static_cast<std::size_t>(owner)]) continue;
    out.push_back({t.frame, t.object, owner_node[static_cast<std::size_t>(owner)], frame_start[static_cast<std::size_t>(t.frame)],
                   start, t.end});
  }
  return out;
}

DataPlane::DataPlane(DataPlaneConfig config, radio::PerModel per, int nodes, std::uint64_t seed)
    : config_(config), per_(per) {
  if (config_.mac == radio::MacKind::kSps) {
    radio::SpsBulkParams sp;
    sp.rate_bps = config_.rate_bps;
    sp.tx_power_dbm = config_.tx_power_dbm;
    sp.bandwidth_hz = config_.bandwidth_hz;
    sps_ = std::make_unique<radio::SpsBulkMac>(nodes, sp, seed);
  }
}

void DataPlane::resize(int nodes) {
  if (sps_ && nodes > sps_->n_nodes()) sps_->resize(nodes);
}

void DataPlane::reset_node(int node) {
  if (sps_) sps_->reset_node(node);
}

Expected<std::vector<Reception>> DataPlane::transmit(radio::Medium& medium, const std::vector<Packet>& packets,
                                                     const scheduler::SchedulingProblem& problem) {
  AC_ASSIGN_OR_RETURN(auto out, transmit_together(medium, {Batch{&packets, &problem}}));
  return std::move(out.front());
}

Expected<std::vector<std::vector<Reception>>> DataPlane::transmit_together(radio::Medium& medium, const std::vector<Batch>& batches) {
  // Packet ids run over all batches in order: batch b's packet k is first[b] + k.
  std::vector<std::int64_t> first(batches.size() + 1, 0);
  for (std::size_t b = 0; b < batches.size(); ++b) first[b + 1] = first[b] + static_cast<std::int64_t>(batches[b].packets->size());
  std::vector<radio::RxOutcome> outcomes;
  const auto sink = [&](const radio::RxOutcome& o) { outcomes.push_back(o); };
  const auto bytes_of = [&](std::size_t b, const Packet& pk) {
    return static_cast<int>(batches[b].problem->objects[static_cast<std::size_t>(pk.object)].size_bytes);
  };
  ++intervals_;
  on_air_.clear();
  // Every transmission that goes on air, whatever the MAC (the channel busy ratio needs them).
  struct Listening {
    radio::Medium& medium;
    int id;
    ~Listening() { medium.remove_listener(id); }
  } listening{medium, medium.add_listener([this](const radio::TxRecord& rec, bool on_air) {
    if (on_air) on_air_.push_back(rec);
  })};
  EventQueue q;
  switch (config_.mac) {
    case radio::MacKind::kTdma: {
      radio::TdmaParams tp;
      tp.tx_power_dbm = config_.tx_power_dbm;
      tp.rate_bps = config_.rate_bps;
      tp.bandwidth_hz = config_.bandwidth_hz;
      std::vector<std::unique_ptr<radio::TdmaMac>> macs;  // one per schedule, all on one queue and medium
      for (std::size_t b = 0; b < batches.size(); ++b) {
        const std::vector<Packet>& packets = *batches[b].packets;
        radio::TdmaSchedule tdma;
        tdma.interval = config_.interval;
        for (std::size_t k = 0; k < packets.size(); ++k)
          tdma.slots.push_back({packets[k].sender_node, packets[k].start, packets[k].end - packets[k].start, bytes_of(b, packets[k]),
                                first[b] + static_cast<std::int64_t>(k)});
        macs.push_back(std::make_unique<radio::TdmaMac>(medium, q, tp, per_, sink));
        AC_TRY(macs.back()->execute(tdma, Time{}));
      }
      while (q.run_next()) {}
      break;
    }
    case radio::MacKind::kCsma: {
      radio::CsmaParams cp;
      cp.tx_power_dbm = config_.tx_power_dbm;
      cp.rate_bps = config_.rate_bps;
      cp.bandwidth_hz = config_.bandwidth_hz;
      cp.queue_limit = static_cast<int>(first.back()) + 1;  // the schedule is the queue: nothing replaced
      cp.epoch = intervals_;
      radio::CsmaMac mac(medium, q, cp, per_, sink);
      for (std::size_t b = 0; b < batches.size(); ++b)
        for (std::size_t k = 0; k < batches[b].packets->size(); ++k) {
          const Packet& pk = (*batches[b].packets)[k];
          mac.enqueue(pk.sender_node, pk.frame_start, bytes_of(b, pk), first[b] + static_cast<std::int64_t>(k));
        }
      while (q.run_next()) {}  // backlog past the interval runs out, but only what ends within it counts
      break;
    }
    case radio::MacKind::kSps: {
      std::vector<radio::SpsBulkPacket> sp;
      for (std::size_t b = 0; b < batches.size(); ++b)
        for (std::size_t k = 0; k < batches[b].packets->size(); ++k) {
          const Packet& pk = (*batches[b].packets)[k];
          sp.push_back({pk.sender_node, bytes_of(b, pk), first[b] + static_cast<std::int64_t>(k)});
        }
      sps_->run_interval(medium, sp, per_, sink);
      break;
    }
  }
  std::vector<std::vector<Reception>> out(batches.size());
  for (const auto& o : outcomes) {
    if (o.packet_id < 0) continue;
    const auto b = static_cast<std::size_t>(std::upper_bound(first.begin(), first.end(), o.packet_id) - first.begin() - 1);
    out[b].push_back({static_cast<int>(o.packet_id - first[b]), o.receiver, o.delivered && o.end <= config_.interval, o.end, o.distance_m});
  }
  return out;
}

}  // namespace autocast::sim
