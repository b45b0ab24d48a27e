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
    for (Algorithm a : kAllAlgorithms) {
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

// The baselines on one moderately tight instance: 5 vehicles, 40 objects, 2 frames.
SchedulingProblem baseline_instance(std::uint64_t seed = 3) { return random_problem(RandomSpec{5, 40, 2, 1500, 400, false}, seed); }

Schedule agnostic(const SchedulingProblem& p, std::uint64_t seed) {
  RngStream rng(seed, "agnostic");
  auto s = schedule_agnostic(p, rng);
  AC_CHECK(s.ok());
  return *s;
}

Schedule round_robin(const SchedulingProblem& p, std::uint64_t seed) {
  RngStream rng(seed, "round_robin");
  auto s = schedule_round_robin(p, rng);
  AC_CHECK(s.ok());
  return *s;
}

// Vehicles 0..n-1 that all hear each other, one frame of `frame_bytes`, no objects yet.
SchedulingProblem one_frame_problem(int vehicles, std::int64_t frame_bytes) {
  SchedulingProblem p;
  for (int v = 0; v < vehicles; ++v) p.vehicles.push_back(VehicleId{v});
  p.p.assign(static_cast<std::size_t>(vehicles * vehicles), 1.0);
  for (int v = 0; v < vehicles; ++v) p.p[static_cast<std::size_t>(v * (vehicles + 1))] = 0.0;
  p.frames = {Frame{frame_bytes, Time::from_ms(100)}};
  return p;
}

std::vector<char> sent_flags(const SchedulingProblem& p, const Schedule& s) {
  std::vector<char> sent(p.objects.size(), 0);
  for (const auto& frame : s.frames) {
    for (const ScheduledTx& tx : frame) sent[tx.object] = 1;
  }
  return sent;
}

std::int64_t room_left(const SchedulingProblem& p, const Schedule& s, std::size_t n) {
  std::int64_t room = p.frames[n].capacity_bytes;
  for (const ScheduledTx& tx : s.frames[n]) room -= p.objects[tx.object].size_bytes;
  return room;
}

TEST(Agnostic, DeterministicForASeedAndDifferentAcrossSeeds) {
  const SchedulingProblem p = baseline_instance();
  EXPECT_EQ(agnostic(p, 9).frames, agnostic(p, 9).frames);
  int differ = 0;
  for (std::uint64_t seed = 10; seed < 20; ++seed) differ += agnostic(p, seed).frames != agnostic(p, 9).frames ? 1 : 0;
  EXPECT_EQ(differ, 10);
  // run_scheduler draws from its own named stream of options.seed.
  auto a = run_scheduler(Algorithm::kAgnostic, p, SchedulerOptions{{}, {}, 4});
  auto b = run_scheduler(Algorithm::kAgnostic, p, SchedulerOptions{{}, {}, 4});
  auto c = run_scheduler(Algorithm::kAgnostic, p, SchedulerOptions{{}, {}, 5});
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->frames, b->frames);
  EXPECT_NE(a->frames, c->frames);
}

TEST(Agnostic, UsesNoVisibilityOrRelevance) {
  // Every object has interest 1 to agnostic: new rewards, or none at all, leave the schedule as it was.
  const SchedulingProblem p = baseline_instance();
  SchedulingProblem other = p, none = p;
  RngStream rng(77, "rewards");
  for (SchedObject& o : other.objects) {
    for (Interest& in : o.interests) in.reward = rng.uniform(0.0, 10.0);
    if (!o.interests.empty() && rng.bernoulli(0.5)) o.interests.pop_back();
  }
  for (SchedObject& o : none.objects) o.interests.clear();
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Schedule s = agnostic(p, seed);
    EXPECT_EQ(s.frames, agnostic(other, seed).frames) << "seed " << seed;
    EXPECT_EQ(s.frames, agnostic(none, seed).frames) << "seed " << seed;
    EXPECT_EQ(s.frames, agnostic(p, seed).frames);
    // ... and its reward is measured with the true y, like every other scheduler's.
    double y = 0.0;
    for (const auto& frame : s.frames) {
      for (const ScheduledTx& tx : frame) {
        for (const Interest& in : p.objects[tx.object].interests) y += in.reward;
      }
    }
    EXPECT_NEAR(s.scheduled_reward, y, 1e-9);
    EXPECT_EQ(agnostic(none, seed).scheduled_reward, 0.0);
  }
}

