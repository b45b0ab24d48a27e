#include "perception/lidar.h"

#include <array>
#include <atomic>
#include <cmath>
#include <thread>

namespace autocast::perception {

namespace {

// reference/lidar.md: per-laser elevations from the Velodyne driver calibration files.
const std::vector<double> kVlp16 = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
const std::vector<double> kVlp32c = {-25,    -1,     -1.667, -15.639, -11.31, 0,      -0.667, -8.843,
                                     -7.254, 0.333,  -0.333, -6.148,  -5.333, 1.333,  0.667,  -4,
                                     -4.667, 1.667,  1,      -3.667,  -3.333, 3.333,  2.333,  -2.667,
                                     -3,     7,      4.667,  -2.333,  -2,     15,     10.333, -1.333};
const std::vector<double> kHdl64e = {
    -7.158,  -6.818,  0.318,   0.658,   -6.478,  -6.138,  -8.521,  -8.180,  -5.798,  -5.458,  -7.839,
    -7.499,  -3.080,  -2.741,  -5.118,  -4.778,  -2.401,  -2.061,  -4.439,  -4.099,  -1.722,  -1.382,
    -3.759,  -3.420,  0.999,   1.339,   -1.042,  -0.702,  1.680,   2.021,   -0.362,  -0.022,  -22.738,
    -22.226, -11.514, -11.002, -21.715, -21.204, -24.711, -24.276, -20.693, -20.183, -23.763, -23.250,
    -16.615, -16.106, -19.673, -19.163, -15.596, -15.087, -18.558, -18.144, -14.577, -14.067, -17.634,
    -17.125, -10.490, -9.977,  -13.557, -13.047, -9.464,  -8.950,  -12.536, -12.025};

std::vector<double> hdl32e() {  // -30.67..+10.67 in 1.333 degree steps
  std::vector<double> e;
  for (int i = 0; i < 32; ++i) e.push_back(-30.67 + 1.3333 * i);
  return e;
}

std::string fmt(double v) {
  std::string s = std::to_string(v);
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

}  // namespace

Expected<BeamTable> beam_table(const LidarConfig& c) {
  // Datasheet figures from reference/lidar.md (azimuth step at 10 Hz, range).
  if (c.model == "HDL-64E") return BeamTable{c.model, kHdl64e, 360.0 / 2083.0, 120.0};
  if (c.model == "VLP-32C") return BeamTable{c.model, kVlp32c, 0.2, 200.0};
  if (c.model == "VLP-16") return BeamTable{c.model, kVlp16, 0.2, 100.0};
  if (c.model == "HDL-32E") return BeamTable{c.model, hdl32e(), 0.16, 100.0};
  if (c.model == "custom") {
    if (c.custom_elevations_deg.empty())
      return Error{"lidar.custom_elevations_deg: zero beams; expected at least one elevation angle for model 'custom'"};
    for (double e : c.custom_elevations_deg)
      if (!std::isfinite(e) || e < -90 || e > 90)
        return Error{"lidar.custom_elevations_deg: " + fmt(e) + " is not an elevation; expected degrees in [-90, 90]"};
    return BeamTable{c.model, c.custom_elevations_deg, 0.2, 100.0};
  }
  return Error{"lidar.model: unknown sensor model '" + c.model + "'; expected HDL-64E, VLP-32C, VLP-16, HDL-32E or custom"};
}

namespace {
int column_count(const LidarConfig& c, const BeamTable& table) {
  const double res = c.azimuth_resolution_deg > 0 ? c.azimuth_resolution_deg : table.azimuth_resolution_deg * c.rotation_hz / 10.0;
  return std::max(1, static_cast<int>(std::lround(360.0 / res)));
}
}  // namespace

Expected<double> azimuth_step_deg(const LidarConfig& c) {
  AC_ASSIGN_OR_RETURN(BeamTable table, beam_table(c));
  return 360.0 / column_count(c, table);
}

Expected<Lidar> Lidar::create(const LidarConfig& c, std::uint64_t run_seed, VehicleId vehicle) {
  AC_ASSIGN_OR_RETURN(BeamTable table, beam_table(c));
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(c.rotation_hz)) return Error{"lidar.rotation_hz: " + fmt(c.rotation_hz) + "; expected > 0"};
  if (c.azimuth_resolution_deg != 0 && !(positive(c.azimuth_resolution_deg) && c.azimuth_resolution_deg <= 360))
    return Error{"lidar.azimuth_resolution_deg: " + fmt(c.azimuth_resolution_deg) + "; expected in (0, 360] or 0 for the model default"};
  if (c.max_range_m < 0 || !std::isfinite(c.max_range_m))
    return Error{"lidar.max_range_m: " + fmt(c.max_range_m) + "; expected a positive range (or 0 for the model default)"};
  if (c.min_range_m < 0 || !std::isfinite(c.min_range_m))
    return Error{"lidar.min_range_m: " + fmt(c.min_range_m) + "; expected >= 0"};
  if (!(c.range_noise_m >= 0) || !std::isfinite(c.range_noise_m))
    return Error{"lidar.range_noise_m: " + fmt(c.range_noise_m) + "; expected >= 0"};
  if (!(c.dropout >= 0 && c.dropout < 1)) return Error{"lidar.dropout: " + fmt(c.dropout) + "; expected in [0, 1)"};
  if (!std::isfinite(c.mount_above_roof_m + c.mount_forward_m)) return Error{"lidar.mount: non-finite offset"};
  const double range = c.max_range_m > 0 ? c.max_range_m : table.max_range_m;
  if (range <= c.min_range_m)
    return Error{"lidar.max_range_m: " + fmt(range) + " is not above min_range_m " + fmt(c.min_range_m)};
  return Lidar(c, std::move(table), run_seed, vehicle);
}

Lidar::Lidar(LidarConfig config, BeamTable table, std::uint64_t run_seed, VehicleId vehicle)
    : config_(std::move(config)), vehicle_(vehicle), rng_(run_seed, "lidar", static_cast<std::uint64_t>(vehicle.value)) {
  max_range_m_ = config_.max_range_m > 0 ? config_.max_range_m : table.max_range_m;
  columns_ = column_count(config_, table);
  for (double e : table.elevations_deg) {
    const double r = e * kPi / 180.0;
    elevations_rad_.push_back(r);
    cos_el_.push_back(static_cast<float>(std::cos(r)));
    sin_el_.push_back(static_cast<float>(std::sin(r)));
  }
  for (int c = 0; c < columns_; ++c) {
    const double a = 2.0 * kPi * c / columns_;
    cos_az_.push_back(static_cast<float>(std::cos(a)));
    sin_az_.push_back(static_cast<float>(std::sin(a)));
  }
}

Eigen::Isometry3d Lidar::sensor_pose(const VehicleState& self) const {
  const Eigen::Vector2d p = self.pose.to_world({config_.mount_forward_m, 0.0});
  return make_pose3(p.x(), p.y(), self.z_m + self.height_m + config_.mount_above_roof_m, self.pose.heading_rad);
}

void Lidar::make_rays(const VehicleState& self, std::vector<Ray>& rays) const {
  const Eigen::Isometry3d pose = sensor_pose(self);
  const Eigen::Vector3f o = pose.translation().cast<float>();
  const float ch = static_cast<float>(std::cos(self.pose.heading_rad)), sh = static_cast<float>(std::sin(self.pose.heading_rad));
  const std::size_t nb = elevations_rad_.size();
  rays.resize(rays_per_frame());
  const float tfar = static_cast<float>(max_range_m_), tnear = 0.0f;
  for (int c = 0; c < columns_; ++c) {
    // Column azimuth in the map frame: sensor-frame azimuth rotated by the heading.
    const float cx = ch * cos_az_[c] - sh * sin_az_[c], cy = sh * cos_az_[c] + ch * sin_az_[c];
    Ray* row = &rays[static_cast<std::size_t>(c) * nb];
    for (std::size_t b = 0; b < nb; ++b) {
      row[b].origin = o;
      row[b].dir = Eigen::Vector3f(cx * cos_el_[b], cy * cos_el_[b], sin_el_[b]);
      row[b].tnear = tnear;
      row[b].tfar = tfar;
    }
  }
}

PointCloud Lidar::scan(const Scene& scene, const VehicleState& self, Time t) {
  PointCloud pc;
  scan(scene, self, t, pc);
  return pc;
}

void Lidar::reuse_scratch(Lidar&& previous) {
  dir_x_ = std::move(previous.dir_x_);
  dir_y_ = std::move(previous.dir_y_);
  dir_z_ = std::move(previous.dir_z_);
  noise_ = std::move(previous.noise_);
  hits_ = std::move(previous.hits_);
  returns_ = std::move(previous.returns_);
  range_ = std::move(previous.range_);
  if (self_mask_.empty() && previous.config_ == config_) {
    self_mask_ = std::move(previous.self_mask_);
    self_key_ = previous.self_key_;
  }
}

void Lidar::update_self_mask(const VehicleState& self) {
  const std::array<double, 4> key = {static_cast<double>(self.vclass), self.length_m, self.width_m, self.height_m};
  if (!self_mask_.empty() && key == self_key_) return;
  self_key_ = key;
  const std::size_t nb = elevations_rad_.size();
  self_mask_.assign(rays_per_frame(), 0);
  // Body frame: x forward from the body centre, z up from the ground; the sensor frame is parallel.
  const Eigen::Vector3d o(config_.mount_forward_m, 0.0, self.height_m + config_.mount_above_roof_m);
  const Eigen::Vector3d scale(self.length_m, self.width_m, self.height_m);
  const auto boxes = prototype_boxes(self.vclass);
  for (int c = 0; c < columns_; ++c)
    for (std::size_t b = 0; b < nb; ++b) {
      const Eigen::Vector3d d(cos_az_[c] * cos_el_[b], sin_az_[c] * cos_el_[b], sin_el_[b]);
      bool blocked = false;
      for (const auto& box : boxes) {
        const Eigen::Vector3d lo = box.min.cast<double>().cwiseProduct(scale), hi = box.max.cast<double>().cwiseProduct(scale);
        double t0 = 0, t1 = max_range_m_;
        for (int a = 0; a < 3 && t0 <= t1; ++a) {
          if (std::abs(d[a]) < 1e-12) {
            if (o[a] < lo[a] || o[a] > hi[a]) t0 = t1 + 1;
            continue;
          }
          double u = (lo[a] - o[a]) / d[a], w = (hi[a] - o[a]) / d[a];
          if (u > w) std::swap(u, w);
          t0 = std::max(t0, u);
          t1 = std::min(t1, w);
        }
        blocked = blocked || t0 <= t1;
      }
      self_mask_[static_cast<std::size_t>(c) * nb + b] = blocked ? 1 : 0;
    }
}

void Lidar::scan(const Scene& scene, const VehicleState& self, Time t, PointCloud& pc) {
  pc.points_world.clear();
  pc.tags.clear();
  pc.time = t;
  pc.sensor_vehicle = self.id;
  pc.sensor_pose = sensor_pose(self);
  pc.rays_cast = rays_per_frame();
  // Rays that hit the sensor's own body are known from the body's shape alone (it is fixed relative to
  // the sensor): they give no return and are not traced, like the analytic ground.
  update_self_mask(self);
  const Eigen::Vector3f o = pc.sensor_pose.translation().cast<float>();
  const float ch = static_cast<float>(std::cos(self.pose.heading_rad)), sh = static_cast<float>(std::sin(self.pose.heading_rad));
  const std::size_t nb = elevations_rad_.size();
  const float tfar = static_cast<float>(max_range_m_);
  const float min_r = static_cast<float>(config_.min_range_m), max_r = static_cast<float>(max_range_m_);
  const bool noisy = config_.range_noise_m > 0, drops = config_.dropout > 0;
  const double sigma = config_.range_noise_m, dropout = config_.dropout;
  const VehicleId own = self.id;
  // Rays go to the scene a chunk at a time (a multiple of the 16-ray packet, so the packets are those
  // of the whole frame), and their returns are taken in ray order: the chunk stays in cache, and a
  // sensor keeps kChunk rays of scratch instead of a frame's (57,600 for an HDL-64E at 0.4 degrees:
  // 2.7 MB per vehicle, first touched by every vehicle that joins).
  dir_x_.resize(kChunk);
  dir_y_.resize(kChunk);
  dir_z_.resize(kChunk);
  hits_.resize(kChunk);
  returns_.resize(kChunk);
  range_.resize(kChunk);
  noise_.resize(kChunk);
  std::size_t filled = 0;
  auto flush = [&] {
    const float* const dx = dir_x_.data();
    const float* const dy = dir_y_.data();
    const float* const dz = dir_z_.data();
    Hit* const hits = hits_.data();
    // The rays go in as arrays of one origin (no Ray per ray); the hits are trace()'s.
    scene.trace_fan(o, dx, dy, dz, filled, tfar, hits, config_.trace);
    // The returns go straight into room made for the whole chunk.
    const std::size_t at = pc.points_world.size();
    pc.points_world.resize(at + filled);
    pc.tags.resize(at + filled);
    Eigen::Vector3f* points = pc.points_world.data() + at;
    HitTag* tags = pc.tags.data() + at;
    std::size_t kept = 0;
    // Locals, not the lambda's references: the stores to points and tags could alias those, so each
    // would be reloaded for every point.
    const float ox = o.x(), oy = o.y(), oz = o.z(), lo = min_r, hi = max_r;
    if (!drops) {
      // Without dropout every return that is not the own body takes one noise draw: find them, draw
      // in that order (a loop that is the generator alone, its state in registers), then keep those in
      // range, each pass without the branches of the others (which the returns' pattern keeps
      // mispredicting).
      std::uint32_t* const returns = returns_.data();
      float* const range = range_.data();
      std::size_t m = 0;
      for (std::size_t i = 0; i < filled; ++i) {
        const Hit& h = hits[i];
        returns[m] = static_cast<std::uint32_t>(i);
        m += h.hit && !(h.tag.kind == HitKind::kVehicle && h.tag.vehicle == own);
      }
      if (noisy) {
        double* const z = noise_.data();
        rng_.ziggurat_normals(std::span<double>(z, m));
        const double sd = sigma;
        for (std::size_t k = 0; k < m; ++k) range[k] = hits[returns[k]].t + static_cast<float>(sd * z[k]);
      } else {
        for (std::size_t k = 0; k < m; ++k) range[k] = hits[returns[k]].t;
      }
      for (std::size_t k = 0; k < m; ++k) {
        const std::size_t i = returns[k];
        const float r = range[k];
        points[kept] = Eigen::Vector3f(ox + dx[i] * r, oy + dy[i] * r, oz + dz[i] * r);  // o + dir * r
        tags[kept] = hits[i].tag;
        kept += !(r < lo || r > hi);
      }
    } else {
      RngStream rng = rng_;  // a local copy for the loop (same draws, in the same order)
      for (std::size_t i = 0; i < filled; ++i) {
        const Hit& h = hits[i];
        if (!h.hit) continue;
        if (h.tag.kind == HitKind::kVehicle && h.tag.vehicle == own) continue;  // own body (beyond the mask)
        if (rng.bernoulli(dropout)) continue;
        float r = h.t;
        if (noisy) r += static_cast<float>(sigma * rng.ziggurat_normal());
        if (r < min_r || r > max_r) continue;
        points[kept] = o + Eigen::Vector3f(dx[i], dy[i], dz[i]) * r;
        tags[kept] = h.tag;
        ++kept;
      }
      rng_ = rng;
    }
    pc.points_world.resize(at + kept);
    pc.tags.resize(at + kept);
    filled = 0;
  };
  for (int c = 0; c < columns_; ++c) {
    const float cx = ch * cos_az_[c] - sh * sin_az_[c], cy = sh * cos_az_[c] + ch * sin_az_[c];
    const std::size_t base = static_cast<std::size_t>(c) * nb;
    for (std::size_t b = 0; b < nb; ++b) {
      if (self_mask_[base + b]) continue;
      dir_x_[filled] = cx * cos_el_[b];
      dir_y_[filled] = cy * cos_el_[b];
      dir_z_[filled] = sin_el_[b];
      if (++filled == kChunk) flush();
    }
  }
  if (filled > 0) flush();
}

std::vector<PointCloud> scan_all(const Scene& scene, std::span<Lidar* const> sensors, const WorldSnapshot& world,
                                 int threads) {
  std::vector<PointCloud> out;
  scan_all(scene, sensors, world, threads, out);
  return out;
}

void scan_all(const Scene& scene, std::span<Lidar* const> sensors, const WorldSnapshot& world, int threads,
              std::vector<PointCloud>& out) {
  out.resize(sensors.size());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next++; i < sensors.size(); i = next++) {
      const VehicleState* v = world.find(sensors[i]->vehicle());
      if (!v) {
        out[i] = PointCloud{};
        out[i].time = world.time;
        out[i].sensor_vehicle = sensors[i]->vehicle();
        continue;
      }
      sensors[i]->scan(scene, *v, world.time, out[i]);
    }
  };
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(sensors.size())));
  std::vector<std::thread> pool;
  for (int k = 1; k < n; ++k) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();
}

}  // namespace autocast::perception
