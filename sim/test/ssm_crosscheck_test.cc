// Cross-check of our surrogate safety measures against SUMO's own SSM device (sim/ssm_crosscheck.h):
// two SUMO-driven cars crossing the intersection worlds' junction 1, 2 and 3 s apart; our PET must be
// within kSsmCrossCheckPetTolS of SUMO's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "sim/ssm_crosscheck.h"

namespace autocast::sim {
namespace {

TEST(SsmCrossCheck, PetAgreesWithSumosDevice) {
  int compared = 0;
  for (double delay : {1.0, 2.0, 3.0}) {
    auto p = ssm_crosscheck(delay);
    ASSERT_TRUE(p.ok()) << p.error().message;
    std::printf("collider %.1f s later: ours TTC %.2f PET %.2f | SUMO TTC %s PET %s\n", delay, p->ours.min_ttc_s,
                p->ours.pet_s, p->sumo.min_ttc_s ? std::to_string(*p->sumo.min_ttc_s).c_str() : "NA",
                p->sumo.pet_s ? std::to_string(*p->sumo.pet_s).c_str() : "NA");
    ASSERT_TRUE(p->sumo.found) << delay << ": SUMO logged no ego-collider conflict";
    ASSERT_TRUE(p->sumo.pet_s.has_value()) << delay;
    ASSERT_TRUE(std::isfinite(p->ours.pet_s)) << delay;
    EXPECT_NEAR(p->ours.pet_s, *p->sumo.pet_s, kSsmCrossCheckPetTolS) << delay;
    // TTC is not compared (see sim/ssm_crosscheck.h).
    ++compared;
  }
  EXPECT_EQ(compared, 3);
}

}  // namespace
}  // namespace autocast::sim
