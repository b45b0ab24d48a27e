// Path loss of V2V links: TR 37.885 Table 6.2.1-1 (highway / urban; LOS, NLOSv, NLOS), TR 36.885 /
// WINNER+ B1 (LOS and Manhattan street-corner NLOS) and free space. Formulas and their provenance:
// shared/reference/channel.md §1. All functions return the *median* loss (no shadowing); the
// NLOSv blocker loss is split into its distribution (mean/std) and a sampler so callers choose.
#pragma once

#include <string_view>

#include "sim/core/rng.h"
#include "sim/core/status.h"

namespace autocast::radio {

enum class PathLossModel { kTr37885Highway, kTr37885Urban, kTr36885B1, kFreeSpace };
enum class LinkState { kLos, kNlosv, kNlos };

const char* pathloss_model_name(PathLossModel m);  // CLI spelling: "tr37885-highway", ...
const char* link_state_name(LinkState s);          // "los", "nlosv", "nlos"
Expected<PathLossModel> parse_pathloss_model(std::string_view s);
Expected<LinkState> parse_link_state(std::string_view s);

struct PathLossParams {
  double freq_ghz = 5.9;               // carrier (channel.md defaults)
  double tx_antenna_height_m = 1.5;    // channel.md defaults
  double rx_antenna_height_m = 1.5;
  // WINNER+ B1 effective antenna height h' = h - environment height. 1.0 m as WiLabV2Xsim /
  // TR 36.885-style code (h' = 0.5 m, d_BP = 19.7 m at 5.9 GHz); the UMH C-V2X model uses 0.
  double b1_environment_height_m = 1.0;
  bool b1_free_space_floor = false;    // UMH get_PL_SH.m: PL = max(PL, 20log10 d + 46.4 + 20log10(fc/5))
  double b1_min_distance_m = 3.0;      // B1 is valid from 3 m; shorter distances are clipped
  double blocker_height_m = 1.6;       // TR 37.885 blocker: 1.6 m car types 1/2, 3 m truck
  bool operator==(const PathLossParams&) const = default;
};

// Checks ranges (frequency > 0, heights > 0, B1 effective heights > 0). Error names the field.
Status validate(const PathLossParams& p);

// Friis free space: 20 log10(4 pi d f / c).
double free_space_db(double d_m, double freq_ghz);

// TR 37.885 Table 6.2.1-1, d = 3D distance (m), fc in GHz.
double tr37885_highway_los_db(double d_m, double freq_ghz);  // 32.4 + 20 log10 d + 20 log10 fc
double tr37885_urban_los_db(double d_m, double freq_ghz);    // 38.77 + 16.7 log10 d + 18.2 log10 fc
double tr37885_nlos_db(double d_m, double freq_ghz);         // 36.85 + 30 log10 d + 18.9 log10 fc

// TR 37.885 §6.2.1 blocker loss of an NLOSv link: A = max(0, N(mean, std)) dB.
struct BlockerLoss {
  double mean_db = 0.0;
  double std_db = 0.0;
  bool operator==(const BlockerLoss&) const = default;
};
BlockerLoss tr37885_blocker_loss(double d_m, double h_tx_m, double h_rx_m, double h_blocker_m);
double sample_blocker_loss_db(const BlockerLoss& b, RngStream& rng);
// Same, from a standard normal z the caller keeps per link (so the loss is stable over time).
double blocker_loss_from_normal_db(const BlockerLoss& b, double z);

// WINNER+ B1 as TR 36.885 uses it (channel.md §1a). d clipped to b1_min_distance_m.
double b1_breakpoint_m(const PathLossParams& p);
double b1_los_db(double d_m, const PathLossParams& p);
// Manhattan street-corner NLOS: d1 along the Tx street to the crossing, d2 along the Rx street.
double b1_nlos_db(double d1_m, double d2_m, const PathLossParams& p);

// Median path loss of `model` in `state` at 3D distance d (m): LOS formula; NLOSv = LOS + mean
// blocker loss (TR 37.885 blocker model, also applied on top of B1 and free space, as WiLabV2Xsim's
// NLOSv option does on free space); NLOS = TR 37.885 NLOS for both 37.885 scenarios (ns-3 highway
// inherits the urban NLOS formula), B1 Manhattan NLOS with d1 = d2 = d/2 (d = route distance).
// Free space has no NLOS formula. Errors: d <= 0 or not finite, free-space NLOS, bad params.
Expected<double> median_pathloss_db(PathLossModel model, LinkState state, double d_m,
                                    const PathLossParams& p);

// The same with an explicit blocker loss (NLOSv) and no error checks: the per-link hot path.
double pathloss_db(PathLossModel model, LinkState state, double d_m, const PathLossParams& p,
                   double blocker_loss_db);

}  // namespace autocast::radio
