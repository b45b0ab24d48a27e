// ETSI collective perception (sim/cpm.h) without SUMO: each generation rule of TS 103 324 clause 6.1.2
// selects an object exactly when its threshold is passed, the message sizes equal the UPER lengths
// worked out by hand from the ASN.1 field widths, and segmentation splits at the MTU.
#include "sim/cpm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace autocast::sim {
namespace {

perception::Track car(int id, double x, double y, double vx, double vy, double length = 4.5, double width = 1.8) {
  perception::Track t;
  t.id = TrackId{id};
  t.box.center = {x, y};
  t.box.length_m = length;
  t.box.width_m = width;
  t.velocity_mps = {vx, vy};
  t.heading_rad = std::atan2(vy, vx);
  t.box.heading_rad = t.heading_rad;
  return t;
}

const Time t0 = Time::from_seconds(10.0);
Time at(double s) { return t0 + Time::from_seconds(s); }

// One object sent at t0; then `later` at t0 + dt: selected or not.
bool selected_after(const perception::Track& first, const perception::Track& later, double dt, const CpmRules& rules = {}) {
  CpmSenderState st;
  const std::vector<perception::Track> before{first};
  const CpmSelection s0 = select_for_cpm(before, t0, rules, st);
  EXPECT_EQ(s0.objects.size(), 1u);  // first detected
  commit_cpm(before, s0.objects, s0.sensor_info, t0, st);
  return !select_for_cpm({later}, at(dt), rules, st).objects.empty();
}

TEST(CpmRules, NewObjectsAndTheFirstSensorInformationGoIn) {
  CpmSenderState st;
  const std::vector<perception::Track> tracks{car(1, 0, 0, 10, 0), car(2, 20, 5, 0, 0)};
  const CpmSelection s = select_for_cpm(tracks, t0, {}, st);
  EXPECT_EQ(s.objects, (std::vector<std::size_t>{0, 1}));
  EXPECT_TRUE(s.sensor_info);
  EXPECT_TRUE(s.generate());
  commit_cpm(tracks, s.objects, s.sensor_info, t0, st);
  // 100 ms later nothing changed: nothing to send, no CPM.
  const CpmSelection again = select_for_cpm(tracks, at(0.1), {}, st);
  EXPECT_TRUE(again.objects.empty());
  EXPECT_FALSE(again.sensor_info);
  EXPECT_FALSE(again.generate());
}

TEST(CpmRules, PositionChangeAbove4m) {
  const auto a = car(1, 0, 0, 0.0, 0);
  EXPECT_TRUE(selected_after(a, car(1, 4.1, 0, 0.0, 0), 0.1));
  EXPECT_FALSE(selected_after(a, car(1, 3.9, 0, 0.0, 0), 0.1));
}

TEST(CpmRules, SpeedChangeAbove05mps) {
  const auto a = car(1, 0, 0, 10.0, 0);
  EXPECT_TRUE(selected_after(a, car(1, 1, 0, 10.6, 0), 0.1));
  EXPECT_FALSE(selected_after(a, car(1, 1, 0, 10.4, 0), 0.1));
}

TEST(CpmRules, HeadingChangeAbove4Degrees) {
  const auto a = car(1, 0, 0, 10.0, 0);
  const auto turned = [](double deg) {
    const double r = deg * std::numbers::pi / 180.0;
    return car(1, 1, 0, 10.0 * std::cos(r), 10.0 * std::sin(r));
  };
  EXPECT_TRUE(selected_after(a, turned(5.0), 0.1));
  EXPECT_FALSE(selected_after(a, turned(3.0), 0.1));
  EXPECT_TRUE(selected_after(a, turned(-5.0), 0.1));
  // A standing object's heading is its box's, which has no front: a half turn is no change.
  auto parked = car(1, 0, 0, 0, 0);
  auto flipped = parked;
  flipped.heading_rad = parked.heading_rad + std::numbers::pi;
  EXPECT_FALSE(selected_after(parked, flipped, 0.1));
}

TEST(CpmRules, OneSecondSinceTheLastInclusion) {
  const auto a = car(1, 0, 0, 0, 0);
  EXPECT_FALSE(selected_after(a, a, 0.9));
  EXPECT_TRUE(selected_after(a, a, 1.0));
}

TEST(CpmRules, PersonsEveryHalfSecondWhateverTheyDo) {
  const auto p = car(7, 0, 0, 1.0, 0, 0.6, 0.6);
  ASSERT_TRUE(is_person(p, {}));
  EXPECT_FALSE(is_person(car(1, 0, 0, 0, 0), {}));
  // Moving 10 m in 0.3 s would select a vehicle; a person waits for its 500 ms.
  EXPECT_FALSE(selected_after(p, car(7, 10, 0, 5.0, 0, 0.6, 0.6), 0.3));
  EXPECT_TRUE(selected_after(p, p, 0.5));
}

TEST(CpmRules, SensorInformationEverySecond) {
  CpmSenderState st;
  commit_cpm({}, {}, true, t0, st);
  EXPECT_FALSE(select_for_cpm({}, at(0.9), {}, st).sensor_info);
  const CpmSelection s = select_for_cpm({}, at(1.0), {}, st);
  EXPECT_TRUE(s.sensor_info);
  EXPECT_TRUE(s.generate());  // a CPM with the sensor information container alone
}

TEST(CpmRules, LostTracksAreForgotten) {
  CpmSenderState st;
  const std::vector<perception::Track> tracks{car(1, 0, 0, 0, 0), car(2, 9, 0, 0, 0)};
  commit_cpm(tracks, {0, 1}, false, t0, st);
  forget_lost({tracks[1]}, st);
  EXPECT_EQ(st.last.size(), 1u);
  EXPECT_TRUE(st.last.contains(2));
}

// Sizes worked out by hand (cpm.cc lists the widths): header 48 + payload extension 1 + management
// 168 + container list 4 = 221 bits; the originating vehicle container 4 + 8 + 3 octets = 36; the
// sensor information container 4 + 8 + 4 octets = 44; the perceived object container 4 + length +
// ceil((18 + 208 n) / 8) octets, the length one octet below 128 octets and two from there.
TEST(CpmSize, UperLengthsWorkedOutByHand) {
  struct Case {
    CpmLayout layout;
    int bits;
    int bytes;
  };
  for (const Case& c : {
           Case{{0, true, false}, 221 + 36 + 44, 38},                       // sensor information only
           Case{{1, false, false}, 221 + 36 + (4 + 8 + 29 * 8), 63},        // 226 bits -> 29 octets
           Case{{1, true, false}, 221 + 36 + 44 + (4 + 8 + 29 * 8), 69},
           Case{{1, false, true}, 221 + 6 + 36 + (4 + 8 + 29 * 8), 64},     // + segmentationInfo
           Case{{4, false, false}, 221 + 36 + (4 + 8 + 107 * 8), 141},      // 850 bits -> 107 octets
           Case{{5, false, false}, 221 + 36 + (4 + 16 + 133 * 8), 168},     // 1058 bits -> 133 octets: 2-octet length
       }) {
    EXPECT_EQ(cpm_bits(c.layout), c.bits) << c.layout.objects << " objects";
    EXPECT_EQ(cpm_bytes(c.layout), c.bytes) << c.layout.objects << " objects";
  }
  EXPECT_EQ(kCpmObjectBits, 15 + 16 + 12 + 61 + 46 + 21 + 26 + 11);
}

TEST(CpmSize, SegmentsAboveTheMtu) {
  // Below the MTU: one unsegmented message.
  EXPECT_EQ(segment_cpm(3, true, 1100), (std::vector<CpmLayout>{{3, true, false}}));
  // MTU 200 B: the first segment (with the sensor information) holds 6 objects (200 B, 7 would be
  // 226 B), the others 6 (195 B; 7 would be 221 B).
  EXPECT_EQ(cpm_bytes({6, true, true}), 200);
  EXPECT_EQ(cpm_bytes({7, true, true}), 226);
  EXPECT_EQ(segment_cpm(20, true, 200),
            (std::vector<CpmLayout>{{6, true, true}, {6, false, true}, {6, false, true}, {2, false, true}}));
  // At most 8 segments: the rest waits for the next check.
  const auto capped = segment_cpm(100, true, 200);
  ASSERT_EQ(capped.size(), 8u);
  int carried = 0;
  for (const auto& s : capped) carried += s.objects;
  EXPECT_EQ(carried, 48);
}

TEST(CpmRules, ConfigKeysSetTheThresholds) {
  scenarios::RunConfig c;
  c.cpm.position_m = 2.0;
  c.cpm.max_gap_ms = 500.0;
  const CpmRules r = cpm_rules(c);
  EXPECT_EQ(r.position_m, 2.0);
  EXPECT_EQ(r.max_gap, Time::from_ms(500));
  EXPECT_TRUE(selected_after(car(1, 0, 0, 0, 0), car(1, 2.5, 0, 0, 0), 0.1, r));
  EXPECT_EQ(CpmRules{}, cpm_rules(scenarios::RunConfig{}));  // the keys' defaults are the standard's
}

}  // namespace
}  // namespace autocast::sim
