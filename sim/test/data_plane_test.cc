// The data plane: the schedule's packets at the scheduler's timing, and the MACs through the medium.
#include <gtest/gtest.h>

#include <map>
#include <optional>

#include "radio_models/medium.h"
#include "radio_models/per.h"
#include "scheduler/problem.h"
#include "sim/data_plane.h"

namespace autocast::sim {
namespace {

// Three vehicles (radio nodes 0, 1 and 3; the RSU is node 2), four 25 ms frames of 22500 bytes.
scheduler::SchedulingProblem problem_of(std::vector<std::pair<int, std::int64_t>> objects) {
  scheduler::SchedulingProblem p;
  p.vehicles = {VehicleId{0}, VehicleId{1}, VehicleId{5}};
  for (const auto& [owner, bytes] : objects) {
    scheduler::SchedObject o;
    o.owner = owner;
    o.id = ObjectId{static_cast<int>(p.objects.size())};
    o.size_bytes = bytes;
    o.interests = {{(owner + 1) % 3, 1.0}};
    p.objects.push_back(o);
  }
  p.p.assign(9, 1.0);
  p.frames = *scheduler::make_frames(7.2e6, Time::from_ms(100), 4);
  return p;
}
const std::vector<int> kOwnerNode{0, 1, 3};

// Frame 0: objects 0 (9000 B, vehicle 0), 1 (4500 B, vehicle 1), 2 (2250 B, vehicle 2); frame 1: object
// 3 (22500 B, the whole frame, vehicle 0).
struct Layout {
  scheduler::SchedulingProblem problem = problem_of({{0, 9000}, {1, 4500}, {2, 2250}, {0, 22500}});
  scheduler::Schedule schedule;
  Layout() { schedule.frames = {{{0, 0}, {1, 1}, {2, 2}}, {{0, 3}}, {}, {}}; }
};

TEST(PacketsOf, BackToBackSlotsEndingAtTheSchedulersTiming) {
  Layout l;
  ASSERT_EQ(l.problem.frames[0].capacity_bytes, 22500);
  ASSERT_EQ(l.problem.frames[0].duration, Time::from_ms(25));
  ASSERT_TRUE(scheduler::check_schedule(l.problem, l.schedule).ok());
  const auto packets = packets_of(l.problem, l.schedule, kOwnerNode, {true, true, true});
  const auto timing = scheduler::schedule_timing(l.problem, l.schedule);
  ASSERT_EQ(packets.size(), 4u);
  ASSERT_EQ(timing.size(), 4u);
  struct Want { int frame, object, node; Time frame_start, start, end; };
  const Want want[] = {{0, 0, 0, Time{}, Time{}, Time::from_ms(10)},
                       {0, 1, 1, Time{}, Time::from_ms(10), Time::from_ms(15)},
                       {0, 2, 3, Time{}, Time::from_ms(15), Time::from_us(17500)},
                       {1, 3, 0, Time::from_ms(25), Time::from_ms(25), Time::from_ms(50)}};
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(packets[k].frame, want[k].frame) << k;
    EXPECT_EQ(packets[k].object, want[k].object) << k;
    EXPECT_EQ(packets[k].sender_node, want[k].node) << k;
    EXPECT_EQ(packets[k].frame_start, want[k].frame_start) << k;
    EXPECT_EQ(packets[k].start, want[k].start) << k;
    EXPECT_EQ(packets[k].end, want[k].end) << k;
    EXPECT_EQ(packets[k].end, timing[k].end) << k;  // exactly the scheduler's
    if (k > 0 && packets[k].frame == packets[k - 1].frame) {
      EXPECT_EQ(packets[k].start, packets[k - 1].end) << k;
    }
  }
}

TEST(PacketsOf, RoundingNeverShiftsASlot) {
  // 7 objects of 1001 B in a frame of 22500 B / 25 ms: ends at floor(25e6 * n * 1001 / 22500) ns.
  scheduler::SchedulingProblem p = problem_of({{0, 1001}, {1, 1001}, {2, 1001}, {0, 1001}, {1, 1001}, {2, 1001}, {0, 1001}});
  scheduler::Schedule s;
  s.frames = {{}, {}, {}, {}};
  for (int o = 0; o < 7; ++o) s.frames[2].push_back({p.objects[static_cast<std::size_t>(o)].owner, o});
  const auto packets = packets_of(p, s, kOwnerNode, {true, true, true});
  ASSERT_EQ(packets.size(), 7u);
  EXPECT_EQ(packets[0].start, Time::from_ms(50));
  for (std::size_t k = 0; k < 7; ++k) {
    EXPECT_EQ(packets[k].end, Time::from_ms(50) + Time{25'000'000LL * static_cast<std::int64_t>(k + 1) * 1001 / 22500}) << k;
    if (k > 0) {
      EXPECT_EQ(packets[k].start, packets[k - 1].end) << k;
    }
  }
}

TEST(PacketsOf, SenderWithoutTheScheduleSendsNothingOthersKeepTheirSlots) {
  Layout l;
  const auto packets = packets_of(l.problem, l.schedule, kOwnerNode, {true, false, true});
  ASSERT_EQ(packets.size(), 3u);
  EXPECT_EQ(packets[0].object, 0);
  EXPECT_EQ(packets[1].object, 2);
  EXPECT_EQ(packets[1].start, Time::from_ms(15));  // not moved up into vehicle 1's unused slot
  EXPECT_EQ(packets[1].end, Time::from_us(17500));
  EXPECT_EQ(packets[2].object, 3);
  EXPECT_TRUE(packets_of(l.problem, l.schedule, kOwnerNode, {false, false, false}).empty());
}

radio::MediumConfig clear_link(radio::PathLossModel model) {
  radio::MediumConfig c;
  c.model = model;
  c.state_source = radio::LinkStateSource::kAlwaysLos;
  c.shadowing = false;
  return c;
}

// Four nodes on a line 20 m apart, links updated.
radio::Medium line_medium(radio::PathLossModel model) {
  radio::Medium m(4, clear_link(model));
  std::vector<Eigen::Vector3d> at;
  for (int k = 0; k < 4; ++k) at.emplace_back(20.0 * k, 0.0, 1.5);
  m.update_links(at);
  return m;
}

radio::PerModel lte_per() { return *radio::PerModel::logistic(radio::RadioTech::kLteV2x, 7); }

TEST(DataPlane, TdmaOverAShortClearLinkDeliversEveryPacketAtItsEnd) {
  for (const auto model : {radio::PathLossModel::kFreeSpace, radio::PathLossModel::kTr37885Highway}) {
    Layout l;
    radio::Medium medium = line_medium(model);
    DataPlane dp(DataPlaneConfig{}, lte_per(), 4, 1);
    const auto packets = packets_of(l.problem, l.schedule, kOwnerNode, {true, true, true});
    const auto rx = dp.transmit(medium, packets, l.problem);
    ASSERT_TRUE(rx.ok()) << rx.error().message;
    ASSERT_EQ(rx->size(), 12u);  // 4 packets x 3 other nodes (the RSU hears too)
    std::map<int, int> per_packet;
    for (const Reception& r : *rx) {
      const Packet& pk = packets[static_cast<std::size_t>(r.packet)];
      EXPECT_TRUE(r.delivered) << "packet " << r.packet << " at node " << r.receiver_node;
      EXPECT_EQ(r.end, pk.end);
      EXPECT_NE(r.receiver_node, pk.sender_node);
      ++per_packet[r.packet];
    }
    EXPECT_EQ(per_packet, (std::map<int, int>{{0, 3}, {1, 3}, {2, 3}, {3, 3}}));
  }
}

TEST(DataPlane, TdmaSlotEndingAtTheIntervalEndCountsOneAfterItIsRejected) {
  scheduler::SchedulingProblem p = problem_of({{0, 900}});
  radio::Medium medium = line_medium(radio::PathLossModel::kFreeSpace);
  DataPlane dp(DataPlaneConfig{}, lte_per(), 4, 1);
  const Packet last{3, 0, 0, Time::from_ms(75), Time::from_ms(99), Time::from_ms(100)};
  const auto rx = dp.transmit(medium, {last}, p);
  ASSERT_TRUE(rx.ok()) << rx.error().message;
  ASSERT_EQ(rx->size(), 3u);
  for (const Reception& r : *rx) {
    EXPECT_TRUE(r.delivered);
    EXPECT_EQ(r.end, Time::from_ms(100));
  }
  // Under TDMA a slot past the interval is an error of the schedule, not a loss.
  const Packet late{3, 0, 0, Time::from_ms(75), Time::from_ms(99), Time::from_ms(101)};
  EXPECT_FALSE(dp.transmit(medium, {late}, p).ok());
}

TEST(DataPlane, CsmaPacketEndingAfterTheIntervalIsNotDelivered) {
  // A 1 ms interval: 100 B (~0.15 ms with backoff) arrive; 2250 B (2.5 ms at 7.2 Mb/s) end after it.
  scheduler::SchedulingProblem p = problem_of({{0, 100}, {1, 2250}});
  radio::Medium medium = line_medium(radio::PathLossModel::kFreeSpace);
  DataPlaneConfig cfg;
  cfg.mac = "csma";
  cfg.interval = Time::from_ms(1);
  DataPlane dp(cfg, lte_per(), 4, 1);
  const auto short_rx = dp.transmit(medium, {Packet{0, 0, 0, Time{}, Time{}, Time{}}}, p);
  ASSERT_TRUE(short_rx.ok()) << short_rx.error().message;
  ASSERT_EQ(short_rx->size(), 3u);
  for (const Reception& r : *short_rx) {
    EXPECT_TRUE(r.delivered);
    EXPECT_LE(r.end, Time::from_ms(1));
    EXPECT_GT(r.end, Time::from_us(111));  // at least its bits
  }
  const auto long_rx = dp.transmit(medium, {Packet{0, 1, 1, Time{}, Time{}, Time{}}}, p);
  ASSERT_TRUE(long_rx.ok()) << long_rx.error().message;
  ASSERT_EQ(long_rx->size(), 3u);
  for (const Reception& r : *long_rx) {
    EXPECT_FALSE(r.delivered);
    EXPECT_GT(r.end, Time::from_us(2500));  // decodable, but after the interval
  }
}

TEST(DataPlane, SpsSingleSenderDeliversItsPacketsInOrder) {
  scheduler::SchedulingProblem p = problem_of({{0, 1000}, {0, 2000}});
  radio::Medium medium = line_medium(radio::PathLossModel::kFreeSpace);
  DataPlaneConfig cfg;
  cfg.mac = "sps";
  DataPlane dp(cfg, lte_per(), 4, 1);
  const std::vector<Packet> packets{Packet{0, 0, 0, Time{}, Time{}, Time{}}, Packet{0, 1, 0, Time{}, Time{}, Time{}}};
  const auto rx = dp.transmit(medium, packets, p);
  ASSERT_TRUE(rx.ok()) << rx.error().message;
  ASSERT_EQ(rx->size(), 6u);
  Time end0{}, end1{};
  for (const Reception& r : *rx) {
    EXPECT_TRUE(r.delivered) << "packet " << r.packet << " at node " << r.receiver_node;
    EXPECT_LE(r.end, Time::from_ms(100));
    (r.packet == 0 ? end0 : end1) = r.end;
  }
  EXPECT_LT(end0, end1);  // a sender's packets go out in the order given
}

}  // namespace
}  // namespace autocast::sim

