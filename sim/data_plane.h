// The AutoCast data plane: the interval's schedule becomes packets (one per scheduled object, frame
// by frame in schedule order), the chosen MAC sends them through the medium, and the outcome is who
// got which object and when. Timing is the scheduler's (scheduler::schedule_timing): under central
// TDMA a packet occupies exactly the part of its frame the scheduler gave it, so what the scheduler
// fitted is never dropped for rounding. Under CSMA/CA each sender queues its frame's objects at the
// frame start and contends; under SPS each sender sends its objects, in order, on the subframes it
// reserved. Each MAC's clock starts at 0 for each interval and what does not arrive within the
// interval is lost (the next interval's schedule rules).
#pragma once

#include <memory>
#include <vector>

#include "radio_models/data_plane_mac.h"
#include "radio_models/medium.h"
#include "radio_models/per.h"
#include "scheduler/problem.h"
#include "sim/core/status.h"

namespace autocast::sim {

struct DataPlaneConfig {
  std::string mac = "tdma";  // a registered MAC (radio_models/data_plane_mac.h)
  double rate_bps = 7.2e6;
  double tx_power_dbm = 23.0;
  double bandwidth_hz = 10e6;
  Time interval = Time::from_ms(100);
};

// One scheduled packet of the interval.
struct Packet {
  int frame = 0;
  int object = 0;          // index into the problem's objects
  int sender_node = 0;     // radio node
  Time frame_start{};
  Time start{};            // TDMA: its slot, from the interval start
  Time end{};
};

// Packets of the scheduled objects whose sender got the schedule (sends[owner] = true).
std::vector<Packet> packets_of(const scheduler::SchedulingProblem& problem, const scheduler::Schedule& schedule,
                               const std::vector<int>& owner_node, const std::vector<bool>& sends);

// One receiver's reception of one packet.
struct Reception {
  int packet = 0;          // index into the packets
  int receiver_node = 0;
  bool delivered = false;  // decoded, and ended within the interval
  Time end{};
  double distance_m = 0.0; // sender to receiver
};

class DataPlane {
 public:
  DataPlane(DataPlaneConfig config, radio::PerModel per, int nodes, std::uint64_t seed);
  // The medium's nodes changed (Fleet::update): SPS reservations follow them.
  void resize(int nodes);
  void reset_node(int node);
  // Sends one interval's packets; every reception the medium reports, in the MAC's order.
  Expected<std::vector<Reception>> transmit(radio::Medium& medium, const std::vector<Packet>& packets,
                                            const scheduler::SchedulingProblem& problem);
  // Several schedules on one channel in the same interval (distributed AutoCast's co-channel
  // regions): all their packets are on air together, so each interferes with the others wherever
  // they overlap in time (TDMA: each schedule keeps its own slots; CSMA: every sender contends with
  // every other; SPS: one reservation pool). Result b holds batch b's receptions, with packet
  // indices into batch b's packets. One batch is transmit().
  struct Batch {
    const std::vector<Packet>* packets = nullptr;
    const scheduler::SchedulingProblem* problem = nullptr;
  };
  Expected<std::vector<std::vector<Reception>>> transmit_together(radio::Medium& medium, const std::vector<Batch>& batches);
  // What the latest transmit() or transmit_together() put on air (the MAC's clock: 0 = the interval's start), in start order.
  const std::vector<radio::TxRecord>& last_on_air() const { return on_air_; }

 private:
  DataPlaneConfig config_;
  radio::PerModel per_;
  std::unique_ptr<radio::DataPlaneMac> mac_;  // the registry's: state that persists (SPS reservations) is its own
  std::vector<radio::TxRecord> on_air_;
};

}  // namespace autocast::sim
