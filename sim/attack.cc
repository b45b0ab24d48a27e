#include "sim/attack.h"

#include <algorithm>
#include <cmath>

namespace autocast::sim {

std::vector<Pose2> phantom_poses(const Trajectory& ego, Time now, const scenarios::AttackConfig& config) {
  std::vector<Pose2> out;
  if (ego.empty()) return out;
  // The polyline from the ego's pose at `now` through the later waypoints.
  std::vector<Eigen::Vector2d> line{ego.at(now).position()};
  for (const auto& w : ego.waypoints)
    if (w.time > now) line.push_back(w.pose.position());
  double walked = 0;
  int n = 0;
  double next = config.phantom_ahead_m;
  for (std::size_t i = 1; i < line.size() && n < config.phantoms; ++i) {
    const Eigen::Vector2d seg = line[i] - line[i - 1];
    const double len = seg.norm();
    if (len <= 0) continue;
    while (n < config.phantoms && next <= walked + len) {
      const Eigen::Vector2d p = line[i - 1] + seg * ((next - walked) / len);
      out.push_back({p.x(), p.y(), std::atan2(seg.y(), seg.x())});
      ++n;
      next += config.phantom_spacing_m;
    }
    walked += len;
  }
  return out;
}

perception::Track phantom_track(const Pose2& pose, int n, double ground_z_m, Time now, const scenarios::AttackConfig& c) {
  constexpr double kSpacing = 0.2;  // points along the sides (a car ~20 m from an HDL-64E)
  perception::Track t;
  t.id = TrackId{kPhantomTrackBase + n};
  t.box = {pose.position(), c.phantom_length_m, c.phantom_width_m, pose.heading_rad};
  t.heading_rad = pose.heading_rad;
  t.last_update = now;
  t.hits = 100;
  const auto corners = t.box.corners();
  for (int level = 1; level <= 4; ++level) {
    const double z = ground_z_m + c.phantom_height_m * level / 4.0;
    for (std::size_t k = 0; k < 4; ++k) {
      const Eigen::Vector2d a = corners[k], b = corners[(k + 1) % 4];
      const int steps = std::max(1, static_cast<int>(std::round((b - a).norm() / kSpacing)));
      for (int s = 0; s < steps; ++s) {
        const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / steps);
        t.points_world.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(z));
      }
    }
  }
  t.payload_bytes = static_cast<std::int64_t>(t.points_world.size()) * perception::kBytesPerPoint;
  return t;
}

ForgedTracks forge_tracks(std::span<const perception::Track> real, const scenarios::AttackConfig& config,
                          VehicleId collider, const Eigen::Vector2d& ego_xy, std::span<const Pose2> phantoms,
                          double ground_z_m, Time now) {
  using scenarios::AttackKind;
  ForgedTracks out;
  for (const auto& t : real) {
    const bool target = config.target_all || (collider.valid() && t.truth_vehicle == collider);
    if (!target || config.kind == AttackKind::kPhantom) {
      out.tracks.push_back(t);
      out.forged.push_back(false);
      continue;
    }
    if (config.kind == AttackKind::kWithhold) continue;
    // kShift
    Eigen::Vector2d dir = -t.velocity_mps;
    if (dir.norm() < 0.1) dir = t.box.center - ego_xy;
    if (dir.norm() <= 0) dir = Eigen::Vector2d(1, 0);
    const Eigen::Vector2d d = dir.normalized() * config.shift_m;
    perception::Track s = t;
    s.box.center += d;
    for (auto& p : s.points_world) p += Eigen::Vector3f(static_cast<float>(d.x()), static_cast<float>(d.y()), 0.f);
    out.tracks.push_back(std::move(s));
    out.forged.push_back(true);
  }
  if (config.kind == AttackKind::kPhantom)
    for (std::size_t n = 0; n < phantoms.size(); ++n) {
      out.tracks.push_back(phantom_track(phantoms[n], static_cast<int>(n), ground_z_m, now, config));
      out.forged.push_back(true);
    }
  return out;
}

}  // namespace autocast::sim
