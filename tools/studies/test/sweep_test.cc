#include "tools/studies/sweep.h"

#include <gtest/gtest.h>

namespace autocast::scheduler {
namespace {

SweepConfig small() {
  SweepConfig c;
  c.vehicles = {5, 20};
  c.instances = 2;
  c.repeats = 1;
  c.latency_vehicles = {20};
  return c;
}

TEST(Sweep, RowsPerVehicleAndAlgorithmDeterministic) {
  auto a = run_sweep(small()), b = run_sweep(small());
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->rows.size(), 10u);
  const char* order[] = {"optimal", "fptas", "greedy", "agnostic", "round_robin"};
  for (std::size_t i = 0; i < a->rows.size(); ++i) {
    EXPECT_EQ(a->rows[i].algorithm, order[i % 5]);
    EXPECT_FALSE(a->rows[i].skipped) << a->rows[i].reason;
    EXPECT_EQ(a->rows[i].instances, 2);
    // Everything but the wall-clock timings is reproducible.
    SweepRow x = a->rows[i], y = b->rows[i];
    x.compute_ms = y.compute_ms = x.compute_ms_max = y.compute_ms_max = 0.0;
    EXPECT_EQ(x, y);
    EXPECT_LE(a->rows[i].expected_reward, a->rows[i].upper_bound + 1e-9);
    // The instance's shares and what was sent: in range, and the same instance for every algorithm of a count.
    EXPECT_GT(a->rows[i].useful_object_share, 0.0);
    EXPECT_LE(a->rows[i].useful_object_share, 1.0);
    EXPECT_GT(a->rows[i].useful_pair_share, 0.0);
    EXPECT_LE(a->rows[i].useful_pair_share, a->rows[i].useful_object_share);
    EXPECT_EQ(a->rows[i].useful_pair_share, a->rows[i - i % 5].useful_pair_share);
    EXPECT_GE(a->rows[i].sent_bytes, a->rows[i].objects_sent * 10 * 24);  // min_points x 24 B each
    EXPECT_LE(a->rows[i].sent_bytes, 90000.0);                            // 4 frames x 22.5 kB
  }
  EXPECT_EQ(a->latency, b->latency);
  ASSERT_FALSE(a->latency.empty());
  for (const LatencyPoint& p : a->latency) {
    EXPECT_EQ(p.vehicles, 20);
    EXPECT_TRUE(p.algorithm == "greedy" || p.algorithm == "agnostic");
    EXPECT_GT(p.latency_ms, 0.0);
    EXPECT_LE(p.latency_ms, 100.0);
  }
}

TEST(Sweep, SkipsWhatIsTooLarge) {
  SweepConfig c = small();
  ASSERT_TRUE(set_sweep_param(c, "fptas_max_cells", "10").ok());
  ASSERT_TRUE(set_sweep_param(c, "optimal_max_cells", "10").ok());
  ASSERT_TRUE(set_sweep_param(c, "optimal_max_mdp_items", "1").ok());
  auto r = run_sweep(c);
  ASSERT_TRUE(r.ok());
  const SweepRow& opt20 = r->rows[5];
  const SweepRow& fptas20 = r->rows[6];
  ASSERT_EQ(opt20.algorithm, "optimal");
  EXPECT_TRUE(opt20.skipped);
  EXPECT_NE(opt20.reason.find("max_cells"), std::string::npos) << opt20.reason;
  EXPECT_TRUE(fptas20.skipped);
  EXPECT_NE(fptas20.reason.find("fptas_max_cells"), std::string::npos) << fptas20.reason;
  EXPECT_FALSE(r->rows[7].skipped);  // greedy always runs
}

TEST(Sweep, SetParamErrors) {
  SweepConfig c;
  const Status unknown = set_sweep_param(c, "colour", "red");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("unknown --set key 'colour'"), std::string::npos) << unknown.error().message;
  EXPECT_NE(unknown.error().message.find("domain_radius_m"), std::string::npos);
  EXPECT_FALSE(set_sweep_param(c, "fptas_epsilon", "0").ok());
  EXPECT_FALSE(set_sweep_param(c, "repeats", "-2").ok());
  EXPECT_FALSE(set_sweep_param(c, "optimal_max_mdp_items", "30").ok());
  EXPECT_TRUE(set_sweep_param(c, "frames", "2").ok());
  EXPECT_EQ(c.generator.frames, 2);
  EXPECT_TRUE(set_sweep_param(c, "fptas_epsilon", "0.05").ok());
  EXPECT_EQ(c.scheduler.fptas.epsilon, 0.05);
}

}  // namespace
}  // namespace autocast::scheduler
