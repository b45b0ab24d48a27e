// LiDAR benchmark: 40 vehicles on a road grid, each with a 64-beam HDL-64E (133k rays a frame). Prints
// our scan rate (full pipeline: rays, tracing, noise, points) with and without the analytic ground, the
// rates of a raw rtcIntersect1 loop and a raw coherent rtcIntersect16 loop over the same rays on the same
// scene, their ratios, and the per-vehicle per-frame time of extraction + tracking + visibility.
//
//   build*/tools/bench/lidar [--vehicles N] [--frames F] [--threads T] [--seed S]
#include <atomic>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "perception/lidar.h"
#include "perception/objects.h"
#include "perception/scene.h"
#include "perception/spatial.h"
#include "perception/synthetic.h"
#include "perception/tracking.h"

using namespace autocast;
using namespace autocast::perception;

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// CPU seconds of the whole process / of the calling thread: robust to other jobs on a shared machine,
// where wall-clock rates swing with the load.
double process_cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
double thread_cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Timing {
  double wall_s = 1e300;  // best frame
  double cpu_s = 1e300;   // best frame, CPU seconds summed over threads
};

// Runs f(i) for i in [0, n) on `threads` threads (dynamic hand-out).
template <class F>
void parallel_for(int n, int threads, F f) {
  std::atomic<int> next{0};
  auto work = [&] {
    for (int i = next++; i < n; i = next++) f(i);
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
}

}  // namespace

