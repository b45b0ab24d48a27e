// A spinning multi-beam LiDAR on one vehicle: beam tables of real sensors (reference/lidar.md), mount,
// range, rotation rate and azimuth resolution, range noise and dropout from the vehicle's own RNG stream
// (run seed, "lidar", vehicle). scan() traces one full revolution against the committed Scene, treating
// the world as frozen for the 1/rotation_hz of a sweep (rolling-shutter motion is ignored).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "perception/scene.h"
#include "perception/types.h"
#include "sim/core/rng.h"
#include "sim/core/status.h"
#include "sim/core/world.h"

namespace autocast::perception {

struct LidarConfig {
  std::string model = "HDL-64E";              // HDL-64E | VLP-32C | VLP-16 | HDL-32E | custom
  std::vector<double> custom_elevations_deg;  // beam elevations when model == "custom"
  double rotation_hz = 10.0;                  // frames per second
  // Degrees between firings; 0 = the model's datasheet figure at 10 Hz, scaled by rotation_hz / 10
  // (the firing rate is fixed, so a faster spin spreads the same firings over more degrees).
  double azimuth_resolution_deg = 0.0;
  double max_range_m = 0.0;                   // 0 = the model's datasheet range
  double min_range_m = 0.5;                   // returns closer than this are discarded (sensor housing)
  double mount_above_roof_m = 0.3;            // sensor origin above the vehicle's roof
  double mount_forward_m = 0.0;               // along the body axis from the body centre
  double range_noise_m = 0.02;                // Gaussian sigma on each range (datasheet ~2 cm)
  double dropout = 0.0;                       // probability a return is lost
  TraceOptions trace;                         // packets + analytic ground by default
  bool operator==(const LidarConfig&) const = default;
};

// Elevation angles in degrees, by laser id (reference/lidar.md).
struct BeamTable {
  std::string model;
  std::vector<double> elevations_deg;
  double azimuth_resolution_deg = 0.2;  // datasheet figure at 10 Hz
  double max_range_m = 100.0;           // datasheet range
};

// The table for a model name, or an Error naming the model and the accepted names.
Expected<BeamTable> beam_table(const LidarConfig& config);
// The azimuth step between columns in degrees: the configured resolution, else the model's datasheet
// step at 10 Hz scaled by the rotation rate, rounded to a whole number of columns per revolution.
Expected<double> azimuth_step_deg(const LidarConfig& config);

class Lidar {
 public:
  // Validates the config (known model, >= 1 beam, elevations within [-90, 90], positive ranges and
  // rates, noise >= 0, dropout in [0, 1)) and seeds the stream (run_seed, "lidar", vehicle).
  static Expected<Lidar> create(const LidarConfig& config, std::uint64_t run_seed, VehicleId vehicle);

  // One revolution from `self`'s sensor pose. Rays that hit the sensor's own vehicle, fall short of
  // min_range, miss within max_range or drop out give no point. Advances the noise stream. Rays whose
  // first obstacle is the own body (found from its prototype shape, as it never moves relative to the
  // sensor) are not traced; anything intruding between the sensor and its own body is not seen.
  PointCloud scan(const Scene& scene, const VehicleState& self, Time t);
  // The same into `out`, reusing its capacity: fresh point buffers every frame cost page faults that
  // (on a VM) take longer than the tracing itself, so per-frame loops should keep their clouds.
  void scan(const Scene& scene, const VehicleState& self, Time t, PointCloud& out);
  // Takes `previous`'s scratch buffers and, when the two share a config, its own-body mask (kept
  // while the body's class and size match): a sensor that replaces another in a fleet slot then
  // neither first-touches fresh buffers nor re-casts the mask for the same vehicle type. The noise
  // stream and everything else stay this sensor's, so its scans are unchanged.
  void reuse_scratch(Lidar&& previous);
  // The rays of one revolution (map frame, unit directions), columns outer, beams inner.
  void make_rays(const VehicleState& self, std::vector<Ray>& rays) const;

  Eigen::Isometry3d sensor_pose(const VehicleState& self) const;  // sensor frame -> map frame
  int beams() const { return static_cast<int>(elevations_rad_.size()); }
  int columns() const { return columns_; }
  std::size_t rays_per_frame() const { return static_cast<std::size_t>(beams()) * columns_; }
  double max_range_m() const { return max_range_m_; }
  VehicleId vehicle() const { return vehicle_; }
  const LidarConfig& config() const { return config_; }

 private:
  Lidar(LidarConfig config, BeamTable table, std::uint64_t run_seed, VehicleId vehicle);
  void update_self_mask(const VehicleState& self);
  LidarConfig config_;
  VehicleId vehicle_;
  RngStream rng_;
  std::vector<double> elevations_rad_;
  std::vector<float> cos_el_, sin_el_;
  std::vector<float> cos_az_, sin_az_;  // per column, sensor frame
  int columns_ = 0;
  double max_range_m_ = 0.0;
  static constexpr std::size_t kChunk = 1024;  // rays traced at once (a multiple of 16)
  std::vector<float> dir_x_, dir_y_, dir_z_;  // scratch of kChunk ray directions, reused across frames
  std::vector<Hit> hits_;
  std::vector<std::uint32_t> returns_;  // of a chunk: rays whose hit is a return
  std::vector<float> range_;            // their noisy ranges
  std::vector<double> noise_;           // their standard normal draws
  std::vector<std::uint8_t> self_mask_;   // rays blocked by the own body, for self_key_'s body
  std::array<double, 4> self_key_{};      // class, length, width, height
};

// Scans every sensor against one committed scene with `threads` worker threads (each Lidar is
// touched by one thread only, so results do not depend on the thread count). sensors[i] scans
// world.find(sensors[i]->vehicle()); a sensor whose vehicle is absent yields an empty cloud.
std::vector<PointCloud> scan_all(const Scene& scene, std::span<Lidar* const> sensors, const WorldSnapshot& world,
                                 int threads);
// The same into `out` (resized to sensors.size()), reusing the clouds' buffers across frames.
void scan_all(const Scene& scene, std::span<Lidar* const> sensors, const WorldSnapshot& world, int threads,
              std::vector<PointCloud>& out);

}  // namespace autocast::perception
