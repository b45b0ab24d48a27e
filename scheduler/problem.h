// The AutoCast scheduling problem of one decision interval (chapter 4, §4.2.2.1-4.2.2.2) and the
// schedule a scheduler returns. Plain values: the RSU (sim) builds a SchedulingProblem from the
// control messages it received, a scheduler turns it into a Schedule, the radio MAC executes it.
//
// Notation follows §4.2.2.1: vehicles C = {0..C-1}, objects o = (i,k) owned by vehicle i, sizes
// s_(i,k) in bytes, rewards y_(i,k),j = (1 - v_(i,k),j) * r_(i,k),j per receiver j, channel matrix
// P = [p_ij], and N frames of S_f^n bytes and T^n duration with sum T^n <= T_d.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/core/ids.h"
#include "sim/core/status.h"
#include "sim/core/time.h"

namespace autocast::scheduler {

// One receiver's interest in an object: y_(i,k),j > 0. Receivers with y = 0 are simply absent
// (the reward matrix is sparse: an object is occluded-and-relevant to few receivers).
struct Interest {
  int receiver = 0;     // index j into SchedulingProblem::vehicles
  double reward = 0.0;  // y_(i,k),j = (1 - v) * r, >= 0
  bool operator==(const Interest&) const = default;
};

// An object o_(i,k): object k in vehicle i's view, with its point-cloud payload size.
struct SchedObject {
  int owner = 0;                   // sender i, index into SchedulingProblem::vehicles
  ObjectId id{};                   // k: the owner's object id (for the MAC and the logs)
  std::int64_t size_bytes = 0;     // s_(i,k): points x bytes per point
  std::vector<Interest> interests;  // sorted by receiver, unique, receiver != owner
  bool operator==(const SchedObject&) const = default;
};

// One PHY frame of the decision interval (TDMA: transmissions are concatenated in time).
struct Frame {
  std::int64_t capacity_bytes = 0;  // S_f^n
  Time duration{};                  // T^n = S_f^n / B
  bool operator==(const Frame&) const = default;
};

struct SchedulingProblem {
  std::vector<VehicleId> vehicles;   // C vehicles of the scheduling domain
  std::vector<SchedObject> objects;  // all objects o = (i,k) across vehicles
  std::vector<double> p;             // C x C row-major: p[i * C + j] = P(delivery i -> j)
  std::vector<Frame> frames;         // the N frames of one decision interval, in time order

  int num_vehicles() const { return static_cast<int>(vehicles.size()); }
  int num_objects() const { return static_cast<int>(objects.size()); }
  double p_ij(int i, int j) const { return p[static_cast<std::size_t>(i) * vehicles.size() + j]; }
  // y_(o),j, 0 when j has no interest (linear in the object's interest count).
  double reward(int object, int receiver) const;
  // Expected reward of delivering object o once: sum_j y_o,j * p_owner,j (Eq. 4.1 in expectation
  // with h = 0 before the send). The objective every scheduler here maximises.
  double expected_value(int object) const;

  // Checks every invariant the schedulers rely on; the error names the offending field and value.
  Status validate() const;
  bool operator==(const SchedulingProblem&) const = default;
};

// One scheduled transmission: vehicle `sender` broadcasts objects[object].
struct ScheduledTx {
  int sender = 0;  // == objects[object].owner
  int object = 0;  // index into SchedulingProblem::objects
  bool operator==(const ScheduledTx&) const = default;
};

struct Schedule {
  std::string algorithm;                      // algorithm_name(): "greedy", "fptas", "optimal", "agnostic", "round_robin"
  std::string method;                         // how it was computed, e.g. "mdp_exact", "per_frame_knapsack"
  std::vector<std::vector<ScheduledTx>> frames;  // per frame, in transmission order
  double expected_reward = 0.0;   // Eq. 4.1 summed over frames, in expectation (each (o, j) once)
  double scheduled_reward = 0.0;  // sum of y over sent objects and their receivers (as if p = 1)
  int objects_sent = 0;
  double compute_ms = 0.0;        // wall time of the algorithm itself (validation excluded)
  bool operator==(const Schedule&) const = default;
};

// Frames of one decision interval: n_frames equal frames sharing `interval` at `bandwidth_bps`
// (defaults: 7.2 Mbps LTE-V2X QPSK 10 MHz, T_d = 100 ms; autocast-facts.md). Capacity is rounded
// down to whole bytes. Errors on non-positive inputs.
Expected<std::vector<Frame>> make_frames(double bandwidth_bps = 7.2e6, Time interval = Time::from_ms(100),
                                         int n_frames = 4);

// Recomputes expected_reward, scheduled_reward and objects_sent of `schedule` from the problem.
void fill_rewards(const SchedulingProblem& problem, Schedule& schedule);

// Checks a schedule against its problem: every tx names a valid object sent by its owner, no
// object twice in the interval, no frame over capacity, frame count == problem's.
Status check_schedule(const SchedulingProblem& problem, const Schedule& schedule);

// When each scheduled object's transmission ends, measured from the start of the interval:
// frame n starts at sum_{m<n} T^m, and within a frame transmissions follow each other at the
// frame's rate S_f^n / T^n (TDMA). One entry per scheduled tx, in schedule order.
struct TxTiming {
  int frame = 0;
  int object = 0;
  Time end{};  // end of transmission since interval start (the chapter's "scheduled latency")
  bool operator==(const TxTiming&) const = default;
};
std::vector<TxTiming> schedule_timing(const SchedulingProblem& problem, const Schedule& schedule);

}  // namespace autocast::scheduler
