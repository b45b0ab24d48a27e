// Reference values of the path-loss models: the median loss of each model and link state at six
// distances, computed by hand (python) from the formulas of TR 37.885 Table 6.2.1-1 (highway, urban),
// TR 36.885 / WINNER+ B1 and free space as reference/channel.md writes them, and channel.md §1a's
// own B1 figures. radio_models/test/pathloss_test.cc asserts them; `autocast validate` reports them.
#pragma once

#include <array>
#include <vector>

#include "radio_models/pathloss.h"

namespace autocast::radio {

inline constexpr double kPathLossReferenceTolDb = 0.01;
inline constexpr std::array<double, 6> kPathLossReferenceDistances{10, 50, 100, 300, 500, 1000};

// Median loss at 5.9 GHz, antennas 1.5 m, car blocker 1.6 m (mu_a = 9 + max(0, 15 log10 d - 41)).
struct PathLossReferenceCase {
  PathLossModel model;
  LinkState state;
  double env_height_m;  // B1 environment height
  std::array<double, 6> expected_db;
};
const std::vector<PathLossReferenceCase>& pathloss_reference_cases();

// channel.md §1a: WINNER+ B1 LOS at 300 m, 5.9 GHz, antennas 1.5 m: 102.6 dB with h' = 1.5 m
// (environment height 0) and 119.1 dB with h' = 0.5 m (environment height 1), to 0.05 dB.
struct B1Figure {
  double env_height_m;
  double d_m;
  double expected_db;
};
inline constexpr double kB1FigureTolDb = 0.05;
const std::vector<B1Figure>& b1_channel_md_figures();

}  // namespace autocast::radio
