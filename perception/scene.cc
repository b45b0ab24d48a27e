#include "perception/scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace autocast::perception {

std::vector<MeshBox> prototype_boxes(VehicleClass c) {
  // Proportions of the unit body; why each shape: the shadow a body casts depends on its profile.
  switch (c) {
    case VehicleClass::kCar:  // body with ground clearance, narrower cabin set back
      return {{{-0.5f, -0.5f, 0.1f}, {0.5f, 0.5f, 0.55f}}, {{-0.32f, -0.46f, 0.55f}, {0.18f, 0.46f, 1.0f}}};
    case VehicleClass::kTruck:  // tall cab in front, full-height cargo box behind
      return {{{0.27f, -0.5f, 0.08f}, {0.5f, 0.5f, 0.85f}}, {{-0.5f, -0.5f, 0.12f}, {0.25f, 0.5f, 1.0f}}};
    case VehicleClass::kBus:  // one box: the exact-geometry tests use it
      return {{{-0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 1.0f}}};
    case VehicleClass::kBicycle:  // thin frame and wheels, rider on top
      return {{{-0.5f, -0.08f, 0.0f}, {0.5f, 0.08f, 0.55f}}, {{-0.2f, -0.5f, 0.55f}, {0.1f, 0.5f, 1.0f}}};
    case VehicleClass::kPedestrian:  // legs/torso and a smaller head
      return {{{-0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 0.85f}}, {{-0.3f, -0.3f, 0.85f}, {0.3f, 0.3f, 1.0f}}};
  }
  return {{{-0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 1.0f}}};
}

namespace {

constexpr unsigned kInvalid = RTC_INVALID_GEOMETRY_ID;
constexpr int kClassCount = 5;

struct Mesh {
  std::vector<float> v;          // x, y, z triples
  std::vector<unsigned> idx;     // triangle triples
  unsigned add_vertex(double x, double y, double z) {
    v.push_back(static_cast<float>(x));
    v.push_back(static_cast<float>(y));
    v.push_back(static_cast<float>(z));
    return static_cast<unsigned>(v.size() / 3 - 1);
  }
  void tri(unsigned a, unsigned b, unsigned c) { idx.insert(idx.end(), {a, b, c}); }
  void quad(unsigned a, unsigned b, unsigned c, unsigned d) { tri(a, b, c); tri(a, c, d); }
  bool empty() const { return idx.empty(); }
};

void add_box(Mesh& m, const MeshBox& b) {
  unsigned c[8];
  for (int i = 0; i < 8; ++i)
    c[i] = m.add_vertex((i & 1) ? b.max.x() : b.min.x(), (i & 2) ? b.max.y() : b.min.y(), (i & 4) ? b.max.z() : b.min.z());
  m.quad(c[0], c[1], c[3], c[2]);  // bottom
  m.quad(c[4], c[5], c[7], c[6]);  // top
  m.quad(c[0], c[1], c[5], c[4]);  // -y
  m.quad(c[2], c[3], c[7], c[6]);  // +y
  m.quad(c[0], c[2], c[6], c[4]);  // -x
  m.quad(c[1], c[3], c[7], c[5]);  // +x
}

double signed_area(const std::vector<Eigen::Vector2d>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& u = p[i];
    const auto& w = p[(i + 1) % p.size()];
    a += u.x() * w.y() - w.x() * u.y();
  }
  return a / 2;
}

// Ear clipping of a simple polygon; returns index triples. Falls back to a fan if it gets stuck
// (self-intersecting input), which only affects roofs that no LiDAR below them sees.
std::vector<std::array<int, 3>> triangulate(const std::vector<Eigen::Vector2d>& poly) {
  std::vector<int> ring(poly.size());
  for (std::size_t i = 0; i < poly.size(); ++i) ring[i] = static_cast<int>(i);
  if (signed_area(poly) < 0) std::reverse(ring.begin(), ring.end());
  auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  };
  std::vector<std::array<int, 3>> out;
  int guard = 0;
  while (ring.size() > 3 && guard < 10000) {
    ++guard;
    bool clipped = false;
    const std::size_t n = ring.size();
    for (std::size_t i = 0; i < n; ++i) {
      const int a = ring[(i + n - 1) % n], b = ring[i], c = ring[(i + 1) % n];
      if (cross(poly[a], poly[b], poly[c]) <= 1e-12) continue;
      bool inside = false;
      for (int q : ring) {
        if (q == a || q == b || q == c) continue;
        if (cross(poly[a], poly[b], poly[q]) >= 0 && cross(poly[b], poly[c], poly[q]) >= 0 &&
            cross(poly[c], poly[a], poly[q]) >= 0) { inside = true; break; }
      }
      if (inside) continue;
      out.push_back({a, b, c});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
      break;
    }
    if (!clipped) break;
  }
  for (std::size_t i = 1; i + 1 < ring.size(); ++i) out.push_back({ring[0], ring[i], ring[i + 1]});
  return out;
}

