// Multi-object tracking of extracted objects across frames: greedy nearest-neighbour association inside a
// Mahalanobis gate, and a constant-velocity Kalman filter per track (state x, y, vx, vy; Eigen).
// The tracker itself is const; its state is an explicit value the caller owns (replayable, testable).
#pragma once

#include <vector>

#include "perception/types.h"

namespace autocast::perception {

struct TrackerConfig {
  double gate_m = 3.0;                 // max distance between prediction and detection centres
  double gate_sigma = 4.0;             // and max Mahalanobis distance (in sigmas)
  double measurement_sigma_m = 0.15;   // box centre noise (about a third of a cell plus viewpoint jitter)
  double accel_sigma_mps2 = 1.5;       // white-acceleration process noise (moderate urban manoeuvres)
  double initial_speed_sigma_mps = 10.0;  // velocity prior of a new track
  int max_missed_frames = 3;           // drop a track unseen for more frames than this
  double heading_min_speed_mps = 1.0;  // below this the heading comes from the box, not the velocity
  bool operator==(const TrackerConfig&) const = default;
};

struct TrackerState {
  std::vector<Track> tracks;
  std::vector<int> missed;             // frames since the last association, per track
  std::int32_t next_id = 0;
  Time last_time;
  bool started = false;
};

class Tracker {
 public:
  explicit Tracker(TrackerConfig config = {}) : config_(config) {}
  // Predicts every track to `t`, associates detections (closest pairs first, within the gate), updates
  // associated tracks, opens tracks for the rest and drops stale ones. Returns the live tracks seen
  // this frame or recently (missed <= max_missed_frames).
  const std::vector<Track>& update(TrackerState& state, const std::vector<DetectedObject>& detections, Time t) const;
  const TrackerConfig& config() const { return config_; }

 private:
  TrackerConfig config_;
};

}  // namespace autocast::perception
