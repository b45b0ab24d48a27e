// Outcome classification table (crash, deadlock, near miss by TTC / PET / in-conflict distance, safe,
// incomplete) and names.
#include <gtest/gtest.h>

#include <limits>

#include "results/outcome.h"

namespace autocast::results {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct ClassifyCase {
  const char* name;
  ClassifyInput in;
  Outcome expected;
};

ClassifyInput input(bool crashed, bool deadlocked, bool cleared, double ttc = kInf, double pet = kInf,
                    double in_conflict = kInf) {
  SsmSummary s;
  s.min_ttc_s = ttc;
  s.pet_s = pet;
  s.closest_in_conflict_m = in_conflict;
  return {crashed, deadlocked, cleared, s};
}

TEST(Classify, Table) {
  const ClassifyCase cases[] = {
      {"contact", input(true, false, true, 0.0, 0.0, 0.0), Outcome::kCrash},
      {"contact outranks a standoff", input(true, true, false), Outcome::kCrash},
      {"standoff, ego never through", input(false, true, false, 0.9), Outcome::kDeadlock},
      {"standoff the ego got out of", input(false, true, true), Outcome::kSafe},
      {"TTC at the threshold", input(false, false, true, 1.5), Outcome::kNearMiss},
      {"TTC above it", input(false, false, true, 1.51), Outcome::kSafe},
      {"PET at the threshold", input(false, false, true, kInf, 1.5), Outcome::kNearMiss},
      {"PET above it", input(false, false, true, kInf, 1.6), Outcome::kSafe},
      {"closer than 2 m in the conflict area", input(false, false, true, kInf, kInf, 1.999), Outcome::kNearMiss},
      {"2 m in the conflict area: strictly below", input(false, false, true, kInf, kInf, 2.0), Outcome::kSafe},
      {"a near miss, then a timeout", input(false, false, false, 1.0), Outcome::kNearMiss},
      {"nothing happened, ego through", input(false, false, true), Outcome::kSafe},
      {"nothing happened, ego not through", input(false, false, false), Outcome::kIncomplete},
  };
  for (const auto& c : cases) EXPECT_EQ(classify(c.in), c.expected) << c.name;
  ClassifyParams wide;
  wide.near_miss_m = 3.0;
  wide.ttc_s = 3.0;
  wide.pet_s = 3.0;
  EXPECT_EQ(classify(input(false, false, true, kInf, kInf, 2.5), wide), Outcome::kNearMiss);  // parameters
  EXPECT_EQ(classify(input(false, false, true, 2.5), wide), Outcome::kNearMiss);
  EXPECT_EQ(classify(input(false, false, true, kInf, 2.5), wide), Outcome::kNearMiss);
}

TEST(Outcome, SeverityOrder) {
  EXPECT_LT(severity(Outcome::kSafe), severity(Outcome::kIncomplete));
  EXPECT_LT(severity(Outcome::kIncomplete), severity(Outcome::kNearMiss));
  EXPECT_LT(severity(Outcome::kNearMiss), severity(Outcome::kDeadlock));
  EXPECT_LT(severity(Outcome::kDeadlock), severity(Outcome::kCrash));
}

TEST(Outcome, NamesRoundTrip) {
  for (Outcome o : kAllOutcomes) {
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
