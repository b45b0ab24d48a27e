#include "tools/studies/generator.h"

#include <gtest/gtest.h>

#include "scheduler/algorithms.h"
#include "scheduler/evaluate.h"

namespace autocast::scheduler {
namespace {

TEST(Generator, DeterministicAndValid) {
  const IntersectionConfig cfg;
  auto a = generate_intersection(cfg, 20, 7), b = generate_intersection(cfg, 20, 7), c = generate_intersection(cfg, 20, 8);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->problem, b->problem);
  EXPECT_NE(a->problem, c->problem);
  EXPECT_TRUE(a->problem.validate().ok());
  EXPECT_EQ(a->problem.num_vehicles(), 20);
  EXPECT_EQ(a->pedestrians, 4);
  EXPECT_EQ(a->problem.frames.size(), 4u);
  EXPECT_EQ(a->problem.frames[0].capacity_bytes, 22500);
}

TEST(Generator, SizesAndRewardsFollowTheModel) {
  const IntersectionConfig cfg;
  auto g = generate_intersection(cfg, 40, 3);
  ASSERT_TRUE(g.ok());
  const SchedulingProblem& p = g->problem;
  ASSERT_GT(p.num_objects(), 40);
  for (const SchedObject& o : p.objects) {
    EXPECT_EQ(o.size_bytes % cfg.bytes_per_point, 0);
    EXPECT_GE(o.size_bytes, cfg.min_points * cfg.bytes_per_point);
    EXPECT_LE(o.size_bytes, cfg.max_points * cfg.bytes_per_point);
    for (const Interest& in : o.interests) EXPECT_EQ(in.reward, 1.0);  // boolean (1 - v) r
  }
  EXPECT_GT(g->relevant_objects, 0);
  EXPECT_LT(g->relevant_objects, p.num_objects());  // most seen objects are visible to or irrelevant for others
  for (int i = 0; i < p.num_vehicles(); ++i) {
    for (int j = 0; j < p.num_vehicles(); ++j) {
      if (i != j) { EXPECT_GT(p.p_ij(i, j), 0.5); }  // the 100 m domain is well inside p_d50 = 150 m
    }
  }
}

TEST(Generator, SetParam) {
  IntersectionConfig cfg;
  EXPECT_TRUE(set_generator_param(cfg, "frames", "2").ok());
  EXPECT_EQ(cfg.frames, 2);
  EXPECT_TRUE(set_generator_param(cfg, "p_d50_m", "80.5").ok());
  EXPECT_EQ(cfg.p_d50_m, 80.5);
  const Status unknown = set_generator_param(cfg, "bogus", "1");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("unknown generator key 'bogus'"), std::string::npos);
  EXPECT_FALSE(set_generator_param(cfg, "frames", "2.5").ok());
  EXPECT_FALSE(set_generator_param(cfg, "frames", "0").ok());
  EXPECT_FALSE(set_generator_param(cfg, "lane_width_m", "wide").ok());
  EXPECT_FALSE(generate_intersection(cfg, 0, 1).ok());
}

TEST(Generator, ProblemFromSnapshot) {
  // A drives east towards a stopped car C hidden behind a stopped truck; B, coming from the south,
  // sees C. So B (and the truck) should offer C to A, and A cannot report C itself.
  WorldSnapshot w;
  auto add = [&](int id, VehicleClass c, double x, double y, double heading, double speed, double len, double wid) {
    VehicleState v;
    v.id = VehicleId{id};
    v.vclass = c;
    v.pose = Pose2{x, y, heading};
    v.speed_mps = speed;
    v.length_m = len;
    v.width_m = wid;
    w.vehicles.push_back(v);
  };
  add(10, VehicleClass::kCar, -30, 0, 0.0, 10.0, 4.6, 1.9);           // A
  add(11, VehicleClass::kTruck, -20, 0, 0.0, 0.0, 8.5, 2.5);          // the occluding truck
  add(12, VehicleClass::kCar, 0, -25, kPi / 2, 10.0, 4.6, 1.9);       // B
  add(13, VehicleClass::kCar, -5, 0, 0.0, 0.0, 4.6, 1.9);             // C, stopped in A's path
  add(14, VehicleClass::kPedestrian, 20, 20, kPi / 2, 1.3, 0.6, 0.6);  // object only
  add(15, VehicleClass::kCar, 400, 400, 0.0, 10.0, 4.6, 1.9);         // outside the domain: object only
  const IntersectionConfig cfg;
  auto g = problem_from_snapshot(w, {}, cfg);
  ASSERT_TRUE(g.ok()) << g.error().message;
  const SchedulingProblem& p = g->problem;
  ASSERT_EQ(p.num_vehicles(), 4);
  EXPECT_EQ(p.vehicles, (std::vector<VehicleId>{VehicleId{10}, VehicleId{11}, VehicleId{12}, VehicleId{13}}));
  EXPECT_EQ(g->pedestrians, 1);
  EXPECT_EQ(g->trucks, 1);
  EXPECT_TRUE(p.validate().ok());
  bool b_offers_c_to_a = false;
  for (const SchedObject& o : p.objects) {
    EXPECT_FALSE(o.owner == 0 && o.id.value == 13) << "A cannot see C behind the truck";
    if (o.owner == 2 && o.id.value == 13) b_offers_c_to_a = o.interests == std::vector<Interest>{Interest{0, 1.0}};
  }
  EXPECT_TRUE(b_offers_c_to_a);
  WorldSnapshot empty;
  EXPECT_FALSE(problem_from_snapshot(empty, {}, cfg).ok());
}

