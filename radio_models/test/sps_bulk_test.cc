// Vehicles entering the medium (resize keeps what existing links remember), the CSMA/CA rate
// override, and the mode-4 bulk data plane: payload over several TBs, sensing-based avoidance of
// other vehicles' reservations, collisions when everyone needs the whole RRI.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <vector>

#include "radio_models/csma_mac.h"
#include "radio_models/medium.h"
#include "radio_models/sps_bulk.h"
#include "sim/core/event_queue.h"

namespace autocast::radio {
namespace {

std::vector<Eigen::Vector3d> on_x(std::initializer_list<double> xs) {
  std::vector<Eigen::Vector3d> p;
  for (double x : xs) p.emplace_back(x, 0.0, 1.5);
  return p;
}

MediumConfig los_config(bool shadowing) {
  MediumConfig c;
  c.model = PathLossModel::kTr37885Urban;
  c.state_source = LinkStateSource::kAlwaysLos;
  c.shadowing = shadowing;
  c.seed = 7;
  return c;
}

TEST(Medium, ResizeKeepsExistingLinksAndResetForgetsOne) {
  Medium m(3, los_config(true));
  m.update_links(on_x({0, 40, 90}));
  const double g01 = m.rx_power_dbm(0, 1, 0.0), g12 = m.rx_power_dbm(1, 2, 0.0);
  m.resize(5);
  EXPECT_EQ(m.n_nodes(), 5);
  EXPECT_DOUBLE_EQ(m.rx_power_dbm(0, 1, 0.0), g01);
  // Nobody moved: the AR(1) shadowing of the old links stays where it was; new links get values.
  m.update_links(on_x({0, 40, 90, 130, 170}));
  EXPECT_DOUBLE_EQ(m.rx_power_dbm(0, 1, 0.0), g01);
  EXPECT_DOUBLE_EQ(m.rx_power_dbm(1, 2, 0.0), g12);
  EXPECT_NE(m.shadowing_db(3, 4), 0.0);
  // Node 1 is another vehicle now, at the same place: its links draw new shadowing.
  m.reset_node(1);
  m.update_links(on_x({0, 40, 90, 130, 170}));
  EXPECT_NE(m.rx_power_dbm(0, 1, 0.0), g01);
  EXPECT_DOUBLE_EQ(m.rx_power_dbm(0, 2, 0.0), m.rx_power_dbm(2, 0, 0.0));
}

TEST(Csma, RateOverrideSetsTheFrameDurationAndTheMacLeavesTheMedium) {
  Medium m(2, los_config(false));
  m.update_links(on_x({0, 30}));
  std::vector<Time> durations;
  m.add_listener([&](const TxRecord& t, bool on_air) { if (on_air) durations.push_back(t.req.duration); });
  {
    EventQueue q;
    CsmaParams p;
    p.rate_bps = 1e6;
    CsmaMac mac(m, q, p, PerModel::threshold_db(5.0), nullptr);
    mac.enqueue(0, Time{}, 1000, 1);
    while (q.run_next()) {}
  }
  ASSERT_EQ(durations.size(), 1u);
  EXPECT_EQ(durations[0], Time::from_us(40) + Time::from_ms(8));  // preamble + 8000 bits at 1 Mb/s
  // The MAC is gone: a later transmission reaches only the listeners still registered.
  EventQueue q;
  const PerModel per = PerModel::threshold_db(5.0);
  TxRequest r;
  r.sender = 1;
  r.duration = Time::from_ms(1);
  r.per = &per;
  schedule_transmission(q, m, r, nullptr);
  while (q.run_next()) {}
  EXPECT_EQ(durations.size(), 2u);
}

struct Rx {
  std::int64_t packet;
  int receiver;
  bool delivered;
  Time end;
};

TEST(SpsBulk, PayloadSpansTransportBlocksAndArrivesWhole) {
  Medium m(2, los_config(false));
  m.update_links(on_x({0, 50}));
  SpsBulkParams p;
  p.rate_bps = 8e6;  // 1000 bytes per 1 ms TB
  SpsBulkMac mac(2, p, 3);
  EXPECT_EQ(mac.bytes_per_tb(), 1000);
  std::vector<Rx> rx;
  const SpsBulkPacket packets[] = {{0, 1500, 10}, {0, 1500, 11}};  // 3000 bytes: three TBs
  mac.run_interval(m, packets, PerModel::threshold_db(0.0), [&](const RxOutcome& o) {
    rx.push_back({o.packet_id, o.receiver, o.delivered, o.end});
  });
  ASSERT_EQ(mac.reserved(0).size(), 3u);
  ASSERT_EQ(rx.size(), 2u);
  for (const auto& r : rx) {
    EXPECT_EQ(r.receiver, 1);
    EXPECT_TRUE(r.delivered);
  }
  // Packet 10 ends in the TB holding its last byte (the second), packet 11 in the third.
  const auto& res = mac.reserved(0);
  EXPECT_EQ(rx[0].end, Time::from_ms(res[1] + 1));
  EXPECT_EQ(rx[1].end, Time::from_ms(res[2] + 1));
}

TEST(SpsBulk, NewcomerAvoidsResourcesReservedByOthers) {
  Medium m(3, los_config(false));
  m.update_links(on_x({0, 40, 80}));
  SpsBulkParams p;
  p.rate_bps = 8e6;
  SpsBulkMac mac(3, p, 5);
  const PerModel per = PerModel::threshold_db(0.0);
  // Interval 1: vehicles 0 and 1 need 20 TBs each; vehicle 2 listens.
  const SpsBulkPacket first[] = {{0, 20000, 1}, {1, 20000, 2}};
  mac.run_interval(m, first, per, nullptr);
  // Interval 2: vehicle 2 needs 20 TBs too and selects on what it sensed.
  const SpsBulkPacket second[] = {{0, 20000, 3}, {1, 20000, 4}, {2, 20000, 5}};
  mac.run_interval(m, second, per, nullptr);
  const auto& mine = mac.reserved(2);
  ASSERT_EQ(mine.size(), 20u);
  for (int other : {0, 1})
    for (int s : mac.reserved(other))
      EXPECT_FALSE(std::binary_search(mine.begin(), mine.end(), s)) << "subframe " << s << " of vehicle " << other;
}

TEST(SpsBulk, EveryoneNeedingTheWholeRriCollides) {
  Medium m(3, los_config(false));
  m.update_links(on_x({0, 40, 80}));
  SpsBulkParams p;
  p.rate_bps = 8e6;
  SpsBulkMac mac(3, p, 9);
  std::vector<Rx> rx;
  // 0 and 2 each fill all 100 subframes: at 1 (in the middle) they overlap everywhere, equal power.
  const SpsBulkPacket packets[] = {{0, 100000, 1}, {2, 100000, 2}};
  mac.run_interval(m, packets, PerModel::threshold_db(3.0), [&](const RxOutcome& o) {
    rx.push_back({o.packet_id, o.receiver, o.delivered, o.end});
  });
  int to_middle = 0;
  for (const auto& r : rx)
    if (r.receiver == 1) {
      ++to_middle;
      EXPECT_FALSE(r.delivered);
    }
  EXPECT_EQ(to_middle, 2);
}

}  // namespace
}  // namespace autocast::radio
