// Planner benchmark: planning time per agent per tick (grid obstacles + A* + speed profile +
// conflict prediction) on scenario-sized synthetic maps: a 200 m x 30 m two-lane road (overtaking a
// parked truck with an oncoming car; both lanes blocked; free road) and a 60 m x 60 m four-way intersection (unprotected
// left turn with an opposite truck and a crossing collider). Target: <= 5 ms per plan.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "planner/planner.h"
#include "planner/test/fixtures.h"

namespace {

using namespace autocast;
using namespace autocast::planner;

RoadNetwork straight_road() {
  RoadNetwork net = testing::two_lane_road(200);
  net.min_xy = {0, -15};
  net.max_xy = {200, 15};
  return net;
}

RoadNetwork four_way() { return testing::four_way(); }

perception::Track track(int id, Eigen::Vector2d c, double len, double wid, double heading, Eigen::Vector2d v) {
  perception::Track t;
  t.id = TrackId{id};
  t.box = OrientedBox2{c, len, wid, heading};
  t.velocity_mps = v;
  t.heading_rad = heading;
  t.hits = 5;
  return t;
}

struct Case {
  const char* name;
  Planner planner;
  EgoState ego;
  std::vector<perception::Track> tracks;
  std::vector<ReceivedTrajectory> received;
};

std::vector<Case> make_cases() {
  std::vector<Case> cases;
  const PlannerParams params;
  {
    const RoadNetwork net = straight_road();
    auto road = *DrivableGrid::from_network(net, {0, -15}, {200, 15}, params.cell_m);
    auto ref = *ReferencePath::from_lanes(net, {"E0_0"});
    // Ego stopped 14 m behind a parked truck; oncoming car 60 m beyond it; a received trajectory.
    Case c{"road_overtake", Planner(road, ref, params), EgoState{VehicleId{0}, Pose2{20, -1.6, 0}, 3.0, 4.5, 1.8},
           {track(1, {40, -1.6}, 12, 2.5, 0, {0, 0}), track(2, {100, 1.6}, 4.5, 1.8, autocast::kPi, {-8.3, 0})}, {}};
    ReceivedTrajectory r;
    r.sender = VehicleId{5};
    for (int k = 0; k <= 60; ++k) r.trajectory.waypoints.push_back({Pose2{150 - k * 0.83, 1.6, autocast::kPi}, Time::from_ms(100 * k), 8.3});
    c.received.push_back(r);
    cases.push_back(std::move(c));
    // Deadlock geometry: the oncoming car has stopped beside the truck, no way through. The search
    // exhausts its reachable states (worst case) and returns the partial path.
    cases.push_back(Case{"road_blocked_worst", Planner(road, ref, params),
                         EgoState{VehicleId{0}, Pose2{20, -1.6, 0}, 2.0, 4.5, 1.8},
                         {track(1, {40, -1.6}, 12, 2.5, 0, {0, 0}), track(2, {42, 1.6}, 4.5, 1.8, autocast::kPi, {0, 0})},
                         {}});
    cases.push_back(Case{"road_free_11mps", Planner(road, ref, params),
                         EgoState{VehicleId{0}, Pose2{20, -1.6, 0}, 11.1, 4.5, 1.8}, {}, {}});
  }
  {
    const RoadNetwork net = four_way();
    auto road = *DrivableGrid::from_network(net, {-30, -30}, {30, 30}, params.cell_m);
    // Ego from the south turning left to the west: S_in -> (junction lane, inserted) -> W_out.
    auto ref = *ReferencePath::from_lanes(net, {"S_in_0", "W_out_0"});
    Case c{"junction_left_turn", Planner(road, ref, params),
           EgoState{VehicleId{0}, Pose2{1.6, -20, autocast::kPi / 2}, 6.0, 4.5, 1.8},
           {track(1, {-1.6, 9}, 8, 2.5, -autocast::kPi / 2, {0, 0}),             // opposite truck waiting to turn
            track(2, {-1.6, 25}, 4.5, 1.8, -autocast::kPi / 2, {0, -8.3}),       // collider going straight south
            track(3, {-20, -1.6}, 4.5, 1.8, 0, {0, 0}),                          // queued car on the west arm
            track(4, {15, 1.6}, 4.5, 1.8, autocast::kPi, {-5, 0})},              // car leaving westward... from east
           {}};
    cases.push_back(std::move(c));
  }
  return cases;
}

void BM_Plan(benchmark::State& state) {
  auto cases = make_cases();
  Case& c = cases[static_cast<std::size_t>(state.range(0))];
  state.SetLabel(c.name);
  Time now = Time::from_seconds(1);
  for (auto _ : state) {
    Plan p = c.planner.plan(now, c.ego, c.tracks, c.received);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_Plan)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  // Summary first: mean wall time per plan over 200 plans per case (what the 5 ms target refers to).
  auto cases = make_cases();
  for (auto& c : cases) {
    Plan p;
    const auto t0 = std::chrono::steady_clock::now();
    const int n = 200;
    for (int i = 0; i < n; ++i) p = c.planner.plan(Time::from_seconds(1), c.ego, c.tracks, c.received);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / n;
    std::printf("planner %-20s %6.3f ms/plan  (found=%d expansions=%d oncoming=%d conflict=%d waypoints=%zu)  target <= 5 ms: %s\n",
                c.name, ms, p.path.found, p.path.expansions, p.path.uses_oncoming, p.conflict.has_value(),
                p.trajectory.waypoints.size(), ms <= 5.0 ? "ok" : "MISSED");
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
