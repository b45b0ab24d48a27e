// Outcome classification table (chapter 4: crash, deadlock, near miss < 2 m, safe) and names.
#include <gtest/gtest.h>

#include <limits>

#include "results/outcome.h"

namespace autocast::results {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct ClassifyCase {
  bool crashed;
  bool deadlocked;
  double closest_m;
  double near_miss_m;
  Outcome expected;
};

TEST(Classify, Table) {
  const ClassifyCase cases[] = {
      {true, false, 0.0, 2.0, Outcome::kCrash},
      {true, true, 0.0, 2.0, Outcome::kCrash},        // crash outranks everything
      {false, true, 0.5, 2.0, Outcome::kDeadlock},    // deadlock outranks a near miss
      {false, true, 30.0, 2.0, Outcome::kDeadlock},
      {false, false, 0.0, 2.0, Outcome::kNearMiss},
      {false, false, 1.999, 2.0, Outcome::kNearMiss},
      {false, false, 2.0, 2.0, Outcome::kSafe},       // "within 2 m": strictly below
      {false, false, 2.5, 3.0, Outcome::kNearMiss},   // the threshold is a parameter
      {false, false, 25.0, 2.0, Outcome::kSafe},
      {false, false, kInf, 2.0, Outcome::kSafe},      // never coexisted
  };
  for (const auto& c : cases) {
    EXPECT_EQ(classify(c.crashed, c.deadlocked, c.closest_m, ClassifyParams{c.near_miss_m}), c.expected)
        << "crashed=" << c.crashed << " deadlocked=" << c.deadlocked << " closest=" << c.closest_m;
  }
}

TEST(Outcome, SeverityOrder) {
  EXPECT_LT(severity(Outcome::kSafe), severity(Outcome::kNearMiss));
  EXPECT_LT(severity(Outcome::kNearMiss), severity(Outcome::kDeadlock));
  EXPECT_LT(severity(Outcome::kDeadlock), severity(Outcome::kCrash));
}

TEST(Outcome, NamesRoundTrip) {
  for (Outcome o : {Outcome::kSafe, Outcome::kNearMiss, Outcome::kDeadlock, Outcome::kCrash}) {
    auto parsed = parse_outcome(outcome_name(o));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, o);
  }
  auto bad = parse_outcome("collision");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("'collision'"), std::string::npos);
  EXPECT_TRUE(parse_awareness_source("shared").ok());
  EXPECT_FALSE(parse_awareness_source("radio").ok());
}

}  // namespace
}  // namespace autocast::results
