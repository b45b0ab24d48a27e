// What a scheduling domain (an RSU's, or a distributed AutoCast region's) goes through in one decision
// interval, as the interface the regions stage (sim/distributed.h) calls and the hub implements: the
// scheduler's plan for the domain, its packets on air (co-channel domains together) and the receptions
// into the receivers' inboxes. Tests give the regions stage a fake.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "sim/core/rng.h"
#include "sim/core/status.h"
#include "sim/data_plane.h"
#include "sim/rsu.h"

namespace autocast::sim {

// One domain's interval, split so co-channel regions can go on air together.
struct PlannedDomain {
  DomainProblem dp;
  std::vector<Packet> packets;
  long long scheduled = 0;  // (object, receiver) pairs the schedule names
};

class DomainScheduler {
 public:
  virtual ~DomainScheduler() = default;
  // The chance a control message of `from` reaches the node `to` (the link, less fault.control_loss).
  virtual double control_chance(SensorSlot from, RadioNode to) const = 0;
  // The link's chance between two vehicles without interference (what a scheduler plans with).
  virtual double chance(SensorSlot a, SensorSlot b) const = 0;
  // The domain's schedule, which members got it (drawn from rng; `own` always has it) and the packets;
  // nothing when the problem has no object.
  virtual Expected<std::optional<PlannedDomain>> plan_domain(Time now, DomainProblem dp, RadioNode scheduler_node,
                                                             std::optional<SensorSlot> own, std::uint64_t scheduler_seed,
                                                      RngStream& rng) = 0;
  // Several domains' packets on one channel at once; result b is domain b's receptions.
  virtual Expected<std::vector<std::vector<Reception>>> transmit_together(const std::vector<const PlannedDomain*>& domains) = 0;
  // The receptions into the inboxes; returns the deliveries to receivers the object was scheduled for.
  virtual long long deliver(Time now, const PlannedDomain& p, const std::vector<Reception>& receptions, std::uint64_t interval) = 0;
};

}  // namespace autocast::sim