bool finite2(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

}  // namespace

struct Scene::Impl {
  RTCDevice device = nullptr;
  RTCScene full = nullptr;       // ground + buildings + vehicles
  RTCScene obstacles = nullptr;  // buildings + vehicles (analytic-ground tracing, line of sight)
  std::array<RTCScene, kClassCount> prototypes{};
  unsigned full_ground_id = kInvalid, full_building_id = kInvalid, obst_building_id = kInvalid;
  bool flat = true;
  double ground_z = 0.0;

  struct Instance {
    RTCGeometry full_geom = nullptr, obst_geom = nullptr;
    unsigned full_id = kInvalid, obst_id = kInvalid;
    VehicleClass vclass = VehicleClass::kCar;
    bool enabled = false;
    double height_m = 0.0;
  };
  std::unordered_map<std::int32_t, Instance> instances;  // by VehicleId value
  // Instance geometry id -> vehicle, separately per top-level scene.
  std::vector<std::int32_t> full_vehicle, obst_vehicle;
  std::vector<double> obst_height;
  int enabled_count = 0;

  ~Impl() {
    for (auto& [id, inst] : instances) {
      if (inst.full_geom) rtcReleaseGeometry(inst.full_geom);
      if (inst.obst_geom) rtcReleaseGeometry(inst.obst_geom);
    }
    if (full) rtcReleaseScene(full);
    if (obstacles) rtcReleaseScene(obstacles);
    for (auto s : prototypes)
      if (s) rtcReleaseScene(s);
    if (device) rtcReleaseDevice(device);
  }

  unsigned attach_mesh(RTCScene scene, const Mesh& m) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), m.v.size() / 3));
    std::copy(m.v.begin(), m.v.end(), vb);
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), m.idx.size() / 3));
    std::copy(m.idx.begin(), m.idx.end(), ib);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    return id;
  }

  RTCGeometry make_instance(VehicleClass c) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, prototypes[static_cast<int>(c)]);
    rtcSetGeometryTimeStepCount(g, 1);
    return g;
  }

  static void set_map(std::vector<std::int32_t>& map, unsigned id, std::int32_t v) {
    if (map.size() <= id) map.resize(id + 1, -1);
    map[id] = v;
  }

  HitTag tag_of(unsigned geom, unsigned inst, bool in_full) const {
    HitTag t;
    if (inst != kInvalid) {
      const auto& map = in_full ? full_vehicle : obst_vehicle;
      t.kind = HitKind::kVehicle;
      t.vehicle = VehicleId{inst < map.size() ? map[inst] : -1};
    } else if (geom == (in_full ? full_building_id : obst_building_id)) {
      t.kind = HitKind::kBuilding;
    } else {
      t.kind = HitKind::kGround;
    }
    return t;
  }
};

Scene::Scene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Scene::~Scene() = default;

