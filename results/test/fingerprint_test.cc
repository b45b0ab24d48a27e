#include "results/fingerprint.h"

#include <gtest/gtest.h>

namespace autocast::results {
namespace {

TEST(Fingerprint, SameBehaviourSameHashAnyChangeAnother) {
  const std::vector<SeriesRow> series = {{0.1, "ego", 10.0, -1.6, 0.0, 5.0}, {0.1, "collider", 40.0, 1.6, 3.14, 8.0}};
  const std::vector<DeliveryRow> deliveries = {{0.2, "collider", "ego", 3, 1200, true, 2.5, {}, {}}};
  const std::string f = fingerprint(series, deliveries);
  EXPECT_EQ(f.size(), 32u);
  EXPECT_EQ(f, fingerprint(series, deliveries));
  auto moved = series;
  moved[0].x_m += 0.001;  // 1 mm
  EXPECT_NE(f, fingerprint(moved, deliveries));
  auto below = series;
  below[0].x_m += 1e-6;  // under the 0.1 mm resolution
  EXPECT_EQ(f, fingerprint(below, deliveries));
  auto lost = deliveries;
  lost[0].delivered = false;
  EXPECT_NE(f, fingerprint(series, lost));
  EXPECT_NE(f, fingerprint(series, {}));
}

}  // namespace
}  // namespace autocast::results