int main(int argc, char** argv) {
  int vehicles = 40, frames = 3, threads = 2;
  std::uint64_t seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--vehicles")) vehicles = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--frames")) frames = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--seed")) seed = std::strtoull(argv[i + 1], nullptr, 10);
    else { std::fprintf(stderr, "unknown option %s\n", argv[i]); return 2; }
  }
  const RoadNetwork net = synthetic::grid_network(3, 80.0);
  WorldSnapshot world = synthetic::place_vehicles(net, vehicles, seed);
  auto built = Scene::build(net);
  if (!built) { std::fprintf(stderr, "%s\n", built.error().message.c_str()); return 1; }
  Scene& scene = **built;
  if (auto st = scene.update(world); !st) { std::fprintf(stderr, "%s\n", st.error().message.c_str()); return 1; }

  LidarConfig cfg;  // HDL-64E, 10 Hz, 120 m, noise 2 cm
  std::vector<Lidar> lidars, lidars_traced;
  LidarConfig traced_cfg = cfg;
  traced_cfg.trace.analytic_ground = false;
  for (const auto& v : world.vehicles) {
    lidars.push_back(Lidar::create(cfg, seed, v.id).value());
    lidars_traced.push_back(Lidar::create(traced_cfg, seed, v.id).value());
  }
  std::vector<Lidar*> ptrs, ptrs_traced;
  for (auto& l : lidars) ptrs.push_back(&l);
  for (auto& l : lidars_traced) ptrs_traced.push_back(&l);
  const int n = static_cast<int>(world.vehicles.size());
  const double rays_per_frame = static_cast<double>(lidars[0].rays_per_frame()) * n;
  std::printf("scene: %dx%d grid, %zu lanes, %zu buildings, %d vehicles; %s %d beams x %d columns = %zu rays/sensor, "
              "%.0f rays/frame; %d threads, %d frames\n",
              3, 3, net.lanes.size(), net.buildings.size(), n, cfg.model.c_str(), lidars[0].beams(), lidars[0].columns(),
              lidars[0].rays_per_frame(), rays_per_frame, threads, frames);

  // The same rays for the raw loops (generated once, outside the timing).
  std::vector<std::vector<Ray>> rays(n);
  std::vector<std::vector<Hit>> hits(n);
  for (int i = 0; i < n; ++i) {
    lidars[i].make_rays(world.vehicles[i], rays[i]);
    hits[i].resize(rays[i].size());
  }

  // Each configuration runs once per round, rounds interleaved, best frame kept (load spikes only slow).
  std::size_t points = 0;
  std::vector<PointCloud> clouds, clouds_traced;  // reused across frames, as a run loop would
  Timing ours, ours_traced, raw1, raw16;
  auto measure = [](Timing& t, auto&& frame) {
    const double w0 = now_s(), c0 = process_cpu_s();
    frame();
    t.wall_s = std::min(t.wall_s, now_s() - w0);
    t.cpu_s = std::min(t.cpu_s, process_cpu_s() - c0);
  };
  for (int f = 0; f <= frames; ++f) {
    const bool warm = f == 0;
    Timing scratch;
    measure(warm ? scratch : ours, [&] {
      scan_all(scene, ptrs, world, threads, clouds);
      points = 0;
      for (const auto& c : clouds) points += c.points_world.size();
    });
    measure(warm ? scratch : ours_traced, [&] { scan_all(scene, ptrs_traced, world, threads, clouds_traced); });
    measure(warm ? scratch : raw1, [&] {
      parallel_for(n, threads, [&](int i) { scene.trace_raw(rays[i], hits[i], TraceMode::kSingle); });
    });
    measure(warm ? scratch : raw16, [&] {
      parallel_for(n, threads, [&](int i) { scene.trace_raw(rays[i], hits[i], TraceMode::kPacket16); });
    });
  }
  std::size_t ground = 0, total = 0;
  for (int i = 0; i < n; ++i) {
    scene.trace(rays[i], hits[i], TraceOptions{TraceMode::kPacket16, false});
    for (const auto& h : hits[i]) { ground += h.hit && h.tag.kind == HitKind::kGround; ++total; }
  }
  std::printf("rays hitting the ground: %.1f%%; points per frame: %zu\n", 100.0 * ground / total, points);
  std::printf("%-46s %12s %12s %14s\n", "", "Mrays/s wall", "ms/frame", "Mrays/CPU-s");
  auto row = [&](const char* name, const Timing& t) {
    std::printf("%-46s %12.2f %12.1f %14.2f\n", name, rays_per_frame / t.wall_s / 1e6, 1e3 * t.wall_s,
                rays_per_frame / t.cpu_s / 1e6);
  };
  row("ours (packets + analytic ground, full scan)", ours);
  row("ours (packets, ground traced, full scan)", ours_traced);
  row("raw rtcIntersect1 loop", raw1);
  row("raw rtcIntersect16 coherent loop", raw16);
  auto ratio = [&](const Timing& a, const Timing& b, bool cpu) { return cpu ? b.cpu_s / a.cpu_s : b.wall_s / a.wall_s; };
  const Timing& best = raw16.cpu_s < raw1.cpu_s ? raw16 : raw1;
  std::printf("ratio ours(analytic ground) / best raw: %.2f by CPU time, %.2f by wall time (target >= 0.8, above 1)\n",
              ratio(ours, best, true), ratio(ours, best, false));
  std::printf("ratio ours(ground traced)   / best raw: %.2f by CPU time, %.2f by wall time (target >= 0.8)\n",
              ratio(ours_traced, best, true), ratio(ours_traced, best, false));
  std::printf("ratio raw packets / raw single:        %.2f by CPU time\n", ratio(raw16, raw1, true));

  // Extraction + tracking + visibility per vehicle and frame (one thread; frames + 1 frames of a static
  // world so tracks exist; visibility of every track for every other vehicle within 240 m, by the run
  // loop's rule (VisibilityConfig::extended()) with the map's buildings as occluders).
  auto map = DrivableMap::build(net, 0.25);
  if (!map) { std::fprintf(stderr, "%s\n", map.error().message.c_str()); return 1; }
  const ObjectExtractor extractor(&*map, ExtractionConfig{});
  const Tracker tracker;
  std::vector<TrackerState> states(n);
  std::vector<MapOccluder> buildings;
  for (const auto& b : net.buildings) buildings.push_back(MapOccluder{b.footprint, b.height_m});
  double t_extract = 0, t_track = 0, t_vis = 0;
  long judged = 0;
  std::size_t objects = 0;
  const int pframes = frames + 1;
  for (int f = 0; f < pframes; ++f) {
    world.time = Time::from_ms(100 * f);
    scan_all(scene, ptrs, world, threads, clouds);
    for (int i = 0; i < n; ++i) {
      double t0 = thread_cpu_s();
      const auto objs = extractor.extract(clouds[i]);
      double t1 = thread_cpu_s();
      const auto& tracks = tracker.update(states[i], objs, world.time);
      double t2 = thread_cpu_s();
      const auto known = known_boxes(tracks, world.vehicles[i], clouds[i].sensor_pose.translation().head<2>());
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        const Eigen::Vector3d sj = lidars[j].sensor_pose(world.vehicles[j]).translation();
        if ((sj.head<2>() - world.vehicles[i].pose.position()).norm() > 240) continue;
        const auto v = visibility(known, ViewerSensor{sj.head<2>(), sj.z(), lidars[j].max_range_m()}, VisibilityConfig::extended(), buildings);
        judged += static_cast<long>(v.size());
      }
      double t3 = thread_cpu_s();
      t_extract += t1 - t0;
      t_track += t2 - t1;
      t_vis += t3 - t2;
      objects += objs.size();
    }
  }
  const double per = 1e3 / (static_cast<double>(n) * pframes);
  std::printf("per vehicle per frame (thread CPU time): extraction %.3f ms + tracking %.3f ms + visibility %.3f ms = %.3f ms  "
              "(target <= 2 ms; %.1f objects/vehicle, %.0f visibility judgements/vehicle)\n",
              t_extract * per, t_track * per, t_vis * per, (t_extract + t_track + t_vis) * per,
              static_cast<double>(objects) / (n * pframes), static_cast<double>(judged) / (n * pframes));
  return 0;
}
