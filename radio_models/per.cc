#include "radio_models/per.h"

#include <cmath>
#include <string>

namespace autocast::radio {

const char* radio_tech_name(RadioTech t) { return t == RadioTech::kLteV2x ? "lte-v2x" : "802.11p"; }
const char* per_scenario_name(PerScenario s) {
  switch (s) {
    case PerScenario::kHighwayLos: return "highway-los";
    case PerScenario::kHighwayNlos: return "highway-nlos";
    case PerScenario::kUrbanLos: return "urban-los";
  }
  return "?";
}

std::span<const PerReference> per_reference_table() {
  using enum RadioTech;
  using enum PerScenario;
  // channel.md §2b: crossing points of the WiLabV2Xsim PER tables (linear interpolation there).
  static const PerReference kTable[] = {
      {kLteV2x, 4, 350, kHighwayLos, {-3.2, -1.6, 0.1, 1.9}},
      {kLteV2x, 5, 190, kHighwayLos, {-2.2, -0.4, 1.9, 3.9}},
      {kLteV2x, 7, 350, kHighwayLos, {0.3, 2.0, 4.1, 6.2}},
      {kLteV2x, 9, 350, kHighwayLos, {5.2, 7.6, 10.5, 13.4}},
      {kLteV2x, 11, 350, kHighwayLos, {3.2, 5.2, 7.5, 9.9}},
      {kLteV2x, 7, 350, kHighwayNlos, {4.2, 5.7, 7.3, 8.8}},
      {kLteV2x, 7, 350, kUrbanLos, {1.0, 2.8, 4.9, 6.9}},
      {kIeee80211p, 0, 350, kHighwayLos, {-3.8, -2.0, 0.0, 2.0}},
      {kIeee80211p, 2, 350, kHighwayLos, {-0.8, 1.0, 3.2, 5.3}},
      {kIeee80211p, 4, 350, kHighwayLos, {5.1, 6.9, 9.1, 11.5}},
      {kIeee80211p, 2, 350, kHighwayNlos, {2.9, 4.7, 6.8, 8.6}},
      {kIeee80211p, 2, 350, kUrbanLos, {0.1, 1.9, 3.9, 5.8}},
  };
  return kTable;
}

namespace {
double logit_of_per(double p) { return std::log((1.0 - p) / p); }  // = k (s - s50)
}  // namespace

double LogisticPer::per(double s) const {
  const double k = s < sinr50_db ? slope_low_per_db : slope_high_per_db;
  return 1.0 / (1.0 + std::exp(k * (s - sinr50_db)));
}

double LogisticPer::sinr_for_per(double p) const {
  const double x = logit_of_per(p);
  return sinr50_db + x / (x < 0.0 ? slope_low_per_db : slope_high_per_db);
}

LogisticPer fit_logistic(const PerReference& ref) {
  LogisticPer c;
  c.sinr50_db = ref.sinr_db[1];
  // Below s50 one point (90 %): solve exactly.
  c.slope_low_per_db = logit_of_per(0.9) / (ref.sinr_db[0] - c.sinr50_db);
  // Above: least squares through the origin of x = k (s - s50) over the 10 % and 1 % points.
  double sxy = 0.0, sxx = 0.0;
  for (int i = 2; i < 4; ++i) {
    const double ds = ref.sinr_db[i] - c.sinr50_db;
    const double x = logit_of_per(kPerCrossings[i]);
    sxy += ds * x;
    sxx += ds * ds;
  }
  c.slope_high_per_db = sxy / sxx;
  return c;
}

Expected<PerModel> PerModel::logistic(RadioTech tech, int mcs, PerScenario scenario) {
  const PerReference* fallback = nullptr;
  std::string have;
  for (const auto& r : per_reference_table()) {
    if (r.tech != tech) continue;
    if (r.scenario == PerScenario::kHighwayLos) {
      if (!have.empty()) have.push_back(',');
      have.append(std::to_string(r.mcs));
    }
    if (r.mcs != mcs) continue;
    if (r.scenario == scenario) {
      PerModel m;
      m.kind_ = PerKind::kLogistic;
      m.curve_ = fit_logistic(r);
      return m;
    }
    if (r.scenario == PerScenario::kHighwayLos) fallback = &r;
  }
  if (fallback) {
    PerModel m;
    m.kind_ = PerKind::kLogistic;
    m.curve_ = fit_logistic(*fallback);
    return m;
  }
  return Error{std::string("no PER curve for ") + radio_tech_name(tech) + " MCS " + std::to_string(mcs) +
               " (curves exist for MCS " + have + "; or use the threshold PER model)"};
}

Expected<PerModel> PerModel::threshold_lte(int bytes, int n_data_prb) {
  if (bytes <= 0) return Error{"packet size " + std::to_string(bytes) + " B must be > 0"};
  if (n_data_prb <= 0) return Error{"number of data PRBs " + std::to_string(n_data_prb) + " must be > 0"};
  // channel.md §2a: gamma_min = 2^(eta / 0.37) - 1 (IMPLEMENTLOSS_CV2X = 0.37).
  const double eta = 8.0 * bytes / (1e-3 * n_data_prb * 180e3);
  return threshold_db(10.0 * std::log10(std::pow(2.0, eta / 0.37) - 1.0));
}

Expected<PerModel> PerModel::threshold_80211p(int mcs) {
  // channel.md §2a: SINRmin11p.m ("from u-blox"), MCS 0..7.
  static constexpr double kDb[] = {4.1, 5.6, 6.5, 9.0, 11.7, 15.5, 19.9, 22.0};
  if (mcs < 0 || mcs > 7) return Error{"802.11p MCS " + std::to_string(mcs) + " out of range (expected 0..7)"};
  return threshold_db(kDb[mcs]);
}

double FerTable::per(double sinr_db) const {
  const double x = sinr_db + ebno_offset_db;
  if (x <= ebno_db[0]) return fer[0];
  for (int i = 1; i < kPoints; ++i) {
    if (x <= ebno_db[i]) return fer[i - 1] + (fer[i] - fer[i - 1]) * (x - ebno_db[i - 1]) / (ebno_db[i] - ebno_db[i - 1]);
  }
  return fer[kPoints - 1];
}

Expected<PerModel> PerModel::goubet_80211p(double data_rate_bps, double bandwidth_hz) {
  if (!(data_rate_bps > 0.0) || !(bandwidth_hz > 0.0))
    return Error{"802.11p FER table: data rate and bandwidth must be > 0"};
  PerModel m;
  m.kind_ = PerKind::kTable;
  m.table_.ebno_db = {0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0};
  m.table_.fer = {1.0, 1.0, 0.4, 1.5e-2, 4e-3, 3e-3, 2e-3, 1e-3};
  m.table_.ebno_offset_db = 10.0 * std::log10(bandwidth_hz / data_rate_bps);
  return m;
}

PerModel PerModel::threshold_db(double gamma_min_db) {
  PerModel m;
  m.kind_ = PerKind::kThreshold;
  m.threshold_db_ = gamma_min_db;
  return m;
}

double PerModel::per(double s) const {
  if (kind_ == PerKind::kThreshold) return s >= threshold_db_ ? 0.0 : 1.0;
  if (kind_ == PerKind::kTable) return table_.per(s);
  return curve_.per(s);
}

}  // namespace autocast::radio
