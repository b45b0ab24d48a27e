#include "scheduler/algorithms.h"

#include <gtest/gtest.h>

#include "scheduler/evaluate.h"
#include "scheduler/test/random_instances.h"

namespace autocast::scheduler {
namespace {

using testing::brute_force_optimum;
using testing::random_problem;
using testing::RandomSpec;

// Many seeded tiny instances: <= 12 objects, 1-3 frames, tight capacities so choices matter.
std::vector<std::pair<RandomSpec, std::uint64_t>> tiny_instances() {
  std::vector<std::pair<RandomSpec, std::uint64_t>> out;
  for (std::uint64_t seed = 1; seed <= 240; ++seed) {
    RandomSpec spec;
    spec.vehicles = 2 + static_cast<int>(seed % 3);
    spec.frames = 1 + static_cast<int>(seed % 3);
    // 3 frames x 12 objects costs 4^12 brute-force leaves; keep that combination to 10 objects.
    spec.objects = spec.frames == 3 ? 4 + static_cast<int>(seed % 7) : 4 + static_cast<int>(seed % 9);
    spec.capacity = 200 + static_cast<std::int64_t>(seed % 5) * 150;
    spec.max_size = 400;
    spec.unit_p = seed % 4 == 0;
    out.emplace_back(spec, seed);
  }
  return out;
}

TEST(Optimal, MdpEqualsBruteForce) {
  int with_choice = 0;
  for (const auto& [spec, seed] : tiny_instances()) {
    const SchedulingProblem p = random_problem(spec, seed);
    const double brute = brute_force_optimum(p);
    auto mdp = schedule_optimal_mdp(p);
    ASSERT_TRUE(mdp.ok()) << mdp.error().message;
    EXPECT_NEAR(mdp->expected_reward, brute, 1e-9) << "seed " << seed;
    auto opt = schedule_optimal(p);
    ASSERT_TRUE(opt.ok());
    EXPECT_NEAR(opt->expected_reward, brute, 1e-9) << "seed " << seed << " method " << opt->method;
    if (p.frames.size() == 1) {
      EXPECT_EQ(opt->method, "single_frame_knapsack");
    } else {
      EXPECT_EQ(opt->method, "mdp_exact");
    }
    with_choice += mdp->objects_sent < p.num_objects() ? 1 : 0;
  }
  EXPECT_GT(with_choice, 100);  // the instances are tight enough that not everything fits
}

TEST(Greedy, NeverAboveOptimal) {
  int strictly_below = 0;
  for (const auto& [spec, seed] : tiny_instances()) {
    const SchedulingProblem p = random_problem(spec, seed);
    auto g = schedule_greedy(p);
    auto opt = schedule_optimal_mdp(p);
    ASSERT_TRUE(g.ok() && opt.ok());
    EXPECT_LE(g->expected_reward, opt->expected_reward + 1e-9) << "seed " << seed;
    strictly_below += g->expected_reward < opt->expected_reward - 1e-9 ? 1 : 0;
  }
  EXPECT_GT(strictly_below, 0);  // greedy is a heuristic: it must lose somewhere on random instances
}

TEST(Fptas, WithinEpsilonOfOptimalOnSingleFrame) {
  for (double eps : {0.3, 0.1, 0.05}) {
    for (const auto& [spec0, seed] : tiny_instances()) {
      RandomSpec spec = spec0;
      spec.frames = 1;
      const SchedulingProblem p = random_problem(spec, seed);
      auto f = schedule_fptas(p, FptasOptions{eps});
      auto opt = schedule_optimal(p);
      ASSERT_TRUE(f.ok() && opt.ok());
      EXPECT_GE(f->expected_reward, (1.0 - eps) * opt->expected_reward - 1e-9) << "eps " << eps << " seed " << seed;
      EXPECT_LE(f->expected_reward, opt->expected_reward + 1e-9);
    }
  }
}

TEST(Fptas, EachFrameWithinEpsilonOfThatFramesKnapsack) {
  // Multi-frame: the guarantee is per frame (the FPTAS solves each frame's knapsack); compare its
  // first frame with the exact first-frame knapsack on the same objects.
  for (const auto& [spec0, seed] : tiny_instances()) {
    RandomSpec spec = spec0;
    spec.frames = 2;
    const SchedulingProblem p = random_problem(spec, seed);
    const double eps = 0.1;
    auto f = schedule_fptas(p, FptasOptions{eps});
    auto k = schedule_per_frame_knapsack(p);
    ASSERT_TRUE(f.ok() && k.ok());
    double f0 = 0.0, k0 = 0.0;
    for (const auto& tx : f->frames[0]) f0 += p.expected_value(tx.object);
    for (const auto& tx : k->frames[0]) k0 += p.expected_value(tx.object);
    EXPECT_GE(f0, (1.0 - eps) * k0 - 1e-9) << "seed " << seed;
  }
}

TEST(AllAlgorithms, SchedulesAreFeasibleAndConsistent) {
  // Property test over random instances of several sizes: capacity, no duplicates, sender = owner,
  // the reported rewards match the problem, evaluation is consistent.
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    RandomSpec spec;
    spec.vehicles = 2 + static_cast<int>(seed % 9);
    spec.objects = 5 + static_cast<int>(seed * 7 % 60);
    spec.frames = 1 + static_cast<int>(seed % 4);
    spec.capacity = 300 + static_cast<std::int64_t>(seed % 7) * 300;
    spec.max_size = 700;
    const SchedulingProblem p = random_problem(spec, seed);
    for (Algorithm a : {Algorithm::kOptimal, Algorithm::kFptas, Algorithm::kGreedy, Algorithm::kAgnostic}) {
      auto s = run_scheduler(a, p, SchedulerOptions{{}, {}, seed});
      ASSERT_TRUE(s.ok()) << algorithm_name(a) << ": " << s.error().message;
      EXPECT_EQ(s->algorithm, algorithm_name(a));
      const Status st = check_schedule(p, *s);
      EXPECT_TRUE(st.ok()) << algorithm_name(a) << " seed " << seed << ": " << (st.ok() ? "" : st.error().message);
      Schedule copy = *s;
      fill_rewards(p, copy);
      EXPECT_NEAR(copy.expected_reward, s->expected_reward, 1e-9);
      RngStream rng(seed, "eval");
      const Evaluation ev = evaluate(p, *s, rng);
      EXPECT_EQ(ev.objects_sent, s->objects_sent);
      EXPECT_NEAR(ev.expected_reward, s->expected_reward, 1e-9);
      EXPECT_LE(ev.delivered_reward, ev.scheduled_reward + 1e-9);
      EXPECT_LE(ev.scheduled_reward, ev.demand_reward + 1e-9);
      for (const auto& o : ev.objects) EXPECT_LE(o.latency, Time::from_ms(25) * static_cast<std::int64_t>(spec.frames));
    }
  }
}

TEST(Greedy, FollowsDensityOrderAndBreaksTiesBySender) {
  // Three objects, identical H/s for objects of vehicles 1 and 0: vehicle 0 goes first.
  SchedulingProblem p;
  p.vehicles = {VehicleId{0}, VehicleId{1}, VehicleId{2}};
  p.p.assign(9, 1.0);
  for (int i = 0; i < 3; ++i) p.p[static_cast<std::size_t>(i * 4)] = 0.0;
  p.objects = {SchedObject{1, ObjectId{0}, 100, {Interest{2, 1.0}}},
               SchedObject{0, ObjectId{1}, 100, {Interest{2, 1.0}}},
               SchedObject{2, ObjectId{2}, 100, {Interest{0, 5.0}}},
               SchedObject{2, ObjectId{3}, 100, {}}};
  p.frames = {Frame{200, Time::from_ms(50)}, Frame{200, Time::from_ms(50)}};
  auto s = schedule_greedy(p);
  ASSERT_TRUE(s.ok());
  ASSERT_EQ(s->frames[0].size(), 2u);
  EXPECT_EQ(s->frames[0][0].object, 2);
  EXPECT_EQ(s->frames[0][1].object, 1);  // tie with object 0: sender 0 before sender 1
  ASSERT_EQ(s->frames[1].size(), 1u);
  EXPECT_EQ(s->frames[1][0].object, 0);
  EXPECT_EQ(s->objects_sent, 3);  // the zero-reward object is never sent
}

TEST(Agnostic, IgnoresRewardsAndIsSeeded) {
  const SchedulingProblem p = random_problem(RandomSpec{5, 40, 2, 1500, 400, false}, 3);
  RngStream a(9, "agnostic"), b(9, "agnostic"), c(10, "agnostic");
  auto s1 = schedule_agnostic(p, a), s2 = schedule_agnostic(p, b), s3 = schedule_agnostic(p, c);
  ASSERT_TRUE(s1.ok() && s2.ok() && s3.ok());
  EXPECT_EQ(s1->frames, s2->frames);
  EXPECT_NE(s1->frames, s3->frames);
  // Round-robin: the first transmissions of frame 0 come from distinct senders.
  std::vector<int> first;
  for (std::size_t i = 0; i < std::min<std::size_t>(3, s1->frames[0].size()); ++i) first.push_back(s1->frames[0][i].sender);
  ASSERT_EQ(first.size(), 3u);
  EXPECT_NE(first[0], first[1]);
  EXPECT_NE(first[1], first[2]);
}

TEST(AllAlgorithms, BadInputIsAnError) {
  SchedulingProblem p = random_problem(RandomSpec{}, 1);
  p.frames.clear();
  for (Algorithm a : {Algorithm::kOptimal, Algorithm::kFptas, Algorithm::kGreedy, Algorithm::kAgnostic}) {
    auto s = run_scheduler(a, p);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("zero frames"), std::string::npos);
  }
  SchedulingProblem q = random_problem(RandomSpec{}, 1);
  q.objects[2].size_bytes = -1;
  EXPECT_FALSE(schedule_greedy(q).ok());
  EXPECT_FALSE(schedule_fptas(random_problem(RandomSpec{}, 1), FptasOptions{1.5}).ok());
  EXPECT_FALSE(schedule_optimal_mdp(random_problem(RandomSpec{3, 30, 2, 5000, 100, true}, 1), 10).ok());
  EXPECT_FALSE(parse_algorithm("best").ok());
  EXPECT_EQ(*parse_algorithm("fptas"), Algorithm::kFptas);
}

}  // namespace
}  // namespace autocast::scheduler
