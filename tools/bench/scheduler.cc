// Google Benchmark of the AutoCast schedulers (scheduler/algorithms.h) on generated intersection
// instances (tools/studies/generator.h, default config): greedy at 5-200 vehicles (targets: <= 1 ms at
// 40, <= 10 ms at 200 on one core), FPTAS and the exact per-frame knapsack up to 100, the MDP
// optimum where it applies, the agnostic and round_robin baselines. Counters: expected reward and objects sent.
#include <cstdlib>
#include <map>

#include <benchmark/benchmark.h>

#include "scheduler/algorithms.h"
#include "tools/studies/generator.h"

namespace {

using namespace autocast::scheduler;

const SchedulingProblem& instance(int vehicles) {
  // One cached instance per vehicle count (generation is not what is measured).
  static std::map<int, SchedulingProblem> cache;
  auto it = cache.find(vehicles);
  if (it == cache.end()) {
    auto g = generate_intersection(IntersectionConfig{}, vehicles, 1, static_cast<std::uint64_t>(vehicles) * 1000);
    if (!g.ok()) std::abort();
    it = cache.emplace(vehicles, std::move(g->problem)).first;
  }
  return it->second;
}

void report(benchmark::State& state, const Schedule& s, const SchedulingProblem& p) {
  state.counters["reward"] = s.expected_reward;
  state.counters["sent"] = s.objects_sent;
  state.counters["objects"] = p.num_objects();
}

void BM_Greedy(benchmark::State& state) {
  const SchedulingProblem& p = instance(static_cast<int>(state.range(0)));
  Schedule last;
  for (auto _ : state) {
    auto s = schedule_greedy(p);
    benchmark::DoNotOptimize(s);
    last = std::move(*s);
  }
  report(state, last, p);
}

void BM_Fptas(benchmark::State& state) {
  const SchedulingProblem& p = instance(static_cast<int>(state.range(0)));
  Schedule last;
  for (auto _ : state) {
    auto s = schedule_fptas(p, FptasOptions{0.1});
    if (!s.ok()) { state.SkipWithError(s.error().message.c_str()); return; }
    last = std::move(*s);
  }
  report(state, last, p);
}

void BM_Optimal(benchmark::State& state) {
  const SchedulingProblem& p = instance(static_cast<int>(state.range(0)));
  Schedule last;
  for (auto _ : state) {
    auto s = schedule_optimal(p);
    if (!s.ok()) { state.SkipWithError(s.error().message.c_str()); return; }
    last = std::move(*s);
  }
  report(state, last, p);
  state.SetLabel(last.method);
}

// The two baselines (agnostic, round_robin), each through run_scheduler with a fixed seed.
void BM_Baseline(benchmark::State& state, Algorithm algorithm) {
  const SchedulingProblem& p = instance(static_cast<int>(state.range(0)));
  Schedule last;
  for (auto _ : state) {
    auto s = run_scheduler(algorithm, p, SchedulerOptions{});
    last = std::move(*s);
  }
  report(state, last, p);
}

BENCHMARK(BM_Greedy)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Fptas)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Optimal)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Baseline, agnostic, Algorithm::kAgnostic)->Arg(5)->Arg(40)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Baseline, round_robin, Algorithm::kRoundRobin)->Arg(5)->Arg(40)->Arg(200)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
