#include "sim/data_plane.h"

#include <algorithm>

#include "sim/core/check.h"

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
    : config_(std::move(config)), per_(per) {
  auto entry = radio::find_mac(config_.mac);
  AC_CHECK_MSG(entry.ok(), entry.ok() ? "" : entry.error().message);  // the schema accepts registered names only
  mac_ = (*entry)->make(radio::MacSettings{config_.rate_bps, config_.tx_power_dbm, config_.bandwidth_hz, config_.interval, nodes, seed});
}

void DataPlane::resize(int nodes) { mac_->resize(nodes); }

void DataPlane::reset_node(int node) { mac_->reset_node(node); }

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
  std::vector<std::vector<radio::MacPacket>> mac_batches(batches.size());
  for (std::size_t b = 0; b < batches.size(); ++b)
    for (std::size_t k = 0; k < batches[b].packets->size(); ++k) {
      const Packet& pk = (*batches[b].packets)[k];
      const int bytes = static_cast<int>(batches[b].problem->objects[static_cast<std::size_t>(pk.object)].size_bytes);
      mac_batches[b].push_back({pk.sender_node, pk.frame_start, pk.start, pk.end, bytes, first[b] + static_cast<std::int64_t>(k)});
    }
  on_air_.clear();
  // Every transmission that goes on air, whatever the MAC (the channel busy ratio needs them).
  struct Listening {
    radio::Medium& medium;
    int id;
    ~Listening() { medium.remove_listener(id); }
  } listening{medium, medium.add_listener([this](const radio::TxRecord& rec, bool on_air) {
    if (on_air) on_air_.push_back(rec);
  })};
  AC_TRY(mac_->run_interval(medium, mac_batches, per_, sink));
  std::vector<std::vector<Reception>> out(batches.size());
  for (const auto& o : outcomes) {
    if (o.packet_id < 0) continue;
    const auto b = static_cast<std::size_t>(std::upper_bound(first.begin(), first.end(), o.packet_id) - first.begin() - 1);
    out[b].push_back({static_cast<int>(o.packet_id - first[b]), o.receiver, o.delivered && o.end <= config_.interval, o.end, o.distance_m});
  }
  return out;
}

}  // namespace autocast::sim