Expected<std::unique_ptr<Scene>> Scene::build(const RoadNetwork& net, const SceneConfig& config) {
  auto impl = std::make_unique<Impl>();
  // Pin Embree's kernels to AVX2 at most: it picks its ISA at run time, and AVX-512 and AVX2 kernels
  // may round hit distances differently, which would make results depend on the machine's CPU.
  const std::string device_config =
      "max_isa=avx2" + (config.build_threads > 0 ? ",threads=" + std::to_string(config.build_threads) : std::string());
  impl->device = rtcNewDevice(device_config.c_str());
  if (!impl->device) return Error{"embree: rtcNewDevice failed (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")"};

  // Ground: elevation spread of the lanes decides flat (analytic) or traced ground.
  double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
  for (const auto& lane : net.lanes) {
    if (lane.shape.size() < 2)
      return Error{"road network: lane '" + lane.id + "' has " + std::to_string(lane.shape.size()) +
                   " shape points; expected at least 2"};
    if (!(lane.width_m > 0) || !std::isfinite(lane.width_m))
      return Error{"road network: lane '" + lane.id + "' width_m=" + std::to_string(lane.width_m) + "; expected > 0"};
    for (const auto& p : lane.shape) {
      if (!p.allFinite()) return Error{"road network: lane '" + lane.id + "' has a non-finite shape point"};
      zmin = std::min(zmin, p.z());
      zmax = std::max(zmax, p.z());
    }
  }
  if (net.lanes.empty()) zmin = zmax = 0.0;
  impl->ground_z = zmin;
  impl->flat = (zmax - zmin) <= config.flat_tolerance_m;

  Mesh ground;
  {
    Eigen::Vector2d lo = net.min_xy, hi = net.max_xy;
    for (const auto& lane : net.lanes)
      for (const auto& p : lane.shape) { lo = lo.cwiseMin(p.head<2>()); hi = hi.cwiseMax(p.head<2>()); }
    lo.array() -= config.ground_margin_m;
    hi.array() += config.ground_margin_m;
    const double gz = impl->flat ? zmin : zmin - 0.02;  // below the road so elevated strips win
    const unsigned a = ground.add_vertex(lo.x(), lo.y(), gz), b = ground.add_vertex(hi.x(), lo.y(), gz),
                   c = ground.add_vertex(hi.x(), hi.y(), gz), d = ground.add_vertex(lo.x(), hi.y(), gz);
    ground.quad(a, b, c, d);
  }
  if (config.road_surface) {
    for (const auto& lane : net.lanes) {
      for (std::size_t i = 0; i + 1 < lane.shape.size(); ++i) {
        const Eigen::Vector3d p = lane.shape[i], q = lane.shape[i + 1];
        Eigen::Vector2d d = (q - p).head<2>();
        if (d.norm() < 1e-6) continue;
        d.normalize();
        const Eigen::Vector2d n(-d.y() * lane.width_m / 2, d.x() * lane.width_m / 2);
        const unsigned a = ground.add_vertex(p.x() + n.x(), p.y() + n.y(), p.z());
        const unsigned b = ground.add_vertex(p.x() - n.x(), p.y() - n.y(), p.z());
        const unsigned c = ground.add_vertex(q.x() - n.x(), q.y() - n.y(), q.z());
        const unsigned e = ground.add_vertex(q.x() + n.x(), q.y() + n.y(), q.z());
        ground.quad(a, b, c, e);
      }
    }
    for (const auto& j : net.junctions) {
      if (j.outline.size() < 3) continue;
      const auto tris = triangulate(j.outline);
      const unsigned base = static_cast<unsigned>(ground.v.size() / 3);
      for (const auto& p : j.outline) ground.add_vertex(p.x(), p.y(), zmin);
      for (const auto& t : tris) ground.tri(base + t[0], base + t[1], base + t[2]);
    }
  }

  Mesh buildings;
  for (const auto& b : net.buildings) {
    std::vector<Eigen::Vector2d> fp = b.footprint;
    if (fp.size() >= 2 && (fp.front() - fp.back()).norm() < 1e-9) fp.pop_back();  // tolerate closed rings
    if (fp.size() < 3)
      return Error{"building '" + b.id + "': footprint has " + std::to_string(fp.size()) + " vertices; expected >= 3"};
    for (const auto& p : fp)
      if (!finite2(p)) return Error{"building '" + b.id + "': footprint has a non-finite vertex"};
    if (std::abs(signed_area(fp)) < 1e-6)
      return Error{"building '" + b.id + "': footprint has zero area; expected a non-degenerate polygon"};
    if (!(b.height_m > 0) || !std::isfinite(b.height_m))
      return Error{"building '" + b.id + "': height_m=" + std::to_string(b.height_m) + "; expected > 0"};
    const double z0 = zmin - 0.5, z1 = zmin + b.height_m;  // sink the base so sloped ground meets it
    const unsigned base = static_cast<unsigned>(buildings.v.size() / 3);
    for (const auto& p : fp) {
      buildings.add_vertex(p.x(), p.y(), z0);
      buildings.add_vertex(p.x(), p.y(), z1);
    }
    const unsigned n = static_cast<unsigned>(fp.size());
    for (unsigned i = 0; i < n; ++i) {
      const unsigned k = (i + 1) % n;
      buildings.quad(base + 2 * i, base + 2 * k, base + 2 * k + 1, base + 2 * i + 1);
    }
    for (const auto& t : triangulate(fp))
      buildings.tri(base + 2 * t[0] + 1, base + 2 * t[1] + 1, base + 2 * t[2] + 1);
  }

  for (int c = 0; c < kClassCount; ++c) {
    Mesh m;
    for (const auto& b : prototype_boxes(static_cast<VehicleClass>(c))) add_box(m, b);
    RTCScene s = rtcNewScene(impl->device);
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
    impl->attach_mesh(s, m);
    rtcCommitScene(s);
    impl->prototypes[c] = s;
  }

  for (RTCScene* s : {&impl->full, &impl->obstacles}) {
    *s = rtcNewScene(impl->device);
    // Dynamic: only the top level over (unchanged) static meshes and moved instances is rebuilt per tick.
    rtcSetSceneFlags(*s, RTC_SCENE_FLAG_DYNAMIC);
    rtcSetSceneBuildQuality(*s, RTC_BUILD_QUALITY_LOW);
  }
  impl->full_ground_id = impl->attach_mesh(impl->full, ground);
  if (!buildings.empty()) {
    impl->full_building_id = impl->attach_mesh(impl->full, buildings);
    impl->obst_building_id = impl->attach_mesh(impl->obstacles, buildings);
  }
  rtcCommitScene(impl->full);
  rtcCommitScene(impl->obstacles);
  if (rtcGetDeviceError(impl->device) != RTC_ERROR_NONE) return Error{"embree: scene build failed"};
  return std::unique_ptr<Scene>(new Scene(std::move(impl)));
}

