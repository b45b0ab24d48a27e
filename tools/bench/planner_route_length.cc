// Planner cost per tick against route length (issue 37): a planner and controller (closed loop) drive
// 1 km and 10 km straight two-lane roads at 25 m/s, overtaking a parked truck every 400 m (and, in
// the _free cases, on an empty road), planning every 0.1 s, for the same 30 s on both. The 1 km route fits a window, so it plans
// on the whole route's grid as before; the 10 km one gets the grid window that moves with the ego.
// For contrast the 10 km route is also driven on one whole-route grid (what the planner built before:
// 1.6 million cells here, fitting the old limit only because the road is straight and axis-aligned).
// A 100 km free road shows the window's cost does not grow further. Times are the thread's CPU
// time (the machine may be shared). Prints one line per case:
// set-up (Planner::create), mean, p99 and max ms per tick, grid cells, rebuilds; then the ratios.
//   build/tools/bench/planner_route_length [--seconds 30] [--lidar_m 100]
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "planner/controller.h"
#include "planner/planner.h"
#include "planner/test/fixtures.h"

using namespace autocast;
using namespace autocast::planner;

namespace {

// The thread's CPU time in ms: on a shared machine, wall time per tick counts the waits for a core.
double cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

struct Result {
  double setup_ms = 0, mean_ms = 0, p99_ms = 0, max_ms = 0;
  long long cells = 0;
  int rebuilds = 0;
  double end_x = 0;
};

Result drive(const RoadNetwork& net, double seconds, double lidar_m, bool whole_grid, bool trucks) {
  PlannerParams pp;
  pp.speed.target_speed_mps = 25.0;
  pp.sensor_range_m = lidar_m;
  const ReferencePath route = *ReferencePath::from_lanes(net, {"E0_0"});
  const double t_setup = cpu_ms();
  Planner planner = [&] {
    if (!whole_grid) return *Planner::create(net, route, pp);
    DrivableGrid g = *DrivableGrid::from_network(net, net.min_xy - Eigen::Vector2d(20, 20), net.max_xy + Eigen::Vector2d(20, 20),
                                                 pp.cell_m, 100'000'000);
    g.keep_off_road_edge(pp.obstacles.ego_half_width_m - pp.road_overhang_m);
    return Planner(std::move(g), route, pp);
  }();
  Result r;
  r.setup_ms = cpu_ms() - t_setup;
  const Controller controller;
  ControllerState state;
  state.pose = Pose2{20, -1.6, 0};
  state.speed_mps = 25.0;
  std::vector<double> ms;
  const Time dt = Time::from_ms(100);
  for (Time now = Time::from_ms(0); now.seconds() < seconds; now = now + dt) {
    const double x = state.pose.x_m;
    std::vector<perception::Track> tracks;  // the trucks within the LiDAR's range
    for (double t = 400; trucks && t < net.max_xy.x(); t += 400)
      if (std::abs(t - x) < lidar_m) tracks.push_back(testing::make_track(static_cast<int>(t), {t, -1.6}, 12, 2.5, 0, {0, 0}, now));
    const EgoState ego{VehicleId{0}, state.pose, state.speed_mps, 4.5, 1.8};
    const double t0 = cpu_ms();
    const Plan plan = planner.plan(now, ego, tracks, {});
    ms.push_back(cpu_ms() - t0);
    r.cells = std::max<long long>(r.cells, 1LL * planner.grid().nx() * planner.grid().ny());
    for (int k = 0; k < 2; ++k) state = controller.step(state, plan.trajectory, 0.05);
  }
  for (double m : ms) r.mean_ms += m / static_cast<double>(ms.size());
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  r.p99_ms = sorted[static_cast<std::size_t>(0.99 * static_cast<double>(sorted.size() - 1))];
  r.max_ms = sorted.back();
  r.rebuilds = planner.grid_rebuilds();
  r.end_x = state.pose.x_m;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 30, lidar_m = 100;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--seconds")) seconds = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--lidar_m")) lidar_m = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "planner_route_length: unknown option %s (expected --seconds S, --lidar_m M)\n", argv[i]);
      return 2;
    }
  }
  struct Case {
    const char* name;
    double length_m;
    bool whole, trucks;
  };
  const Case cases[] = {{"1km", 1000, false, true},           {"10km_window", 10000, false, true},
                        {"10km_whole_grid", 10000, true, true}, {"1km_free", 1000, false, false},
                        {"10km_free_window", 10000, false, false}, {"100km_free_window", 100000, false, false}};
  double base = 0, window = 0, base_free = 0, window_free = 0, window_100 = 0;
  for (const Case& c : cases) {
    RoadNetwork net = testing::two_lane_road(c.length_m);
    const Result r = drive(net, seconds, lidar_m, c.whole, c.trucks);
    std::printf("planner_route_length %-16s route %5.0f m: set-up %.1f ms, %.3f ms/tick mean, p99 %.3f, max %.3f; grid up to %lld cells, %d rebuilds"
                " (%.0f s, ego at x = %.0f m)\n",
                c.name, c.length_m, r.setup_ms, r.mean_ms, r.p99_ms, r.max_ms, r.cells, r.rebuilds, seconds, r.end_x);
    if (c.length_m == 1000) (c.trucks ? base : base_free) = r.mean_ms;
    if (c.length_m == 10000 && !c.whole) (c.trucks ? window : window_free) = r.mean_ms;
    if (c.length_m == 100000) window_100 = r.mean_ms;
  }
  std::printf("planner_route_length ratio 10km_window / 1km = %.2f (overtaking trucks), %.2f (free road); 100 km / 10 km (free) = %.2f\n",
              window / base, window_free / base_free, window_100 / window_free);
  return 0;
}
