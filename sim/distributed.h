// Distributed AutoCast's regions as a stage (chapter 4, §4.5): where no RSU serves (--sumocfg runs in
// mode autocast), regions are elected and dissolved (sim/clusters.h), each leader hears its region's
// object maps and schedules it like an RSU, and the regions of one channel transmit in the same
// interval on one medium, so co-channel regions interfere with each other; the other channel's
// regions never reach them. The stage owns the regions, what each leader heard and the run's log of
// regions; scheduling and delivery are the hub's (sim/domains.h).
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include <Eigen/Core>

#include "sim/clusters.h"
#include "sim/control_plane.h"
#include "sim/core/rng.h"
#include "sim/domains.h"
#include "sim/fleet.h"
#include "sim/rsu.h"

namespace autocast::sim {

struct DistributedConfig {
  ClusterConfig cluster;
  double rsu_reach_m = 0.0;        // a vehicle this near a fixed RSU is the RSU's (domain radius + guard)
  std::uint64_t seed = 1;          // the run's: the leaders' streams
  double rate_bps = 7.2e6;         // the frames a leader schedules (radio.rate_bps, radio.frames)
  Time interval = Time::from_ms(100);
  int frames = 4;
};

struct DistributedState {
  ClusterState clusters;
  std::map<int, RsuState> heard;   // by region id: what its leader heard
  std::vector<RegionRecord> log;   // every region of the run, by id
  std::uint64_t intervals = 0;
};

class DistributedRegions {
 public:
  DistributedRegions(const DistributedConfig& config)
      : config_(config), rng_(config.seed, "cluster_plane") {}
  // A vehicle left slot s: its maps go from every leader's memory.
  void forget(SensorSlot s);
  // One decision interval: regions dissolve and are elected among the present vehicles outside the
  // RSUs' domains (`rsus`), every leader hears its region's maps and schedules it through `domains`,
  // and each channel's regions go on air together.
  Status interval(Time now, const Fleet& fleet, const std::vector<ControlMessage>& messages, const std::vector<Eigen::Vector2d>& rsus,
                  DomainScheduler& domains);
  const std::vector<RegionRecord>& log() const { return state_.log; }
  const DistributedState& state() const { return state_; }

 private:
  DistributedConfig config_;
  RngStream rng_;  // the leaders' hearing and schedule broadcasts
  DistributedState state_;
};

}  // namespace autocast::sim