bool Scene::flat_ground() const { return impl_->flat; }
double Scene::ground_z_m() const { return impl_->ground_z; }
int Scene::vehicle_count() const { return impl_->enabled_count; }

Status Scene::update(const WorldSnapshot& world) {
  Impl& m = *impl_;
  std::unordered_set<std::int32_t> seen;
  for (const auto& v : world.vehicles) {
    if (!(v.length_m > 0 && v.width_m > 0 && v.height_m > 0) || !std::isfinite(v.length_m + v.width_m + v.height_m))
      return Error{"vehicle '" + v.name + "': dimensions " + std::to_string(v.length_m) + " x " +
                   std::to_string(v.width_m) + " x " + std::to_string(v.height_m) + " m; expected positive"};
    if (!std::isfinite(v.pose.x_m + v.pose.y_m + v.pose.heading_rad + v.z_m))
      return Error{"vehicle '" + v.name + "': non-finite pose"};
    seen.insert(v.id.value);
    auto& inst = m.instances[v.id.value];
    if (inst.full_geom && inst.vclass != v.vclass) {  // class changed: rebuild the instances
      rtcDetachGeometry(m.full, inst.full_id);
      rtcDetachGeometry(m.obstacles, inst.obst_id);
      rtcReleaseGeometry(inst.full_geom);
      rtcReleaseGeometry(inst.obst_geom);
      inst = Impl::Instance{};
    }
    if (!inst.full_geom) {
      inst.vclass = v.vclass;
      inst.full_geom = m.make_instance(v.vclass);
      inst.obst_geom = m.make_instance(v.vclass);
      inst.full_id = rtcAttachGeometry(m.full, inst.full_geom);
      inst.obst_id = rtcAttachGeometry(m.obstacles, inst.obst_geom);
      Impl::set_map(m.full_vehicle, inst.full_id, v.id.value);
      Impl::set_map(m.obst_vehicle, inst.obst_id, v.id.value);
      inst.enabled = true;
    } else if (!inst.enabled) {
      rtcEnableGeometry(inst.full_geom);
      rtcEnableGeometry(inst.obst_geom);
      inst.enabled = true;
    }
    inst.height_m = v.height_m;
    if (m.obst_height.size() <= inst.obst_id) m.obst_height.resize(inst.obst_id + 1, 0.0);
    m.obst_height[inst.obst_id] = v.height_m;
    // Column-major 3x4: rotation about z times scale (L, W, H), then translation to the body centre.
    const float c = static_cast<float>(std::cos(v.pose.heading_rad)), s = static_cast<float>(std::sin(v.pose.heading_rad));
    const float L = static_cast<float>(v.length_m), W = static_cast<float>(v.width_m), H = static_cast<float>(v.height_m);
    const float xfm[12] = {c * L, s * L, 0, -s * W, c * W, 0, 0, 0, H,
                           static_cast<float>(v.pose.x_m), static_cast<float>(v.pose.y_m), static_cast<float>(v.z_m)};
    for (RTCGeometry g : {inst.full_geom, inst.obst_geom}) {
      rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
      rtcCommitGeometry(g);
    }
  }
  int enabled = 0;
  for (auto& [id, inst] : m.instances) {
    if (!seen.count(id) && inst.enabled) {
      rtcDisableGeometry(inst.full_geom);
      rtcDisableGeometry(inst.obst_geom);
      rtcCommitGeometry(inst.full_geom);
      rtcCommitGeometry(inst.obst_geom);
      inst.enabled = false;
    }
    enabled += inst.enabled ? 1 : 0;
  }
  m.enabled_count = enabled;
  rtcCommitScene(m.full);
  rtcCommitScene(m.obstacles);
  if (rtcGetDeviceError(m.device) != RTC_ERROR_NONE) return Error{"embree: scene commit failed"};
  return ok_status();
}

