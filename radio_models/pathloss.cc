#include "radio_models/pathloss.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace autocast::radio {
namespace {
constexpr double kSpeedOfLightMps = 299'792'458.0;
}  // namespace

const char* pathloss_model_name(PathLossModel m) {
  switch (m) {
    case PathLossModel::kTr37885Highway: return "tr37885-highway";
    case PathLossModel::kTr37885Urban: return "tr37885-urban";
    case PathLossModel::kTr36885B1: return "tr36885-b1";
    case PathLossModel::kFreeSpace: return "freespace";
  }
  return "?";
}

const char* link_state_name(LinkState s) {
  switch (s) {
    case LinkState::kLos: return "los";
    case LinkState::kNlosv: return "nlosv";
    case LinkState::kNlos: return "nlos";
  }
  return "?";
}

Expected<PathLossModel> parse_pathloss_model(std::string_view s) {
  for (auto m : {PathLossModel::kTr37885Highway, PathLossModel::kTr37885Urban, PathLossModel::kTr36885B1,
                 PathLossModel::kFreeSpace}) {
    if (s == pathloss_model_name(m)) return m;
  }
  return Error{"unknown path loss model '" + std::string(s) +
               "' (expected tr37885-highway, tr37885-urban, tr36885-b1 or freespace)"};
}

Expected<LinkState> parse_link_state(std::string_view s) {
  for (auto st : {LinkState::kLos, LinkState::kNlosv, LinkState::kNlos}) {
    if (s == link_state_name(st)) return st;
  }
  return Error{"unknown link state '" + std::string(s) + "' (expected los, nlosv or nlos)"};
}

Status validate(const PathLossParams& p) {
  if (!(p.freq_ghz > 0.0) || !std::isfinite(p.freq_ghz))
    return Error{"freq_ghz = " + std::to_string(p.freq_ghz) + " must be > 0"};
  if (!(p.tx_antenna_height_m > 0.0) || !(p.rx_antenna_height_m > 0.0))
    return Error{"antenna heights must be > 0 m"};
  if (!(p.tx_antenna_height_m - p.b1_environment_height_m > 0.0) ||
      !(p.rx_antenna_height_m - p.b1_environment_height_m > 0.0))
    return Error{"b1_environment_height_m = " + std::to_string(p.b1_environment_height_m) +
                 " must be below both antenna heights (effective height h' = h - env must be > 0)"};
  if (!(p.blocker_height_m >= 0.0)) return Error{"blocker_height_m must be >= 0"};
  return ok_status();
}

double free_space_db(double d_m, double freq_ghz) {
  return 20.0 * std::log10(4.0 * std::numbers::pi * d_m * freq_ghz * 1e9 / kSpeedOfLightMps);
}

// TR 37.885 Table 6.2.1-1, highway LOS.
double tr37885_highway_los_db(double d_m, double fc) { return 32.4 + 20.0 * std::log10(d_m) + 20.0 * std::log10(fc); }
// TR 37.885 Table 6.2.1-1, urban LOS.
double tr37885_urban_los_db(double d_m, double fc) { return 38.77 + 16.7 * std::log10(d_m) + 18.2 * std::log10(fc); }
// TR 37.885 Table 6.2.1-1, urban NLOS (ns-3 uses it for highway NLOS as well).
double tr37885_nlos_db(double d_m, double fc) { return 36.85 + 30.0 * std::log10(d_m) + 18.9 * std::log10(fc); }

// TR 37.885 v15.2.0 §6.2.1 blocker loss (channel.md §1b): three height cases.
BlockerLoss tr37885_blocker_loss(double d_m, double h_tx_m, double h_rx_m, double h_blocker_m) {
  const double excess = std::max(0.0, 15.0 * std::log10(d_m) - 41.0);
  if (std::min(h_tx_m, h_rx_m) > h_blocker_m) return {0.0, 0.0};
  if (std::max(h_tx_m, h_rx_m) < h_blocker_m) return {9.0 + excess, 4.5};
  return {5.0 + excess, 4.0};
}

// The TR's "log-normal" read as Gaussian in dB clipped at 0 (channel.md §1b note on ns-3).
double blocker_loss_from_normal_db(const BlockerLoss& b, double z) { return std::max(0.0, b.mean_db + b.std_db * z); }
double sample_blocker_loss_db(const BlockerLoss& b, RngStream& rng) { return blocker_loss_from_normal_db(b, rng.normal()); }