namespace autocast::sim {
namespace {

// Two schedules on one channel (distributed AutoCast's co-channel regions): node 0 and node 2 each
// send in their own region's first slot, at the same time; node 1 sits between them, 20 m from both.
// Alone each packet reaches node 1; together they collide there (SINR ~0 dB). Receptions come back
// per schedule with the schedule's own packet indices.
TEST(DataPlane, CoChannelSchedulesOnAirTogetherInterfere) {
  for (const std::string mac : {"tdma", "sps"}) {
    const scheduler::SchedulingProblem a = problem_of({{0, 9000}}), b = problem_of({{0, 9000}});
    scheduler::Schedule s;
    s.frames = {{{0, 0}}, {}, {}, {}};
    const auto pa = packets_of(a, s, {0, 0, 0}, {true, true, true});
    const auto pb = packets_of(b, s, {2, 2, 2}, {true, true, true});
    DataPlaneConfig cfg;
    cfg.mac = mac;
    const auto at_node1 = [](const std::vector<Reception>& rx) {
      for (const Reception& r : rx)
        if (r.receiver_node == 1) return std::optional<Reception>(r);
      return std::optional<Reception>();
    };
    {
      radio::Medium medium = line_medium(radio::PathLossModel::kFreeSpace);
      DataPlane dp(cfg, lte_per(), 4, 1);
      const auto alone = dp.transmit(medium, pa, a);
      ASSERT_TRUE(alone.ok()) << alone.error().message;
      ASSERT_TRUE(at_node1(*alone));
      EXPECT_TRUE(at_node1(*alone)->delivered);
    }
    radio::Medium medium = line_medium(radio::PathLossModel::kFreeSpace);
    DataPlane dp(cfg, lte_per(), 4, 1);
    const auto together = dp.transmit_together(medium, {DataPlane::Batch{&pa, &a}, DataPlane::Batch{&pb, &b}});
    ASSERT_TRUE(together.ok()) << together.error().message;
    ASSERT_EQ(together->size(), 2u);
    for (const auto& rx : *together) {
      const auto r = at_node1(rx);
      ASSERT_TRUE(r) << mac;
      EXPECT_EQ(r->packet, 0);
      if (mac == "tdma") {
        EXPECT_FALSE(r->delivered) << "co-channel packets at the same time";
      }
    }
  }
}

}  // namespace
}  // namespace autocast::sim