TEST(Agnostic, ShufflesAllObjectsTogetherNotPerCar) {
  // Vehicle 0 owns 1 object, vehicle 1 owns 9. Round-robin sends vehicle 0's object among the first
  // two every time; a shuffle of all ten puts it there with probability 2/10.
  SchedulingProblem p = one_frame_problem(2, 1000);
  p.objects.push_back(SchedObject{0, ObjectId{0}, 100, {}});
  for (int k = 1; k < 10; ++k) p.objects.push_back(SchedObject{1, ObjectId{k}, 100, {}});
  const int trials = 2000;
  int agnostic_early = 0, round_robin_early = 0;
  for (int t = 0; t < trials; ++t) {
    const Schedule a = agnostic(p, static_cast<std::uint64_t>(t)), r = round_robin(p, static_cast<std::uint64_t>(t));
    ASSERT_EQ(a.objects_sent, 10);
    agnostic_early += a.frames[0][0].object == 0 || a.frames[0][1].object == 0 ? 1 : 0;
    round_robin_early += r.frames[0][0].object == 0 || r.frames[0][1].object == 0 ? 1 : 0;
  }
  // Binomial(2000, 0.2): sd 0.9 percentage points; +-4 points is over 4 sd.
  EXPECT_NEAR(agnostic_early / static_cast<double>(trials), 0.2, 0.04);
  EXPECT_EQ(round_robin_early, trials);
}

TEST(Agnostic, AFrameEndsOnlyWhenTheNextObjectDoesNotFit) {
  // The documented rule (algorithms.h): the walk never passes over an object; the one that does not
  // fit the room left closes the frame and opens the next. So frame n+1's first object did not fit
  // frame n's room, and when something sendable stayed unsent, the last frame was closed the same way.
  int closed_by_misfit = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const SchedulingProblem p = random_problem(RandomSpec{2 + static_cast<int>(seed % 6), 10 + static_cast<int>(seed % 40),
                                                          1 + static_cast<int>(seed % 4), 900, 400, false}, seed);
    const Schedule s = agnostic(p, seed);
    ASSERT_TRUE(check_schedule(p, s).ok());
    for (std::size_t n = 0; n + 1 < s.frames.size(); ++n) {
      if (s.frames[n + 1].empty()) {
        // Only when the order ran out: every object is sent.
        EXPECT_EQ(s.objects_sent, p.num_objects()) << "seed " << seed << " frame " << n + 1;
        continue;
      }
      EXPECT_GT(p.objects[s.frames[n + 1].front().object].size_bytes, room_left(p, s, n)) << "seed " << seed << " frame " << n;
      ++closed_by_misfit;
    }
    if (s.objects_sent < p.num_objects()) {
      std::int64_t largest_unsent = 0;
      const std::vector<char> sent = sent_flags(p, s);
      for (int o = 0; o < p.num_objects(); ++o) {
        if (!sent[o]) largest_unsent = std::max(largest_unsent, p.objects[o].size_bytes);
      }
      EXPECT_GT(largest_unsent, room_left(p, s, s.frames.size() - 1)) << "seed " << seed;
    }
  }
  EXPECT_GT(closed_by_misfit, 100);  // the instances are tight enough for the rule to matter
}

TEST(Agnostic, AMisfitEndsTheFrameRatherThanBeingSkipped) {
  // One 1000 B frame; object 0 is 900 B, objects 1-9 are 200 B; k = object 0's place in the shuffle.
  // The reference's walk: k = 0 -> {0} alone; 1 <= k <= 4 -> k small ones, then 0 ends the frame;
  // k >= 5 -> five small ones. Skipping the misfit would send five small ones whenever k >= 1.
  SchedulingProblem p = one_frame_problem(3, 1000);
  p.objects.push_back(SchedObject{0, ObjectId{0}, 900, {}});
  for (int k = 1; k < 10; ++k) p.objects.push_back(SchedObject{k % 3, ObjectId{k}, 200, {}});
  const int trials = 2000;
  int alone = 0, cut_short = 0, five = 0;
  for (int t = 0; t < trials; ++t) {
    const Schedule s = agnostic(p, static_cast<std::uint64_t>(t));
    const auto& f = s.frames[0];
    if (f.size() == 1 && f[0].object == 0) ++alone;
    else if (f.size() >= 1 && f.size() <= 4) ++cut_short;
    else if (f.size() == 5) ++five;
    for (std::size_t i = 0; i < f.size() && f.size() > 1; ++i) EXPECT_NE(f[i].object, 0);
  }
  EXPECT_EQ(alone + cut_short + five, trials);
  // Binomial(2000, q) with q = 0.1, 0.4, 0.5: sd <= 1.1 percentage points; +-4 points is over 3.5 sd.
  EXPECT_NEAR(alone / static_cast<double>(trials), 0.1, 0.04);
  EXPECT_NEAR(cut_short / static_cast<double>(trials), 0.4, 0.04);
  EXPECT_NEAR(five / static_cast<double>(trials), 0.5, 0.04);
}