namespace {

void load_packet(RTCRayHit16& p, int* valid, std::span<const Ray> rays, std::size_t base, std::size_t n,
                 const float* tfar_override) {
  for (std::size_t k = 0; k < 16; ++k) {
    if (k < n) {
      const Ray& r = rays[base + k];
      p.ray.org_x[k] = r.origin.x(); p.ray.org_y[k] = r.origin.y(); p.ray.org_z[k] = r.origin.z();
      p.ray.dir_x[k] = r.dir.x(); p.ray.dir_y[k] = r.dir.y(); p.ray.dir_z[k] = r.dir.z();
      p.ray.tnear[k] = r.tnear;
      p.ray.tfar[k] = tfar_override ? tfar_override[k] : r.tfar;
      valid[k] = -1;
    } else {
      valid[k] = 0;
      p.ray.tnear[k] = 0; p.ray.tfar[k] = -1;
    }
    p.ray.time[k] = 0;
    p.ray.mask[k] = 0xFFFFFFFFu;
    p.ray.id[k] = static_cast<unsigned>(k);
    p.ray.flags[k] = 0;
    p.hit.geomID[k] = kInvalid;
    p.hit.instID[0][k] = kInvalid;
  }
}

void load_single(RTCRayHit& rh, const Ray& r, float tfar) {
  rh.ray.org_x = r.origin.x(); rh.ray.org_y = r.origin.y(); rh.ray.org_z = r.origin.z();
  rh.ray.dir_x = r.dir.x(); rh.ray.dir_y = r.dir.y(); rh.ray.dir_z = r.dir.z();
  rh.ray.tnear = r.tnear; rh.ray.tfar = tfar;
  rh.ray.time = 0; rh.ray.mask = 0xFFFFFFFFu; rh.ray.id = 0; rh.ray.flags = 0;
  rh.hit.geomID = kInvalid;
  rh.hit.instID[0] = kInvalid;
}

}  // namespace

