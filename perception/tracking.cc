#include "perception/tracking.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <Eigen/Dense>

namespace autocast::perception {

namespace {

// Constant-velocity model with piecewise-constant white acceleration (Bar-Shalom, Estimation with
// Applications to Tracking, §6.3.2): Q = q * [dt^4/4 dt^3/2; dt^3/2 dt^2] per axis.
void predict(Track& tr, double dt, double q) {
  if (dt <= 0) return;
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = F(1, 3) = dt;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  const double a = dt * dt * dt * dt / 4, b = dt * dt * dt / 2, c = dt * dt;
  Q(0, 0) = Q(1, 1) = a * q;
  Q(0, 2) = Q(2, 0) = Q(1, 3) = Q(3, 1) = b * q;
  Q(2, 2) = Q(3, 3) = c * q;
  Eigen::Vector4d x(tr.box.center.x(), tr.box.center.y(), tr.velocity_mps.x(), tr.velocity_mps.y());
  x = F * x;
  tr.box.center = x.head<2>();
  tr.velocity_mps = x.tail<2>();
  tr.covariance = F * tr.covariance * F.transpose() + Q;
}

}  // namespace

const std::vector<Track>& Tracker::update(TrackerState& s, const std::vector<DetectedObject>& dets, Time t) const {
  const TrackerConfig& c = config_;
  const double dt = s.started ? (t - s.last_time).seconds() : 0.0;
  const double q = c.accel_sigma_mps2 * c.accel_sigma_mps2;
  const double r2 = c.measurement_sigma_m * c.measurement_sigma_m;
  for (auto& tr : s.tracks) predict(tr, dt, q);

  // Candidate pairs inside both gates, closest first (greedy: Hungarian gives the same answer when
  // objects are separated by more than the gate, which sub-metre cells and sane gates ensure).
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < s.tracks.size(); ++i) {
    const Track& tr = s.tracks[i];
    const Eigen::Matrix2d S = tr.covariance.topLeftCorner<2, 2>() + r2 * Eigen::Matrix2d::Identity();
    const Eigen::Matrix2d Si = S.inverse();
    for (std::size_t j = 0; j < dets.size(); ++j) {
      const Eigen::Vector2d y = dets[j].box.center - tr.box.center;
      const double d = y.norm();
      if (d > c.gate_m) continue;
      const double m2 = y.dot(Si * y);
      if (m2 > c.gate_sigma * c.gate_sigma) continue;
      pairs.emplace_back(d, i, j);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> track_of(dets.size(), -1);
  std::vector<bool> used(s.tracks.size(), false);
  for (const auto& [d, i, j] : pairs) {
    if (used[i] || track_of[j] >= 0) continue;
    used[i] = true;
    track_of[j] = static_cast<int>(i);
  }

  const Eigen::Matrix<double, 2, 4> H = Eigen::Matrix<double, 2, 4>::Identity();
  for (std::size_t j = 0; j < dets.size(); ++j) {
    const DetectedObject& det = dets[j];
    if (track_of[j] < 0) continue;
    Track& tr = s.tracks[track_of[j]];
    const Eigen::Matrix2d S = H * tr.covariance * H.transpose() + r2 * Eigen::Matrix2d::Identity();
    const Eigen::Matrix<double, 4, 2> K = tr.covariance * H.transpose() * S.inverse();
    Eigen::Vector4d x(tr.box.center.x(), tr.box.center.y(), tr.velocity_mps.x(), tr.velocity_mps.y());
    x += K * (det.box.center - x.head<2>());
    tr.covariance = (Eigen::Matrix4d::Identity() - K * H) * tr.covariance;
    tr.covariance = 0.5 * (tr.covariance + tr.covariance.transpose());
    const Eigen::Vector2d centre = x.head<2>();
    tr.box = det.box;
    tr.box.center = centre;
    tr.velocity_mps = x.tail<2>();
    tr.last_update = t;
    tr.hits += 1;
    tr.points_world = det.points_world;
    tr.payload_bytes = det.payload_bytes;
    tr.truth_vehicle = det.truth_vehicle;
    s.missed[track_of[j]] = 0;
  }
  for (std::size_t i = 0; i < s.tracks.size(); ++i)
    if (!used[i]) s.missed[i] += 1;

  // Drop stale tracks, then open new ones (in detection order: deterministic ids).
  std::size_t w = 0;
  for (std::size_t i = 0; i < s.tracks.size(); ++i) {
    if (s.missed[i] > c.max_missed_frames) continue;
    if (w != i) { s.tracks[w] = std::move(s.tracks[i]); s.missed[w] = s.missed[i]; }
    ++w;
  }
  s.tracks.resize(w);
  s.missed.resize(w);
  for (std::size_t j = 0; j < dets.size(); ++j) {
    if (track_of[j] >= 0) continue;
    Track tr;
    tr.id = TrackId{s.next_id++};
    tr.box = dets[j].box;
    tr.velocity_mps = {0, 0};
    tr.covariance = Eigen::Matrix4d::Zero();
    tr.covariance(0, 0) = tr.covariance(1, 1) = r2;
    tr.covariance(2, 2) = tr.covariance(3, 3) = c.initial_speed_sigma_mps * c.initial_speed_sigma_mps;
    tr.last_update = t;
    tr.hits = 1;
    tr.points_world = dets[j].points_world;
    tr.payload_bytes = dets[j].payload_bytes;
    tr.truth_vehicle = dets[j].truth_vehicle;
    s.tracks.push_back(std::move(tr));
    s.missed.push_back(0);
  }
  for (auto& tr : s.tracks) {
    tr.heading_rad = tr.velocity_mps.norm() >= c.heading_min_speed_mps && tr.hits >= 3
                         ? std::atan2(tr.velocity_mps.y(), tr.velocity_mps.x())
                         : tr.box.heading_rad;
  }
  s.last_time = t;
  s.started = true;
  return s.tracks;
}

}  // namespace autocast::perception
