// The ETSI CPM figures of a run (results/cp_metrics.h CpmFigures, mode cpm): the rates and the objects
// per CPM, their round trip through the store (migration 11), and the report's CPM table, where
// single, cpm and autocast sit side by side.
#include <gtest/gtest.h>

#include "results/report.h"
#include "results/store.h"
#include "results/test/test_util.h"

namespace autocast::results {
namespace {

using testing_util::sample_result;
using testing_util::sample_run;
using testing_util::temp_path;

CpmFigures figures() {
  CpmFigures f;
  f.messages = 10;
  f.segments = 11;
  f.objects = 16;
  f.bytes = 900;
  f.with_sensor_info = 2;
  f.vehicle_seconds = 4.0;
  f.objects_histogram = {1, 5, 2, 0, 2};  // 10 CPMs: 0 x1, 1 x5, 2 x2, 4 x2 = 16 objects
  return f;
}

TEST(CpmFigures, RatesAndObjectsPerMessage) {
  const CpmFigures f = figures();
  EXPECT_DOUBLE_EQ(f.messages_per_vehicle_s(), 2.5);
  EXPECT_DOUBLE_EQ(f.bytes_per_vehicle_s(), 225.0);
  EXPECT_DOUBLE_EQ(f.objects_per_message(), 1.6);
  EXPECT_EQ(f.objects_quantile(0.5), 1);   // 6 of 10 have at most one
  EXPECT_EQ(f.objects_quantile(0.8), 2);
  EXPECT_EQ(f.objects_quantile(0.95), 4);
  EXPECT_EQ(CpmFigures{}.objects_quantile(0.5), 0);
}

TEST(CpmFigures, RoundTripThroughTheStore) {
  const std::string path = temp_path("cpm.sqlite");
  auto store = Store::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  RunResult with = sample_result();
  with.cpm = figures();
  ASSERT_TRUE(store->write_run(sample_run("c1", "red_light", "cpm"), with).ok());
  ASSERT_TRUE(store->write_run(sample_run("s1", "red_light", "single"), sample_result()).ok());
  auto rows = store->load_outcomes();
  ASSERT_TRUE(rows.ok()) << rows.error().message;
  ASSERT_EQ(rows->size(), 2u);
  for (const auto& r : *rows) {
    if (r.run.run_id == "c1") EXPECT_EQ(r.result.cpm, figures());
    else EXPECT_FALSE(r.result.cpm.has_value());
  }
}

TEST(CpmFigures, ReportPutsCpmBetweenSingleAndAutocast) {
  StoreContents c;
  const auto add = [&](const std::string& id, const std::string& mode, std::optional<CpmFigures> f) {
    RunRecord run = sample_run(id, "red_light", mode, "{}");
    RunResult res = sample_result();
    res.awareness_ratio = AwarenessRatio{100.0, 0.5, 0.8, 10};
    res.cpm = f;
    c.runs.push_back(run);
    c.outcomes.push_back({run, res});
  };
  add("a", "autocast", std::nullopt);
  add("c1", "cpm", figures());
  CpmFigures other = figures();
  other.messages = 20;  // 5 per vehicle-second
  add("c2", "cpm", other);
  add("s", "single", std::nullopt);
  auto rep = build_report(c);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  ASSERT_EQ(rep->awareness.size(), 3u);
  EXPECT_EQ(rep->awareness[0].mode, "single");
  EXPECT_EQ(rep->awareness[1].mode, "cpm");
  EXPECT_EQ(rep->awareness[2].mode, "autocast");
  const AwarenessRow& cpm = rep->awareness[1];
  EXPECT_EQ(cpm.cpm_runs, 2);
  EXPECT_DOUBLE_EQ(cpm.cpm_messages_per_vehicle_s, 3.75);  // (2.5 + 5) / 2
  EXPECT_EQ(cpm.cpm_objects_histogram, (std::vector<std::int64_t>{2, 10, 4, 0, 4}));
  const std::string text = format_report_text(*rep);
  EXPECT_NE(text.find("ETSI CPM"), std::string::npos) << text;
  EXPECT_NE(text.find("3.75"), std::string::npos) << text;
  EXPECT_EQ(rep->outcomes.size(), 3u);
  EXPECT_EQ(rep->outcomes[1].mode, "cpm");  // the outcome table follows the same order
}

}  // namespace
}  // namespace autocast::results
