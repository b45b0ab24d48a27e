// Background vehicles in the AutoCast planes: with the background stream on, background vehicles are
// scheduled as senders and deliver to the ego; the data-plane rate limits what gets through; the
// same configuration twice gives identical rows under every MAC.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "sim/run.h"

namespace autocast::sim {
namespace {

std::vector<std::string> busy_left_turn(std::vector<std::string> extra) {
  // 4800 veh/h: 10-20 background vehicles in the RSU's domain while ego and collider meet.
  std::vector<std::string> sets = {"mode=autocast", "background=true", "background_veh_per_h=4800", "delta_s=0"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return sets;
}

RunOutput run(const std::vector<std::string>& sets) {
  auto sc = scenarios::load_scenario("left_turn", sets);
  EXPECT_TRUE(sc.ok()) << sc.error().message;
  auto out = run_scenario(*sc);
  EXPECT_TRUE(out.ok()) << out.error().message;
  return out.ok() ? std::move(*out) : RunOutput{};
}

bool is_background(const std::string& name) { return name.rfind("bg_", 0) == 0; }

// Bytes sent per decision interval: each delivered (sender, object) once, however many receivers got it.
std::map<double, std::int64_t> bytes_per_interval(const RunOutput& out) {
  std::set<std::tuple<double, std::string, std::int64_t>> sent;
  std::map<double, std::int64_t> bytes;
  for (const auto& d : out.deliveries)
    if (d.delivered && sent.emplace(d.t_s, d.sender, d.object).second) bytes[d.t_s] += d.bytes;
  return bytes;
}

double mean(const std::map<double, std::int64_t>& per_interval) {
  double sum = 0;
  for (const auto& [t, b] : per_interval) sum += static_cast<double>(b);
  return per_interval.empty() ? 0.0 : sum / static_cast<double>(per_interval.size());
}

TEST(Background, VehiclesAreScheduledAndDeliverToTheEgo) {
  const RunOutput out = run(busy_left_turn({}));
  int scheduled_background = 0, to_ego = 0;
  for (const auto& s : out.schedules) scheduled_background += is_background(s.sender);
  for (const auto& d : out.deliveries) to_ego += d.delivered && is_background(d.sender) && d.receiver == "ego";
  EXPECT_GT(scheduled_background, 0);
  EXPECT_GT(to_ego, 0);
  ASSERT_TRUE(out.result.reward_ratio && out.result.delivered_scheduled_ratio);
  EXPECT_LE(*out.result.reward_ratio, *out.result.delivered_scheduled_ratio + 1e-12);
}

// The scheduler fits each interval's data plane into rate x 100 ms: at 1 Mbps at most 12,500 bytes leave
// per interval (TDMA loses nothing it schedules), on average fewer than at 20 Mbps, and fewer of the
// useful (object, receiver) pairs are served. (Object counts are not compared: short of bandwidth the
// scheduler favours small objects, so 1 Mbps can deliver more, smaller, clouds.)
TEST(Background, LowRateDeliversFewerBytes) {
  const RunOutput slow = run(busy_left_turn({"radio.rate_mbps=1"}));
  const RunOutput fast = run(busy_left_turn({"radio.rate_mbps=20"}));
  const auto slow_bytes = bytes_per_interval(slow), fast_bytes = bytes_per_interval(fast);
  ASSERT_FALSE(slow_bytes.empty());
  for (const auto& [t, b] : slow_bytes) EXPECT_LE(b, 1'000'000 / 8 / 10) << "interval at " << t << " s";
  EXPECT_LT(mean(slow_bytes), mean(fast_bytes));
  ASSERT_TRUE(slow.result.reward_ratio && fast.result.reward_ratio);
  EXPECT_LT(*slow.result.reward_ratio, *fast.result.reward_ratio);
}

class SameRows : public ::testing::TestWithParam<std::string> {};

TEST_P(SameRows, SameSeedTwice) {
  const auto sets = busy_left_turn({"radio.mac=" + GetParam(), "timeout_s=6"});
  const RunOutput a = run(sets), b = run(sets);
  EXPECT_EQ(a.result, b.result);
  EXPECT_EQ(a.schedules, b.schedules);
  EXPECT_EQ(a.deliveries, b.deliveries);
  EXPECT_EQ(a.series, b.series);
  EXPECT_FALSE(a.deliveries.empty());
}

INSTANTIATE_TEST_SUITE_P(Macs, SameRows, ::testing::Values("tdma", "csma", "sps"));

}  // namespace
}  // namespace autocast::sim

namespace autocast::sim {
namespace {

// planner.use_trajectories: the ego also yields to the trajectories it hears (the collider's
// broadcast), so it reacts before its sensors or shared objects show the collider: it behaves
// differently from the default, and it still gets through without contact.
TEST(Trajectories, HeardTrajectoriesReachThePlanner) {
  const auto with = [](bool use) {
    auto sc = scenarios::load_scenario("left_turn", {"mode=autocast", "delta_s=0", std::string("planner.use_trajectories=") + (use ? "true" : "false")});
    EXPECT_TRUE(sc.ok());
    auto out = run_scenario(*sc);
    EXPECT_TRUE(out.ok());
    return std::move(*out);
  };
  const RunOutput plain = with(false), cooperative = with(true);
  EXPECT_TRUE(plain.series != cooperative.series) << "the flag changed nothing";
  EXPECT_NE(cooperative.result.outcome, results::Outcome::kCrash);
  // Both are safe passage: only the fingerprint shows that behaviour moved.
  EXPECT_EQ(plain.result.outcome, cooperative.result.outcome);
  EXPECT_NE(plain.result.fingerprint, cooperative.result.fingerprint);
}

}  // namespace
}  // namespace autocast::sim
