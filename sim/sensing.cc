#include "sim/sensing.h"

#include <time.h>

#include <cmath>

namespace autocast::sim {

void keep_steady_velocities(std::vector<perception::Track>& tracks, FirstSeen& first_seen, Time now,
                            const SteadyVelocity& config) {
  FirstSeen live;
  for (auto& t : tracks) {
    auto it = first_seen.find(t.id.value);
    const auto first = it != first_seen.end() ? it->second : std::make_pair(now, Eigen::Vector2d(t.box.center));
    live.emplace(t.id.value, first);
    const double speed = t.velocity_mps.norm();
    const double sigma = std::sqrt(std::max(0.0, t.covariance(2, 2) + t.covariance(3, 3)));
    const double covered = (t.box.center - first.second).norm();
    const double implied = speed * (now - first.first).seconds();
    if (t.hits < config.min_hits || sigma > config.sigma_ratio * speed || covered < config.covered_ratio * implied)
      t.velocity_mps.setZero();
  }
  first_seen = std::move(live);
}

namespace {
std::int64_t thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

void sense(FleetVehicle& v, const VehicleState& self, Time t, const SensingContext& ctx) {
  const std::int64_t cpu0 = v.measure_lidar_cpu ? thread_cpu_ns() : 0;
  v.lidar.scan(ctx.scene, self, t, v.cloud);
  if (v.measure_lidar_cpu) v.lidar_cpu_ns += thread_cpu_ns() - cpu0;
  v.sensor_pose = v.cloud.sensor_pose;
  v.captured = t;
  const auto objects = ctx.extractor.extract(v.cloud);
  v.tracks = ctx.tracker.update(v.tracker, objects, t);
  keep_steady_velocities(v.tracks, v.first_seen, t, ctx.steady);
}

}  // namespace autocast::sim
