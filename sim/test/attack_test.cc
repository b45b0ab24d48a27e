// Misbehaving senders (attack.*) and the plausibility defence (defense.*), end to end: each attack
// changes what the ego receives from the attacker the way it says, the defence rejects phantoms in
// the ego's own free space, and runs stay deterministic. Red light, AutoCast, 30 km/h, delta 0; the
// attacker is the truck at the stop line ("occluder"), the one that shares the collider first.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sim/cooperation.h"
#include "sim/run.h"

namespace autocast::sim {
namespace {

std::vector<std::string> with(std::vector<std::string> extra, const char* timeout = "timeout_s=4") {
  // The 8 s approach these figures were worked out on (the scenario's default is 12 s).
  std::vector<std::string> sets = {"mode=autocast", "delta_s=0", "ego_lead_s=8", timeout};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return sets;
}

RunOutput run(const std::vector<std::string>& extra, const char* timeout = "timeout_s=8") {
  auto sc = scenarios::load_scenario("red_light", with(extra, timeout));
  EXPECT_TRUE(sc.ok()) << sc.error().message;
  auto out = run_scenario(*sc);
  EXPECT_TRUE(out.ok()) << out.error().message;
  return out.ok() ? std::move(*out) : RunOutput{};
}

// What the ego held from "occluder" at each decision interval, with the world at that moment.
struct Held {
  Time t;
  std::vector<ReceivedObjectView> objects;
  WorldSnapshot world;
};
std::vector<Held> held_from_occluder(const std::vector<std::string>& extra) {
  auto sc = scenarios::load_scenario("red_light", with(extra));
  EXPECT_TRUE(sc.ok()) << sc.error().message;
  auto r = ScenarioRun::start(*sc);
  EXPECT_TRUE(r.ok()) << r.error().message;
  std::vector<Held> out;
  Time last{-1};
  while (r.ok() && !(*r)->finished()) {
    EXPECT_TRUE((*r)->step().ok());
    const CooperationFrame f = (*r)->frame();
    if (f.time == last) continue;
    last = f.time;
    Held h{f.time, {}, (*r)->world()};
    for (const auto& a : f.agents)
      if (a.role == Role::kEgo)
        for (const auto& o : a.received)
          if (o.sender == "occluder") h.objects.push_back(o);
    out.push_back(std::move(h));
  }
  return out;
}

// Distance from p to the nearest vehicle body in the world.
// Distance from p to the nearest vehicle body, less how far that vehicle drove in age_s (a copy
// captured age_s ago lies where a mover was: the collider seen 70-100 m away, 0.2 s old at 30 km/h).
double to_nearest_vehicle(const WorldSnapshot& w, const Eigen::Vector2d& p, double age_s = 0.0) {
  double best = 1e9;
  for (const auto& v : w.vehicles)
    best = std::min(best, box_distance(v.box(), OrientedBox2{p, 0.01, 0.01, 0}) - v.speed_mps * age_s);
  return best;
}

const VehicleState& collider(const WorldSnapshot& w) {
  const VehicleState* c = w.find("collider");
  EXPECT_NE(c, nullptr);
  return *c;
}

// Objects held from the occluder within 3 m of the collider (the truck's share of it).
int collider_objects(const Held& h) {
  int n = 0;
  for (const auto& o : h.objects) n += (o.box.center - collider(h.world).pose.position()).norm() < 3.0;
  return n;
}

TEST(Attacks, OffByDefaultSameRowsAsExplicitDefaults) {
  const RunOutput plain = run({});
  const RunOutput named = run({"attack.kind=none", "attack.sender=occluder", "defense.plausibility=false"});
  EXPECT_EQ(plain.result, named.result);
  EXPECT_EQ(plain.deliveries, named.deliveries);
  EXPECT_FALSE(plain.result.defense.has_value());
}

TEST(Attacks, UnknownSenderIsAnError) {
  auto sc = scenarios::load_scenario("red_light", with({"attack.kind=phantom", "attack.sender=nobody"}));
  ASSERT_TRUE(sc.ok());
  const auto out = run_scenario(*sc);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message.find("attack.sender = 'nobody'"), std::string::npos) << out.error().message;
  auto ego = scenarios::load_scenario("red_light", with({"attack.kind=phantom", "attack.sender=ego"}));
  ASSERT_TRUE(ego.ok());
  EXPECT_FALSE(run_scenario(*ego).ok()) << "the ego cannot be the attacker";
}

TEST(Attacks, PhantomAppearsWhereNoVehicleIs) {
  const auto plain = held_from_occluder({});
  const auto attacked = held_from_occluder({"attack.kind=phantom", "attack.sender=occluder", "attack.phantoms=2"});
  int phantoms = 0, plain_fakes = 0;
  // Fresh copies only: an older copy of a mover lies where the mover was. An honest object's centre
  // lies on its vehicle's body or within a completed face's depth of it; a phantom's is a car's width
  // or more off any body (the phantoms here stand in the ego's lane beside the truck row: 2.25 m).
  constexpr double kOffBodyM = 1.5;
  for (const auto& h : attacked)
    for (const auto& o : h.objects) phantoms += o.age_s < 0.25 && to_nearest_vehicle(h.world, o.box.center, o.age_s) > kOffBodyM;
  for (const auto& h : plain)
    for (const auto& o : h.objects) plain_fakes += o.age_s < 0.25 && to_nearest_vehicle(h.world, o.box.center, o.age_s) > kOffBodyM;
  EXPECT_EQ(plain_fakes, 0) << "an honest truck shares only real vehicles";
  EXPECT_GT(phantoms, 10) << "the ego holds the phantoms over many intervals";
}

TEST(Attacks, WithheldColliderNeverArrives) {
  int plain = 0, withheld = 0;
  for (const auto& h : held_from_occluder({})) plain += collider_objects(h);
  for (const auto& h : held_from_occluder({"attack.kind=withhold", "attack.sender=occluder"})) withheld += collider_objects(h);
  EXPECT_GT(plain, 5) << "the truck shares the collider";
  EXPECT_EQ(withheld, 0);
}

TEST(Attacks, ShiftMovesTheColliderByShiftM) {
  // Fresh copies (at most 0.15 s old: the collider moved <= 1.3 m since) of the collider from the
  // truck lie 7 m behind it along its heading, never at it. Tolerance: that motion and the centre of a
  // partial view.
  int shifted = 0, at_it = 0;
  for (const auto& h : held_from_occluder({"attack.kind=shift", "attack.sender=occluder", "attack.shift_m=7"})) {
    const VehicleState& c = collider(h.world);
    for (const auto& o : h.objects) {
      if (o.age_s > 0.15) continue;
      const Eigen::Vector2d d = o.box.center - c.pose.position();
      const double along = d.dot(c.pose.forward()), across = std::abs(d.dot(Eigen::Vector2d(-c.pose.forward().y(), c.pose.forward().x())));
      shifted += along > -7.0 - 2.0 && along < -7.0 + 2.0 && across < 1.5;
      at_it += d.norm() < 2.0;
    }
  }
  EXPECT_GT(shifted, 5);
  EXPECT_EQ(at_it, 0);
}

TEST(Defense, RejectsPhantomsInTheEgosFreeSpaceAndKeepsTheCollider) {
  const std::vector<std::string> attack = {"attack.kind=phantom", "attack.sender=occluder", "attack.phantom_ahead_m=20"};
  auto with_defense = attack;
  with_defense.push_back("defense.plausibility=true");
  // The whole run (40 s): the undefended ego waits for ever.
  const RunOutput open = run(attack, "timeout_s=40"), guarded = run(with_defense, "timeout_s=40");
  EXPECT_FALSE(open.result.defense.has_value());
  ASSERT_TRUE(guarded.result.defense.has_value());
  const results::DefenseCounts& d = *guarded.result.defense;
  EXPECT_GT(d.malicious, 0);
  EXPECT_GT(static_cast<double>(d.malicious_rejected), 0.8 * static_cast<double>(d.malicious))
      << "20 m ahead on the ego's open lane: in its view (77 of 87 here)";
  EXPECT_GT(d.honest, 0);
  EXPECT_LT(static_cast<double>(d.honest_rejected), 0.15 * static_cast<double>(d.honest)) << "the collider behind the trucks is kept";
  EXPECT_TRUE(guarded.result.aware_shared_s.has_value());
  // The phantom stops the undefended ego short of the junction for good (it never gets through, and
  // no collider blocks it: incomplete); the defended one drives on, no worse off than with no
  // attack at all (outcomes are ordered by severity).
  EXPECT_EQ(open.result.outcome, results::Outcome::kIncomplete);
  EXPECT_NE(guarded.result.outcome, results::Outcome::kIncomplete);
  EXPECT_LE(static_cast<int>(guarded.result.outcome), static_cast<int>(run({}, "timeout_s=40").result.outcome));
}

TEST(Defense, HonestSendersKeepTheirObjects) {
  const RunOutput o = run({"defense.plausibility=true"});
  ASSERT_TRUE(o.result.defense.has_value());
  EXPECT_EQ(o.result.defense->malicious, 0);
  // Rejected honest objects (README "Attacks"): copies up to fusion.inbox_lifetime_s old of tracks
  // their sender no longer updates, whose extrapolated spot the ego or another sender sees empty.
  EXPECT_GT(o.result.defense->honest, 0);
  EXPECT_LT(static_cast<double>(o.result.defense->honest_rejected), 0.15 * static_cast<double>(o.result.defense->honest));
  EXPECT_EQ(o.result.outcome, run({}).result.outcome);
  EXPECT_EQ(o.result.aware_shared_s, run({}).result.aware_shared_s);
}

TEST(Attacks, DeterministicForASeed) {
  const std::vector<std::string> sets = {"background=true", "attack.kind=phantom", "attack.share=0.5",
                                         "defense.plausibility=true", "seed=7"};
  const RunOutput a = run(sets), b = run(sets);
  EXPECT_EQ(a.result, b.result);
  EXPECT_EQ(a.deliveries, b.deliveries);
  EXPECT_EQ(a.schedules, b.schedules);
}

}  // namespace
}  // namespace autocast::sim
