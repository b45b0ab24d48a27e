// Shadowing statistics with fixed seeds: sample std, AR(1) autocorrelation at the decorrelation
// distance, symmetry per link; Rayleigh fading mean power.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "radio_models/medium.h"
#include "radio_models/shadowing.h"

namespace autocast::radio {
namespace {

double mean(const std::vector<double>& v) { double s = 0; for (double x : v) s += x; return s / v.size(); }
double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}
double corr(const std::vector<double>& a, const std::vector<double>& b) {
  const double ma = mean(a), mb = mean(b);
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

struct SigmaCase { double sigma_db; double dcorr_m; };
class ShadowingStats : public ::testing::TestWithParam<SigmaCase> {};

// 200 nodes = 19900 independent links: std within 3 %; after one step of D_corr the correlation is
// e^-1 = 0.368 within 0.02 (std error ~0.006 for 19900 pairs).
TEST_P(ShadowingStats, StdAndCorrelationAtDecorrelationDistance) {
  const auto [sigma, dcorr] = GetParam();
  const ShadowingParams p{sigma, dcorr};
  ShadowingState st(200);
  RngStream rng(42);
  std::vector<double> s0, s1;
  for (int i = 0; i < 200; ++i)
    for (int j = i + 1; j < 200; ++j) s0.push_back(st.update(i, j, 0.0, p, rng));
  for (int i = 0; i < 200; ++i)
    for (int j = i + 1; j < 200; ++j) s1.push_back(st.update(i, j, dcorr, p, rng));
  EXPECT_NEAR(stddev(s0), sigma, 0.03 * sigma);
  EXPECT_NEAR(stddev(s1), sigma, 0.03 * sigma);
  EXPECT_NEAR(mean(s0), 0.0, 0.05 * sigma);
  EXPECT_NEAR(corr(s0, s1), std::exp(-1.0), 0.02);
}
INSTANTIATE_TEST_SUITE_P(Models, ShadowingStats, ::testing::Values(SigmaCase{3.0, 25.0}, SigmaCase{4.0, 13.0}, SigmaCase{3.0, 10.0}));

// One link moved in 1 m steps for 200 km: autocorrelation at lag D_corr is e^-1 within 0.04
// (about 8000 decorrelation lengths), std within 3 %.
TEST(Shadowing, AutocorrelationAlongOneLink) {
  const ShadowingParams p{3.0, 25.0};
  ShadowingState st(2);
  RngStream rng(7);
  std::vector<double> s;
  for (int k = 0; k < 200000; ++k) s.push_back(st.update(0, 1, 1.0, p, rng));
  std::vector<double> a(s.begin(), s.end() - 25), b(s.begin() + 25, s.end());
  EXPECT_NEAR(corr(a, b), std::exp(-1.0), 0.04);
  EXPECT_NEAR(stddev(s), 3.0, 0.09);
}

TEST(Shadowing, SymmetricPerLink) {
  ShadowingState st(5);
  RngStream rng(3);
  EXPECT_EQ(st.link_index(1, 3), st.link_index(3, 1));
  const double v = st.update(3, 1, 0.0, {3.0, 25.0}, rng);
  EXPECT_DOUBLE_EQ(st.value_db(1, 3, {3.0, 25.0}), v);
  EXPECT_DOUBLE_EQ(st.value_db(3, 1, {3.0, 25.0}), v);
  // Distinct pairs have distinct slots covering 0..n(n-1)/2-1.
  std::vector<int> seen(10, 0);
  for (int i = 0; i < 5; ++i)
    for (int j = i + 1; j < 5; ++j) ++seen[st.link_index(i, j)];
  for (int c : seen) EXPECT_EQ(c, 1);

  MediumConfig mc;
  mc.state_source = LinkStateSource::kProbability;
  Medium m(6, mc);
  std::vector<Eigen::Vector3d> pos;
  for (int i = 0; i < 6; ++i) pos.emplace_back(37.0 * i, 3.0 * (i % 2), 1.5);
  m.update_links(pos);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      if (i != j) {
        EXPECT_DOUBLE_EQ(m.rx_power_dbm(i, j, 23.0), m.rx_power_dbm(j, i, 23.0));
      }
}

TEST(Shadowing, SigmaPerModelAndState) {
  EXPECT_EQ(shadowing_params(PathLossModel::kTr37885Highway, LinkState::kLos), (ShadowingParams{3.0, 10.0}));
  EXPECT_EQ(shadowing_params(PathLossModel::kTr37885Urban, LinkState::kNlos), (ShadowingParams{4.0, 13.0}));
  EXPECT_EQ(shadowing_params(PathLossModel::kTr36885B1, LinkState::kLos), (ShadowingParams{3.0, 25.0}));
}

TEST(Fading, RayleighHasUnitMeanPower) {
  RngStream rng(11);
  double s = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) s += std::pow(10.0, rayleigh_fading_db(rng) / 10.0);
  EXPECT_NEAR(s / n, 1.0, 0.02);  // std error 1/sqrt(n) = 0.003
}

}  // namespace
}  // namespace autocast::radio
