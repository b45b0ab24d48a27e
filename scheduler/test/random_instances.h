// Random small scheduling problems for property tests (seeded, deterministic).
#pragma once

#include <algorithm>
#include <cstdint>

#include "scheduler/problem.h"
#include "sim/core/rng.h"

namespace autocast::scheduler::testing {

struct RandomSpec {
  int vehicles = 3;
  int objects = 8;
  int frames = 2;
  std::int64_t capacity = 1000;
  std::int64_t max_size = 600;
  bool unit_p = false;  // p = 1 everywhere
};

inline SchedulingProblem random_problem(const RandomSpec& spec, std::uint64_t seed) {
  RngStream rng(seed, "scheduler.test");
  SchedulingProblem p;
  for (int v = 0; v < spec.vehicles; ++v) p.vehicles.push_back(VehicleId{v});
  p.p.assign(static_cast<std::size_t>(spec.vehicles * spec.vehicles), 0.0);
  for (int i = 0; i < spec.vehicles; ++i) {
    for (int j = 0; j < spec.vehicles; ++j) {
      if (i != j) p.p[static_cast<std::size_t>(i * spec.vehicles + j)] = spec.unit_p ? 1.0 : rng.uniform(0.3, 1.0);
    }
  }
  for (int o = 0; o < spec.objects; ++o) {
    SchedObject obj;
    obj.owner = static_cast<int>(rng.uniform_int(0, spec.vehicles - 1));
    obj.id = ObjectId{o};
    obj.size_bytes = rng.uniform_int(1, spec.max_size);
    for (int j = 0; j < spec.vehicles; ++j) {
      if (j != obj.owner && rng.bernoulli(0.6)) obj.interests.push_back(Interest{j, rng.uniform(0.0, 3.0)});
    }
    p.objects.push_back(obj);
  }
  p.frames.assign(static_cast<std::size_t>(spec.frames), Frame{spec.capacity, Time::from_ms(25)});
  return p;
}

// Exhaustive optimum: every assignment of every object to a frame or to "not sent".
inline double brute_force_optimum(const SchedulingProblem& p) {
  const int k = p.num_objects();
  const int n = static_cast<int>(p.frames.size());
  std::vector<std::int64_t> room;
  for (const Frame& f : p.frames) room.push_back(f.capacity_bytes);
  double best = 0.0;
  auto rec = [&](auto&& self, int o, double value) -> void {
    if (o == k) { best = std::max(best, value); return; }
    self(self, o + 1, value);  // not sent
    for (int f = 0; f < n; ++f) {
      if (p.objects[o].size_bytes <= room[f]) {
        room[f] -= p.objects[o].size_bytes;
        self(self, o + 1, value + p.expected_value(o));
        room[f] += p.objects[o].size_bytes;
      }
    }
  };
  rec(rec, 0, 0.0);
  return best;
}

}  // namespace autocast::scheduler::testing
