#include "perception/plausibility.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace autocast::perception {
namespace {

// The same object: centres within d, or boxes that overlap (partial views of one truck).
bool same(const Track& a, const Track& b, double d) {
  return (a.box.center - b.box.center).norm() < d || boxes_intersect(a.box, b.box);
}

// The receiver's own rays through o's volume (from above ground_clear_m to o's top) and its returns
// inside it (above ground_clear_m).
struct RayEvidence {
  int through = 0;
  int inside = 0;
};
RayEvidence rays_through(const PointCloud& cloud, const Track& o, const PlausibilityConfig& config) {
  RayEvidence e;
  float z_lo = std::numeric_limits<float>::max(), z_hi = std::numeric_limits<float>::lowest();
  for (const auto& p : o.points_world) {
    z_lo = std::min(z_lo, p.z());
    z_hi = std::max(z_hi, p.z());
  }
  const double bottom = z_lo + config.ground_clear_m, top = std::max<double>(z_hi, bottom);
  const Eigen::Vector3d s = cloud.sensor_pose.translation();
  const double c = std::cos(o.box.heading_rad), sn = std::sin(o.box.heading_rad);
  const double hl = o.box.length_m / 2, hw = o.box.width_m / 2;
  // In o's frame: x along its heading.
  const auto local = [&](double x, double y) {
    const double dx = x - o.box.center.x(), dy = y - o.box.center.y();
    return Eigen::Vector2d(c * dx + sn * dy, -sn * dx + c * dy);
  };
  const Eigen::Vector2d a = local(s.x(), s.y());
  for (const auto& pf : cloud.points_world) {
    const Eigen::Vector3d p = pf.cast<double>();
    const Eigen::Vector2d b = local(p.x(), p.y());
    // Clip the segment a -> b to the box [-hl, hl] x [-hw, hw] (slabs).
    double t0 = 0, t1 = 1;
    bool hits_box = true;
    for (int k = 0; k < 2 && hits_box; ++k) {
      const double lo = k == 0 ? -hl : -hw, hi = -lo, d = b[k] - a[k];
      if (std::abs(d) < 1e-12) {
        hits_box = a[k] >= lo && a[k] <= hi;
        continue;
      }
      double u0 = (lo - a[k]) / d, u1 = (hi - a[k]) / d;
      if (u0 > u1) std::swap(u0, u1);
      t0 = std::max(t0, u0);
      t1 = std::min(t1, u1);
      hits_box = t0 <= t1;
    }
    if (!hits_box) continue;
    if (t1 >= 1.0 && p.z() > bottom) {  // a return inside o's footprint, above the ground
      ++e.inside;
      continue;
    }
    const double z0 = s.z() + (p.z() - s.z()) * t0, z1 = s.z() + (p.z() - s.z()) * t1;
    if (std::min(z0, z1) < top && std::max(z0, z1) > bottom) ++e.through;
  }
  return e;
}

}  // namespace

std::vector<Verdict> check_plausibility(std::span<const Track> own, const VehicleState& self,
                                        const Eigen::Vector3d& self_sensor, std::span<const ReceivedClaim> received,
                                        Time now, const PlausibilityConfig& config, const PointCloud* cloud) {
  // Every claim where it is now: moved by its sender's velocity estimate over its age.
  std::vector<ReceivedClaim> claims(received.begin(), received.end());
  for (auto& c : claims) {
    const Eigen::Vector2d d = c.track.velocity_mps * (now - c.track.last_update).seconds();
    c.track.box.center += d;
    for (auto& p : c.track.points_world) p += Eigen::Vector3f(static_cast<float>(d.x()), static_cast<float>(d.y()), 0.f);
  }
  const VisibilityConfig vis = VisibilityConfig::extended();
  const Eigen::Vector2d self_xy = self_sensor.head<2>();
  // The receiver's own view: its tracks and body; a claim is appended as the target.
  std::vector<KnownBox> mine = known_boxes(own, self, self_xy);
  // Every claim as the receiver knows it (for the witnesses' views), after the receiver's own boxes.
  std::vector<KnownBox> all = mine;
  for (const auto& c : claims) all.push_back(known_box(c.track, c.sender_sensor.head<2>()));
  // Each sender's latest sensor position (its claims come with the pose of their capture).
  std::map<int, std::pair<Time, Eigen::Vector3d>> senders;
  for (const auto& c : claims) {
    auto [it, fresh] = senders.try_emplace(c.track.sender.value, c.track.last_update, c.sender_sensor);
    if (!fresh && c.track.last_update > it->second.first) it->second = {c.track.last_update, c.sender_sensor};
  }

  std::vector<Verdict> out;
  out.reserve(claims.size());
  for (std::size_t k = 0; k < claims.size(); ++k) {
    const Track& o = claims[k].track;
    const Eigen::Vector2d c = o.box.center;
    bool seen_by_me = false;
    for (const auto& t : own) seen_by_me = seen_by_me || same(t, o, config.support_m);
    if (seen_by_me) {
      out.push_back(Verdict::kOwn);
      continue;
    }
    if (cloud) {
      const RayEvidence e = rays_through(*cloud, o, config);
      if (e.inside > 0) {  // its own LiDAR has returns there: something is
        out.push_back(Verdict::kOwn);
        continue;
      }
      if (e.through >= config.free_rays) {
        out.push_back(Verdict::kFreeSpace);
        continue;
      }
    } else {
      std::vector<KnownBox> view = mine;
      view.push_back(all[mine.size() + k]);
      if (visible(view, view.size() - 1, ViewerSensor{self_xy, self_sensor.z(), config.range_m}, vis)) {
        out.push_back(Verdict::kFreeSpace);
        continue;
      }
    }
    bool supported = false;
    for (std::size_t q = 0; q < claims.size(); ++q)
      supported = supported || (claims[q].track.sender != o.sender && same(claims[q].track, o, config.support_m));
    int contradicting = 0;
    if (!supported) {
      OrientedBox2 body = o.box;  // a witness inside this is o itself
      body.length_m += 2 * config.support_m;
      body.width_m += 2 * config.support_m;
      for (const auto& [id, latest] : senders) {
        const Eigen::Vector3d& w = latest.second;
        if (id == o.sender.value || body.contains(w.head<2>())) continue;
        if (!visible(all, mine.size() + k, ViewerSensor{w.head<2>(), w.z(), config.range_m}, vis)) continue;
        bool reports_there = false, reports_around = false;
        for (const auto& q : claims) {
          if (q.track.sender.value != id) continue;
          reports_there = reports_there || same(q.track, o, config.support_m);
          reports_around = reports_around || (q.track.box.center - c).norm() < config.around_m;
        }
        contradicting += reports_around && !reports_there ? 1 : 0;
      }
    }
    out.push_back(!supported && contradicting >= config.witnesses ? Verdict::kContradicted : Verdict::kAccepted);
  }
  return out;
}

}  // namespace autocast::perception
