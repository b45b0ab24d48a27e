#include "perception/plausibility.h"

#include <map>

namespace autocast::perception {
namespace {

// The same object: centres within d, or boxes that overlap (partial views of one truck).
bool same(const Track& a, const Track& b, double d) {
  return (a.box.center - b.box.center).norm() < d || boxes_intersect(a.box, b.box);
}

}  // namespace

std::vector<Verdict> check_plausibility(std::span<const Track> own, const VehicleState& self,
                                        const Eigen::Vector3d& self_sensor, std::span<const ReceivedClaim> received,
                                        Time now, const PlausibilityConfig& config) {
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
    std::vector<KnownBox> view = mine;
    view.push_back(all[mine.size() + k]);
    if (visible(view, view.size() - 1, ViewerSensor{self_xy, self_sensor.z(), config.range_m}, vis)) {
      out.push_back(Verdict::kFreeSpace);
      continue;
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
