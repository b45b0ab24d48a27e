// The ray-tracing scene every sensor of one tick shares: road surface and ground, extruded buildings
// (static, built once) and one instance per vehicle of its class's prototype mesh (transforms updated and
// the top level committed once per tick by update()). Embree stays inside scene.cc; this header only
// speaks in Eigen and our own ray/hit values.
//
// Threading: trace(), intersect() and query() are const and may run concurrently from many threads on
// one committed scene. update() must never overlap them (Embree 3 forbids commits while tracing).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "perception/types.h"
#include "sim/core/line_of_sight.h"
#include "sim/core/road_network.h"
#include "sim/core/status.h"
#include "sim/core/world.h"

namespace autocast::perception {

struct SceneConfig {
  double ground_margin_m = 300.0;     // the ground plane extends this far beyond the network's bounding box
  double flat_tolerance_m = 0.05;     // lanes whose z spread is below this are a flat ground (analytic)
  bool road_surface = true;           // triangulated lane strips and junction polygons (elevation kept)
  // Embree's build threads (0: every core). Embree caps the process's oneTBB parallelism at this
  // number, so a run gives its own thread count; with 1 the builds stay on the calling thread and no
  // idle Embree workers spin beside a sweep's other workers.
  int build_threads = 0;
  bool operator==(const SceneConfig&) const = default;
};

// One ray in the map frame. dir need not be unit length; t is in units of |dir|.
struct Ray {
  Eigen::Vector3f origin{0, 0, 0};
  Eigen::Vector3f dir{1, 0, 0};
  float tnear = 0.0f;
  float tfar = 1e30f;
};

struct Hit {
  bool hit = false;
  float t = 0.0f;       // parameter along the ray (distance when dir is unit)
  HitTag tag;
};

enum class TraceMode {
  kSingle,      // rtcIntersect1 per ray (incoherent context)
  kPacket16,    // rtcIntersect16 packets with RTC_INTERSECT_CONTEXT_FLAG_COHERENT
};

struct TraceOptions {
  TraceMode mode = TraceMode::kPacket16;
  // Intersect the flat ground analytically (z = ground_z) and trace only buildings and vehicles with
  // tfar clipped at the ground hit. Ignored (ground traced) when the ground is not flat.
  bool analytic_ground = true;
  bool operator==(const TraceOptions&) const = default;
};

class Scene final : public LineOfSightQuery {
 public:
  // Builds the static part. Errors name the offending building/lane and what was expected
  // (at least 3 finite, non-degenerate footprint vertices, positive height; lanes with >= 2 points).
  static Expected<std::unique_ptr<Scene>> build(const RoadNetwork& net, const SceneConfig& config = {});
  ~Scene() override;
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  // Places every vehicle of the snapshot (creating, moving, disabling instances) and commits once.
  // Errors on non-positive or non-finite vehicle dimensions or poses.
  Status update(const WorldSnapshot& world);

  bool flat_ground() const;
  double ground_z_m() const;   // the flat ground's elevation (lowest lane z when not flat)
  int vehicle_count() const;   // instances enabled by the last update

  // Traces rays; hits[i] receives the closest hit of rays[i]. Thread-safe on a committed scene.
  void trace(std::span<const Ray> rays, std::span<Hit> hits, const TraceOptions& options = {}) const;
  Hit intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& unit_dir, double max_range_m) const;
  // n rays from one origin with directions (dx[i], dy[i], dz[i]), tnear 0 and one tfar: a LiDAR
  // chunk. The hits trace() gives for those rays (the same packets of 16 in order, the same
  // arithmetic), without a Ray per ray: the packets are filled from the arrays, and what does not
  // change between packets (origin, masks, ids) is written once.
  void trace_fan(const Eigen::Vector3f& origin, const float* dx, const float* dy, const float* dz, std::size_t n, float tfar,
                 Hit* hits, const TraceOptions& options = {}) const;

  // Benchmark baselines: raw Embree loops over the full scene (ground traced), no bookkeeping beyond
  // copying t and ids back. mode picks rtcIntersect1 or coherent rtcIntersect16.
  void trace_raw(std::span<const Ray> rays, std::span<Hit> hits, TraceMode mode) const;

  // LineOfSightQuery: buildings and vehicles crossed by the segment a-b (the ground is ignored).
  LineOfSight query(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const override;

  struct Impl;

 private:
  explicit Scene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Unit prototype meshes per class, body frame: x in [-0.5, 0.5] (forward), y in [-0.5, 0.5], z in [0, 1];
// scaled by the vehicle's length, width, height. Exposed for tests and rendering.
struct MeshBox {
  Eigen::Vector3f min;
  Eigen::Vector3f max;
};
std::vector<MeshBox> prototype_boxes(VehicleClass c);

}  // namespace autocast::perception