// The chapter's shape (§4.4.4, Fig. 4.14) on the generator's instances, averaged over seeds.
struct ShapeRow {
  double greedy = 0, optimal = 0, upper_bound = 0, agnostic = 0, greedy_ratio = 0, greedy_demand_ratio = 0, demand = 0;
  int optimal_exact = 0;
};

ShapeRow shape(int vehicles, int seeds) {
  ShapeRow r;
  for (int s = 1; s <= seeds; ++s) {
    auto g = generate_intersection(IntersectionConfig{}, vehicles, 100 + s);
    AC_CHECK(g.ok());
    const SchedulingProblem& p = g->problem;
    auto gr = schedule_greedy(p);
    auto ag = run_scheduler(Algorithm::kAgnostic, p, SchedulerOptions{{}, {}, static_cast<std::uint64_t>(s)});
    auto op = schedule_optimal(p);
    AC_CHECK(gr.ok() && ag.ok() && op.ok());
    r.greedy += gr->expected_reward;
    r.agnostic += ag->expected_reward;
    r.optimal += op->expected_reward;
    auto ub = optimal_upper_bound(p);
    AC_CHECK(ub.ok());
    r.upper_bound += *ub;
    r.optimal_exact += op->method == "mdp_exact" ? 1 : 0;
    RngStream rng(static_cast<std::uint64_t>(s), "eval");
    const Evaluation ev = evaluate(p, *gr, rng);
    r.greedy_ratio += ev.reward_ratio / seeds;
    r.demand += ev.demand_reward;
    r.greedy_demand_ratio += ev.demand_ratio / seeds;
  }
  return r;
}

TEST(GeneratorShape, GreedyWithinTwoPercentOfOptimal) {
  for (int vehicles : {5, 10, 20, 40, 100}) {
    const ShapeRow r = shape(vehicles, 4);
    EXPECT_GE(r.greedy, 0.98 * r.optimal) << vehicles << " vehicles";
    // Also against the certified bound (one bin of all frames' capacity): within 2% of the TRUE
    // optimum even where schedule_optimal() is only per-frame exact.
    EXPECT_GE(r.greedy, 0.98 * r.upper_bound) << vehicles << " vehicles";
    EXPECT_LE(r.optimal, r.upper_bound + 1e-9);
  }
}

TEST(GeneratorShape, AgnosticWellBelowGreedyWhenBandwidthIsScarce) {
  for (int vehicles : {20, 40}) {
    const ShapeRow r = shape(vehicles, 4);
    EXPECT_LT(r.agnostic, 0.8 * r.greedy) << vehicles << " vehicles";
  }
}

TEST(GeneratorShape, RewardRatioNearOneWithFewVehiclesAndFallingFromTwenty) {
  // Fig. 4.14 (bottom): with 5-10 vehicles the bandwidth suffices and the channel is good, so greedy
  // delivers ~all reward on offer; from 20 vehicles the interval cannot carry everything.
  for (int vehicles : {5, 10}) {
    const ShapeRow r = shape(vehicles, 6);
    EXPECT_GT(r.demand, 0.0) << vehicles << " vehicles: the instances must offer some reward";
    EXPECT_GE(r.greedy_ratio, 0.95) << vehicles << " vehicles";
    EXPECT_GE(r.greedy_demand_ratio, 0.95) << vehicles << " vehicles";
  }
  for (int vehicles : {20, 40}) {
    const ShapeRow r = shape(vehicles, 4);
    EXPECT_LT(r.greedy_demand_ratio, 0.95) << vehicles << " vehicles";
  }
}

}  // namespace
}  // namespace autocast::scheduler
