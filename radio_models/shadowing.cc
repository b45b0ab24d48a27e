#include "radio_models/shadowing.h"

#include <algorithm>
#include <cmath>

#include "sim/core/check.h"

namespace autocast::radio {

ShadowingParams shadowing_params(PathLossModel model, LinkState state) {
  switch (model) {
    case PathLossModel::kTr37885Highway:
    case PathLossModel::kTr37885Urban:
      // TR 37.885 Table 6.2.1-1 (sigma) and Table 6.2.3-1 (correlation), as ns-3 codes them.
      if (state == LinkState::kLos) return {3.0, 10.0};
      return {state == LinkState::kNlos ? 4.0 : 3.0, 13.0};
    case PathLossModel::kTr36885B1:
      // TR 36.885-style (WiLabV2Xsim computeChannelGain.m): 3 dB LOS, 4 dB NLOS, D_corr 25 m highway.
      return {state == LinkState::kNlos ? 4.0 : 3.0, 25.0};
    case PathLossModel::kFreeSpace: return {0.0, 25.0};
  }
  return {};
}

ShadowingState::ShadowingState(int n_nodes) : n_(n_nodes) {
  AC_CHECK_GE(n_nodes, 0);
  const std::size_t links = static_cast<std::size_t>(n_nodes) * static_cast<std::size_t>(std::max(0, n_nodes - 1)) / 2;
  z_.assign(links, 0.0);
  init_.assign(links, 0);
}

std::size_t ShadowingState::link_index(int i, int j) const {
  AC_CHECK(i != j && i >= 0 && j >= 0 && i < n_ && j < n_);
  const auto a = static_cast<std::size_t>(std::min(i, j));
  const auto b = static_cast<std::size_t>(std::max(i, j));
  // Row-major upper triangle without the diagonal: row a starts at a*(2n - a - 1)/2.
  return a * (2 * static_cast<std::size_t>(n_) - a - 1) / 2 + (b - a - 1);
}

void ShadowingState::copy_links_from(const ShadowingState& other) {
  const int n = std::min(n_, other.n_);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      z_[link_index(i, j)] = other.z_[other.link_index(i, j)];
      init_[link_index(i, j)] = other.init_[other.link_index(i, j)];
    }
}

void ShadowingState::reset_node(int i) {
  for (int j = 0; j < n_; ++j) {
    if (j == i) continue;
    z_[link_index(i, j)] = 0.0;
    init_[link_index(i, j)] = 0;
  }
}

// Gudmundson AR(1), WiLabV2Xsim computeChannelGain.m (channel.md §1a), on the unit-variance process.
double ShadowingState::update(int i, int j, double moved_m, const ShadowingParams& p, RngStream& rng) {
  const std::size_t k = link_index(i, j);
  if (!init_[k]) {
    z_[k] = rng.normal();
    init_[k] = 1;
  } else if (moved_m > 0.0) {
    const double a = std::exp(-moved_m / p.decorrelation_m);
    z_[k] = a * z_[k] + std::sqrt(1.0 - a * a) * rng.normal();
  }
  return p.sigma_db * z_[k];
}

double rayleigh_fading_db(RngStream& rng) {
  return 10.0 * std::log10(std::max(rng.rayleigh_power(), 1e-12));
}

}  // namespace autocast::radio
