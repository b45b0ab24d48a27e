#include "perception/fusion.h"

namespace autocast::perception {

std::vector<Eigen::Vector3f> transform_points(std::span<const Eigen::Vector3f> vs, const Eigen::Isometry3d& ts,
                                              const Eigen::Isometry3d& tr) {
  // One composed transform (in double) applied to every point.
  const Eigen::Isometry3d m = tr.inverse() * ts;
  const Eigen::Matrix3f r = m.rotation().cast<float>();
  const Eigen::Vector3f t = m.translation().cast<float>();
  std::vector<Eigen::Vector3f> out;
  out.reserve(vs.size());
  for (const auto& p : vs) out.push_back(r * p + t);
  return out;
}

SharedObject make_shared(const Track& track, VehicleId sender, const Eigen::Isometry3d& sender_pose, Time capture_time,
                         int bytes_per_point) {
  SharedObject s;
  s.sender = sender;
  s.source_id = track.id;
  s.capture_time = capture_time;
  s.sender_pose = sender_pose;
  s.points_sender = transform_points(track.points_world, Eigen::Isometry3d::Identity(), sender_pose);
  s.velocity_mps = track.velocity_mps;
  s.payload_bytes = static_cast<std::int64_t>(s.points_sender.size()) * bytes_per_point;
  return s;
}

FusedView fuse(const std::vector<Track>& own, std::span<const SharedObject> received, const Eigen::Isometry3d& tr,
               Time now, OccupancyGrid* grid, const FusionConfig& config) {
  FusedView v;
  v.tracks = own;
  for (const auto& t : own) v.points_receiver.push_back(transform_points(t.points_world, Eigen::Isometry3d::Identity(), tr));
  v.source.assign(own.size(), -1);
  for (std::size_t r = 0; r < received.size(); ++r) {
    const SharedObject& s = received[r];
    std::vector<Eigen::Vector3f> vr = transform_points(s.points_sender, s.sender_pose, tr);
    std::vector<Eigen::Vector3f> world = transform_points(vr, tr, Eigen::Isometry3d::Identity());
    if (grid) grid->mark_objects(world);
    if (world.empty()) continue;
    const OrientedBox2 box = fit_box(world);
    bool duplicate = false;
    for (const auto& t : v.tracks)
      if ((t.box.center - box.center).norm() < config.duplicate_gate_m || boxes_intersect(t.box, box)) {
        duplicate = true;
        break;
      }
    if (duplicate) continue;
    Track t;
    t.id = TrackId{static_cast<std::int32_t>(1'000'000 * (s.sender.value + 1) + s.source_id.value)};
    t.box = box;
    t.velocity_mps = s.velocity_mps;
    t.heading_rad = box.heading_rad;
    t.last_update = s.capture_time;
    t.hits = 1;
    t.points_world = std::move(world);
    t.payload_bytes = s.payload_bytes;
    t.shared = true;
    t.sender = s.sender;
    t.age = now - s.capture_time;
    v.tracks.push_back(std::move(t));
    v.points_receiver.push_back(std::move(vr));
    v.source.push_back(static_cast<int>(r));
  }
  return v;
}

}  // namespace autocast::perception