void Scene::trace(std::span<const Ray> rays, std::span<Hit> hits, const TraceOptions& options) const {
  AC_CHECK_EQ(rays.size(), hits.size());
  const Impl& m = *impl_;
  const bool analytic = options.analytic_ground && m.flat;
  RTCScene scene = analytic ? m.obstacles : m.full;
  const float gz = static_cast<float>(m.ground_z);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  if (options.mode == TraceMode::kPacket16) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;

  // The analytic ground hit t_g of ray r, or +inf when it does not reach z = gz within tfar.
  auto ground_t = [&](const Ray& r) {
    if (!analytic || !(r.dir.z() < 0)) return std::numeric_limits<float>::infinity();
    const float t = (gz - r.origin.z()) / r.dir.z();
    return (t >= r.tnear && t <= r.tfar) ? t : std::numeric_limits<float>::infinity();
  };

  if (options.mode == TraceMode::kSingle) {
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const float tg = ground_t(rays[i]);
      RTCRayHit rh;
      load_single(rh, rays[i], std::min(rays[i].tfar, tg));
      rtcIntersect1(scene, &ctx, &rh);
      Hit& h = hits[i];
      if (rh.hit.geomID != kInvalid) {
        h.hit = true; h.t = rh.ray.tfar; h.tag = m.tag_of(rh.hit.geomID, rh.hit.instID[0], !analytic);
      } else if (tg < std::numeric_limits<float>::infinity()) {
        h.hit = true; h.t = tg; h.tag = HitTag{};
      } else {
        h = Hit{};
      }
    }
    return;
  }

  alignas(64) RTCRayHit16 p;
  alignas(64) int valid[16];
  float tg[16];
  for (std::size_t base = 0; base < rays.size(); base += 16) {
    const std::size_t n = std::min<std::size_t>(16, rays.size() - base);
    for (std::size_t k = 0; k < n; ++k) tg[k] = ground_t(rays[base + k]);
    float tfar[16];
    for (std::size_t k = 0; k < 16; ++k) tfar[k] = k < n ? std::min(rays[base + k].tfar, tg[k]) : -1.0f;
    load_packet(p, valid, rays, base, n, tfar);
    rtcIntersect16(valid, scene, &ctx, &p);
    for (std::size_t k = 0; k < n; ++k) {
      Hit& h = hits[base + k];
      if (p.hit.geomID[k] != kInvalid) {
        h.hit = true; h.t = p.ray.tfar[k]; h.tag = m.tag_of(p.hit.geomID[k], p.hit.instID[0][k], !analytic);
      } else if (tg[k] < std::numeric_limits<float>::infinity()) {
        h.hit = true; h.t = tg[k]; h.tag = HitTag{};
      } else {
        h = Hit{};
      }
    }
  }
}

void Scene::trace_fan(const Eigen::Vector3f& origin, const float* dx, const float* dy, const float* dz, std::size_t n,
                      float tfar, Hit* hits, const TraceOptions& options) const {
  if (options.mode != TraceMode::kPacket16) {
    std::vector<Ray> rays(n);
    for (std::size_t i = 0; i < n; ++i) rays[i] = Ray{origin, Eigen::Vector3f(dx[i], dy[i], dz[i]), 0.0f, tfar};
    trace(rays, std::span<Hit>(hits, n), options);
    return;
  }
  const Impl& m = *impl_;
  const bool analytic = options.analytic_ground && m.flat;
  RTCScene scene = analytic ? m.obstacles : m.full;
  const float gz = static_cast<float>(m.ground_z);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  // Embree reads the ray and writes only tfar and the hit, so the fields below stay as set here.
  alignas(64) RTCRayHit16 p;
  alignas(64) int valid[16];
  for (int k = 0; k < 16; ++k) {
    p.ray.org_x[k] = origin.x(); p.ray.org_y[k] = origin.y(); p.ray.org_z[k] = origin.z();
    p.ray.tnear[k] = 0.0f;
    p.ray.time[k] = 0.0f;
    p.ray.mask[k] = 0xFFFFFFFFu;
    p.ray.id[k] = static_cast<unsigned>(k);
    p.ray.flags[k] = 0;
  }
  // As trace()'s ground_t: the ground's t where the ray reaches z = gz within [0, tfar], else +inf.
  const float oz = origin.z();
  alignas(64) float tg[16];
  for (std::size_t base = 0; base < n; base += 16) {
    const std::size_t c = std::min<std::size_t>(16, n - base);
    if (c == 16) {
      std::copy_n(dx + base, 16, p.ray.dir_x);
      std::copy_n(dy + base, 16, p.ray.dir_y);
      std::copy_n(dz + base, 16, p.ray.dir_z);
      for (int k = 0; k < 16; ++k) {
        const float d = p.ray.dir_z[k];
        const float t = (gz - oz) / d;
        tg[k] = (analytic && d < 0 && t >= 0.0f && t <= tfar) ? t : kInf;
        p.ray.tfar[k] = std::min(tfar, tg[k]);
        valid[k] = -1;
        p.hit.geomID[k] = kInvalid;
        p.hit.instID[0][k] = kInvalid;
      }
    } else {
      for (std::size_t k = 0; k < 16; ++k) {
        if (k < c) {
          p.ray.dir_x[k] = dx[base + k]; p.ray.dir_y[k] = dy[base + k]; p.ray.dir_z[k] = dz[base + k];
          const float d = p.ray.dir_z[k];
          const float t = (gz - oz) / d;
          tg[k] = (analytic && d < 0 && t >= 0.0f && t <= tfar) ? t : kInf;
          p.ray.tfar[k] = std::min(tfar, tg[k]);
          valid[k] = -1;
        } else {
          valid[k] = 0;
          p.ray.tfar[k] = -1.0f;
          tg[k] = kInf;
        }
        p.hit.geomID[k] = kInvalid;
        p.hit.instID[0][k] = kInvalid;
      }
    }
    rtcIntersect16(valid, scene, &ctx, &p);
    for (std::size_t k = 0; k < c; ++k) {
      Hit& h = hits[base + k];
      if (p.hit.geomID[k] != kInvalid) {
        h.hit = true; h.t = p.ray.tfar[k]; h.tag = m.tag_of(p.hit.geomID[k], p.hit.instID[0][k], !analytic);
      } else if (tg[k] < kInf) {
        h.hit = true; h.t = tg[k]; h.tag = HitTag{};
      } else {
        h = Hit{};
      }
    }
  }
}

