// Correlated log-normal shadowing (channel.md §1a/§1b): one value per unordered vehicle pair, so a
// link is symmetric, updated with the Gudmundson AR(1) rule over the distance moved,
//   S_new = exp(-dUpdate/D_corr) S_old + sqrt(1 - exp(-2 dUpdate/D_corr)) N(0, sigma^2)   [dB].
// The state is a plain value owned by the caller (the medium keeps one per run). We store the
// unit-variance process z and scale by the current sigma, so a state change (LOS -> NLOS, other
// sigma) keeps the correlation.
#pragma once

#include <cstdint>
#include <vector>

#include "radio_models/pathloss.h"
#include "sim/core/rng.h"

namespace autocast::radio {

struct ShadowingParams {
  double sigma_db = 3.0;          // log-normal std
  double decorrelation_m = 25.0;  // D_corr
  bool operator==(const ShadowingParams&) const = default;
};

// Per model and state: TR 37.885 (ns-3, Table 6.2.3-1): 3 dB LOS/NLOSv, 4 dB NLOS; 10 m LOS, 13 m
// NLOSv/NLOS. TR 36.885 / B1: 3 dB LOS, 4 dB NLOS; 25 m highway (WiLabV2Xsim). Free space: none.
ShadowingParams shadowing_params(PathLossModel model, LinkState state);

class ShadowingState {
 public:
  explicit ShadowingState(int n_nodes);
  int n_nodes() const { return n_; }
  // Index of the unordered pair {i, j}, i != j.
  std::size_t link_index(int i, int j) const;
  bool initialized(int i, int j) const { return init_[link_index(i, j)] != 0; }
  double z(int i, int j) const { return z_[link_index(i, j)]; }

  // AR(1) step of link {i, j} over `moved_m` and returns S in dB; draws z ~ N(0,1) on first use.
  double update(int i, int j, double moved_m, const ShadowingParams& p, RngStream& rng);
  // Copies the links {i, j} that both states have (i, j < min of the two sizes).
  void copy_links_from(const ShadowingState& other);
  // Node i is another vehicle now: its links draw z afresh on their next update.
  void reset_node(int i);
  // Current value in dB without advancing (0 before the first update).
  double value_db(int i, int j, const ShadowingParams& p) const { return p.sigma_db * z(i, j); }

  bool operator==(const ShadowingState&) const = default;

 private:
  int n_ = 0;
  std::vector<double> z_;
  std::vector<std::uint8_t> init_;
};

// Optional fast fading: power gain in dB of a unit-mean Rayleigh channel, 10 log10(Exp(1)).
double rayleigh_fading_db(RngStream& rng);

}  // namespace autocast::radio
