// Benchmark: one 100 ms interval of the channel for all links among 200 vehicles on a 2 km, 6-lane
// highway: link update (distance, TR 37.885 LOS-probability state, path loss, NLOSv blocker loss,
// shadowing AR(1) step after 2 m of motion), then every vehicle sends one 190 B beacon on one of the
// 200 SB-SPS resources (100 subframes x 2 subchannel groups) and every receiver gets SINR (with the
// co-resource interferers) and a PER draw: 200 x 199 receptions. Target <= 5 ms per interval.
#include <benchmark/benchmark.h>

#include <vector>

#include "radio_models/medium.h"
#include "radio_models/per.h"
#include "sim/core/rng.h"

namespace {
using namespace autocast;
using namespace autocast::radio;

constexpr int kVehicles = 200;

void BM_Channel200Vehicles100ms(benchmark::State& state) {
  MediumConfig mc;
  mc.state_source = LinkStateSource::kProbability;
  mc.wrap_x_m = 2000.0;
  Medium m(kVehicles, mc);
  RngStream rng(1);
  std::vector<Eigen::Vector3d> pos(kVehicles);
  std::vector<int> resource(kVehicles);
  for (int v = 0; v < kVehicles; ++v) {
    pos[v] = {rng.uniform(0.0, 2000.0), 2.0 + 4.0 * (v % 6), 1.5};
    resource[v] = static_cast<int>(rng.uniform_int(0, 199));
  }
  m.update_links(pos);
  const PerModel per = *PerModel::logistic(RadioTech::kLteV2x, 7);
  std::vector<RxOutcome> out;
  out.reserve(kVehicles * kVehicles);
  std::int64_t delivered = 0;
  std::int64_t interval = 0;
  for (auto _ : state) {
    for (int v = 0; v < kVehicles; ++v) pos[v].x() += (v % 6 < 3 ? 2.0 : -2.0);  // 20 m/s for 100 ms
    m.update_links(pos);
    out.clear();
    // Subframe by subframe: start every transmission of the subframe, then finish them all.
    std::vector<std::vector<int>> by_sf(100);
    for (int v = 0; v < kVehicles; ++v) by_sf[resource[v] / 2].push_back(v);
    for (int sf = 0; sf < 100; ++sf) {
      std::vector<std::int64_t> ids;
      for (int v : by_sf[sf]) {
        TxRequest r;
        r.sender = v;
        r.start = Time::from_ms(100 * interval + sf);
        r.duration = Time::from_ms(1);
        r.first_subchannel = (resource[v] % 2) * 2;
        r.n_subchannels = 2;
        r.bandwidth_hz = 20 * 180e3;
        r.bytes = 190;
        r.per = &per;
        ids.push_back(m.begin(r));
      }
      for (auto id : ids) m.finish(id, out);
    }
    for (const auto& o : out) delivered += o.delivered;
    ++interval;
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["receptions"] = static_cast<double>(out.size());
  state.counters["links"] = kVehicles * (kVehicles - 1) / 2;
  state.counters["delivered_share"] = static_cast<double>(delivered) / (static_cast<double>(out.size()) * static_cast<double>(interval));
}
BENCHMARK(BM_Channel200Vehicles100ms)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// Link update alone (path loss, state, shadowing) for the same 19 900 links.
void BM_LinkUpdate200(benchmark::State& state) {
  MediumConfig mc;
  mc.state_source = LinkStateSource::kProbability;
  mc.wrap_x_m = 2000.0;
  Medium m(kVehicles, mc);
  RngStream rng(2);
  std::vector<Eigen::Vector3d> pos(kVehicles);
  for (int v = 0; v < kVehicles; ++v) pos[v] = {rng.uniform(0.0, 2000.0), 2.0 + 4.0 * (v % 6), 1.5};
  for (auto _ : state) {
    for (auto& p : pos) p.x() += 2.0;
    m.update_links(pos);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_LinkUpdate200)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