void Scene::trace_raw(std::span<const Ray> rays, std::span<Hit> hits, TraceMode mode) const {
  AC_CHECK_EQ(rays.size(), hits.size());
  const Impl& m = *impl_;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  if (mode == TraceMode::kSingle) {
    for (std::size_t i = 0; i < rays.size(); ++i) {
      RTCRayHit rh;
      load_single(rh, rays[i], rays[i].tfar);
      rtcIntersect1(m.full, &ctx, &rh);
      hits[i].hit = rh.hit.geomID != kInvalid;
      hits[i].t = rh.ray.tfar;
      hits[i].tag.vehicle = VehicleId{static_cast<std::int32_t>(rh.hit.instID[0])};
    }
    return;
  }
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 p;
  alignas(64) int valid[16];
  for (std::size_t base = 0; base < rays.size(); base += 16) {
    const std::size_t n = std::min<std::size_t>(16, rays.size() - base);
    load_packet(p, valid, rays, base, n, nullptr);
    rtcIntersect16(valid, m.full, &ctx, &p);
    for (std::size_t k = 0; k < n; ++k) {
      hits[base + k].hit = p.hit.geomID[k] != kInvalid;
      hits[base + k].t = p.ray.tfar[k];
      hits[base + k].tag.vehicle = VehicleId{static_cast<std::int32_t>(p.hit.instID[0][k])};
    }
  }
}

Hit Scene::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& unit_dir, double max_range_m) const {
  Ray r;
  r.origin = origin.cast<float>();
  r.dir = unit_dir.cast<float>();
  r.tfar = static_cast<float>(max_range_m);
  Hit h;
  trace(std::span<const Ray>(&r, 1), std::span<Hit>(&h, 1), TraceOptions{TraceMode::kSingle, false});
  return h;
}

LineOfSight Scene::query(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const Impl& m = *impl_;
  LineOfSight out;
  const Eigen::Vector3d d = b - a;
  const double len = d.norm();
  if (len <= 0) return out;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  std::unordered_set<unsigned> crossed;
  float tnear = 0.0f;
  for (int iter = 0; iter < 256; ++iter) {
    RTCRayHit rh;
    Ray r;
    r.origin = a.cast<float>();
    r.dir = d.cast<float>();
    r.tnear = tnear;
    load_single(rh, r, 1.0f);
    rtcIntersect1(m.obstacles, &ctx, &rh);
    if (rh.hit.geomID == kInvalid) break;
    if (rh.hit.instID[0] == kInvalid) {  // a building
      out.obstruction = LinkObstruction::kBuilding;
      return out;
    }
    const unsigned inst = rh.hit.instID[0];
    if (crossed.insert(inst).second) {
      out.obstruction = LinkObstruction::kVehicle;
      out.vehicle_blockers += 1;
      out.blocker_height_m = std::max(out.blocker_height_m, inst < m.obst_height.size() ? m.obst_height[inst] : 0.0);
    }
    tnear = rh.ray.tfar + static_cast<float>(1e-4 / len);  // step past this face
  }
  return out;
}

}  // namespace autocast::perception
