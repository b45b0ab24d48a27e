// Cross-check of our surrogate safety measures against SUMO's own SSM device (device.ssm) on the same
// trajectories: SUMO drives two cars through the intersection worlds' junction (the ego south to
// north, the collider west to east `delay_s` later, both at constant speed, ignoring the signals and
// each other), with device.ssm on; we measure on the same snapshots. SUMO measures on lane geometry
// (conflict entry / exit along the lanes), we on oriented boxes and a 0.25 m raster of the swept
// paths, so the two agree within a stated tolerance, not exactly. Used by
// sim/test/ssm_crosscheck_test.cc and `autocast validate`. Starts libsumo: one at a time per process.
#pragma once

#include <optional>

#include "results/ssm.h"
#include "sim/core/status.h"

namespace autocast::sim {

// PET agreement: SUMO's conflict area is the lanes' crossing area (lane widths), ours the overlap of
// the boxes' swept paths (vehicle widths); PET is the gap between one leaving and the other entering,
// so the two areas' edges move both ends alike and mostly cancel.
inline constexpr double kSsmCrossCheckPetTolS = 0.15;

struct SumoSsm {
  std::optional<double> min_ttc_s;
  std::optional<double> pet_s;
  bool found = false;  // SUMO logged an ego-collider conflict
};

struct SsmCrossCheck {
  double delay_s = 0.0;
  results::SsmSummary ours;
  SumoSsm sumo;
};

// TTC is not comparable: SUMO's crossing TTC takes the lanes' conflict area, so two cars that would
// pass a second apart still have one; ours takes the boxes, which never meet at constant velocity.
// (SUMO's device aborts on vehicles placed with moveToXY, as the scenario runs do, so the scenario
// runs themselves cannot be cross-checked.)
Expected<SsmCrossCheck> ssm_crosscheck(double delay_s);

}  // namespace autocast::sim