TEST(Agnostic, EqualObjectsFillEveryFrameToTheLastWholeObject) {
  // 30 objects of 300 B, frames of 1000 B: three per frame, 9 sent in three frames, whatever the seed.
  SchedulingProblem p = random_problem(RandomSpec{4, 30, 3, 1000, 400, false}, 5);
  for (SchedObject& o : p.objects) o.size_bytes = 300;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Schedule s = agnostic(p, seed);
    for (const auto& frame : s.frames) EXPECT_EQ(frame.size(), 3u) << "seed " << seed;
  }
}

TEST(Agnostic, ObjectsFittingNoFrameAreDroppedAndEndNothing) {
  SchedulingProblem p = random_problem(RandomSpec{3, 12, 2, 1000, 400, false}, 8);
  for (SchedObject& o : p.objects) o.size_bytes = 100;
  p.objects[4].size_bytes = 5000;  // larger than any frame
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Schedule s = agnostic(p, seed);
    EXPECT_EQ(s.objects_sent, 11) << "seed " << seed;  // the other 11 x 100 B fit the 2 x 1000 B
    for (const auto& frame : s.frames) {
      for (const ScheduledTx& tx : frame) EXPECT_NE(tx.object, 4);
    }
  }
}

TEST(Agnostic, NothingToSendWithoutAReceiver) {
  SchedulingProblem p = one_frame_problem(1, 1000);
  p.objects = {SchedObject{0, ObjectId{0}, 100, {}}};
  EXPECT_EQ(agnostic(p, 1).objects_sent, 0);
}

TEST(RoundRobin, CarsTakeTurnsAndIsSeeded) {
  const SchedulingProblem p = baseline_instance();
  const Schedule s1 = round_robin(p, 9), s2 = round_robin(p, 9), s3 = round_robin(p, 10);
  EXPECT_EQ(s1.frames, s2.frames);
  EXPECT_NE(s1.frames, s3.frames);
  EXPECT_EQ(s1.algorithm, "round_robin");
  // Round-robin: the first transmissions of frame 0 come from distinct senders.
  ASSERT_GE(s1.frames[0].size(), 3u);
  EXPECT_NE(s1.frames[0][0].sender, s1.frames[0][1].sender);
  EXPECT_NE(s1.frames[0][1].sender, s1.frames[0][2].sender);
}

TEST(RoundRobin, SkipsMisfitsSoNoFrameHasRoomForAnUnsentObject) {
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const SchedulingProblem p = random_problem(RandomSpec{2 + static_cast<int>(seed % 6), 10 + static_cast<int>(seed % 40),
                                                          1 + static_cast<int>(seed % 4), 900, 400, false}, seed);
    const Schedule s = round_robin(p, seed);
    ASSERT_TRUE(check_schedule(p, s).ok());
    const std::vector<char> sent = sent_flags(p, s);
    for (std::size_t n = 0; n < s.frames.size(); ++n) {
      for (int o = 0; o < p.num_objects(); ++o) {
        if (!sent[o]) {
          EXPECT_GT(p.objects[o].size_bytes, room_left(p, s, n)) << "seed " << seed << " frame " << n;
        }
      }
    }
  }
}

TEST(AllAlgorithms, BadInputIsAnError) {
  SchedulingProblem p = random_problem(RandomSpec{}, 1);
  p.frames.clear();
  for (Algorithm a : kAllAlgorithms) {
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
  EXPECT_EQ(parse_algorithm("best").error().message,
            "unknown scheduler algorithm 'best' (expected optimal, fptas, greedy, agnostic or round_robin)");
  for (Algorithm a : kAllAlgorithms) EXPECT_EQ(*parse_algorithm(algorithm_name(a)), a);
}

}  // namespace
}  // namespace autocast::scheduler