// channel.md §1a: d_BP = 4 h'_tx h'_rx fc[Hz] / c.
double b1_breakpoint_m(const PathLossParams& p) {
  const double ht = p.tx_antenna_height_m - p.b1_environment_height_m;
  const double hr = p.rx_antenna_height_m - p.b1_environment_height_m;
  return 4.0 * ht * hr * p.freq_ghz * 1e9 / 3e8;  // c = 3e8 as in the B1 implementations
}

// WINNER+ B1 LOS (TR 36.885 V2V), channel.md §1a.
double b1_los_db(double d_m, const PathLossParams& p) {
  const double d = std::max(d_m, p.b1_min_distance_m);
  const double fc = p.freq_ghz;
  const double ht = p.tx_antenna_height_m - p.b1_environment_height_m;
  const double hr = p.rx_antenna_height_m - p.b1_environment_height_m;
  double pl;
  if (d < b1_breakpoint_m(p)) {
    pl = 22.7 * std::log10(d) + 27.0 + 20.0 * std::log10(fc);
  } else {
    pl = 40.0 * std::log10(d) + 7.56 - 17.3 * std::log10(ht) - 17.3 * std::log10(hr) + 2.7 * std::log10(fc);
  }
  if (p.b1_free_space_floor) pl = std::max(pl, 20.0 * std::log10(d) + 46.4 + 20.0 * std::log10(fc / 5.0));
  return pl;
}

// WINNER+ B1 Manhattan NLOS, channel.md §1a: PL = min(PL(d1,d2), PL(d2,d1)),
// PL(dk,dl) = PL_LOS(dk) + 17.3 - 12.5 nj + 10 nj log10(dl) + 3 log10(fc), nj = max(2.8 - 0.0024 dk, 1.84).
double b1_nlos_db(double d1_m, double d2_m, const PathLossParams& p) {
  const auto one = [&](double dk, double dl) {
    dk = std::max(dk, p.b1_min_distance_m);
    dl = std::max(dl, p.b1_min_distance_m);
    const double nj = std::max(2.8 - 0.0024 * dk, 1.84);
    return b1_los_db(dk, p) + 17.3 - 12.5 * nj + 10.0 * nj * std::log10(dl) + 3.0 * std::log10(p.freq_ghz);
  };
  return std::min(one(d1_m, d2_m), one(d2_m, d1_m));
}

namespace {
double los_db(PathLossModel model, double d_m, const PathLossParams& p) {
  switch (model) {
    case PathLossModel::kTr37885Highway: return tr37885_highway_los_db(d_m, p.freq_ghz);
    case PathLossModel::kTr37885Urban: return tr37885_urban_los_db(d_m, p.freq_ghz);
    case PathLossModel::kTr36885B1: return b1_los_db(d_m, p);
    case PathLossModel::kFreeSpace: return free_space_db(d_m, p.freq_ghz);
  }
  return 0.0;
}
}  // namespace

double pathloss_db(PathLossModel model, LinkState state, double d_m, const PathLossParams& p,
                   double blocker_loss_db) {
  switch (state) {
    case LinkState::kLos: return los_db(model, d_m, p);
    case LinkState::kNlosv: return los_db(model, d_m, p) + blocker_loss_db;  // TR 37.885: PL_LOS + A
    case LinkState::kNlos:
      if (model == PathLossModel::kTr36885B1) return b1_nlos_db(0.5 * d_m, 0.5 * d_m, p);
      if (model == PathLossModel::kFreeSpace) return los_db(model, d_m, p);  // rejected by the checked API
      return tr37885_nlos_db(d_m, p.freq_ghz);
  }
  return 0.0;
}

Expected<double> median_pathloss_db(PathLossModel model, LinkState state, double d_m, const PathLossParams& p) {
  if (!(d_m > 0.0) || !std::isfinite(d_m))
    return Error{"distance " + std::to_string(d_m) + " m must be a positive number"};
  AC_TRY(validate(p));
  if (model == PathLossModel::kFreeSpace && state == LinkState::kNlos)
    return Error{"model freespace has no NLOS formula (use state los or nlosv)"};
  // Median of max(0, N(mu, sigma)) is mu for mu >= 0, so the median NLOSv loss adds the mean.
  const double a = state == LinkState::kNlosv
                       ? tr37885_blocker_loss(d_m, p.tx_antenna_height_m, p.rx_antenna_height_m, p.blocker_height_m).mean_db
                       : 0.0;
  return pathloss_db(model, state, d_m, p, a);
}

}  // namespace autocast::radio
