#include "sim/core/rng.h"

#include <cmath>

#include "sim/core/check.h"

namespace autocast {
RngStream::RngStream(std::uint64_t run_seed, std::string_view component, std::uint64_t entity) {
  std::uint64_t mix = run_seed;
  std::uint64_t a = splitmix64(mix) ^ fnv1a64(component);
  std::uint64_t b = splitmix64(a) ^ (entity * 0xD1B54A32D192ED03ull);
  seed_from(splitmix64(b));
}

RngStream::RngStream(std::uint64_t seed) { seed_from(seed); }

void RngStream::seed_from(std::uint64_t seed) {
  std::uint64_t st = seed;
  for (auto& w : s_) w = splitmix64(st);
}

double RngStream::uniform01() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

double RngStream::uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }

std::int64_t RngStream::uniform_int(std::int64_t lo, std::int64_t hi) {
  AC_CHECK_LE(lo, hi);
  const std::uint64_t range = static_cast<std::uint64_t>(hi - lo) + 1;
  if (range == 0) return static_cast<std::int64_t>(next_u64());  // full 64-bit range
  const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % range);
  std::uint64_t x;
  do { x = next_u64(); } while (x >= limit);
  return lo + static_cast<std::int64_t>(x % range);
}

bool RngStream::bernoulli(double p) { return uniform01() < p; }

double RngStream::normal(double mean, double stddev) {
  if (has_spare_normal_) {
    has_spare_normal_ = false;
    return mean + stddev * spare_normal_;
  }
  double u, v, s;
  do {
    u = 2.0 * uniform01() - 1.0;
    v = 2.0 * uniform01() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * std::log(s) / s);
  spare_normal_ = v * f;
  has_spare_normal_ = true;
  return mean + stddev * u * f;
}

// Layers of equal area v over f(x) = exp(-x^2 / 2) (Marsaglia, Tsang 2000, J. Stat. Softw. 5(8),
// Section 3): x[1] = r is the base strip's right edge, x[0] = v / f(r) the width that gives the base
// strip (its rectangle and the tail beyond r) the same area, x[i + 1] = f^-1(v / x[i] + f(x[i])),
// x[128] = 0.
ZigguratLayers::ZigguratLayers() {
  auto pdf = [](double t) { return std::exp(-0.5 * t * t); };
  x[0] = kV / pdf(kR);
  x[1] = kR;
  for (int i = 1; i < kLayers - 1; ++i) x[i + 1] = std::sqrt(-2.0 * std::log(kV / x[i] + pdf(x[i])));
  x[kLayers] = 0.0;
  for (int i = 0; i <= kLayers; ++i) f[i] = pdf(x[i]);
}
const ZigguratLayers kZigguratNormal;

double RngStream::ziggurat_edge(int i, double x, double sign) {
  const ZigguratLayers& z = kZigguratNormal;
  if (i == 0) {  // the tail beyond r (Marsaglia 1964)
    double a, b;
    do {
      a = -std::log1p(-uniform01()) / ZigguratLayers::kR;
      b = -std::log1p(-uniform01());
    } while (b + b < a * a);
    return sign * (ZigguratLayers::kR + a);
  }
  // The wedge between the rectangle and the curve: accept under f, else draw afresh.
  if (z.f[i] + uniform01() * (z.f[i + 1] - z.f[i]) < std::exp(-0.5 * x * x)) return sign * x;
  return ziggurat_normal();
}

void RngStream::ziggurat_normals(std::span<double> out) {
  const ZigguratLayers& z = kZigguratNormal;
  std::uint64_t s0 = s_[0], s1 = s_[1], s2 = s_[2], s3 = s_[3];
  auto rotl = [](std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); };
  for (double& v : out) {
    // next_u64() and ziggurat_normal()'s fast path on the local state.
    const std::uint64_t bits = rotl(s1 * 5, 7) * 9;
    const std::uint64_t t = s1 << 17;
    s2 ^= s0;
    s3 ^= s1;
    s1 ^= s2;
    s0 ^= s3;
    s2 ^= t;
    s3 = rotl(s3, 45);
    const int i = static_cast<int>(bits & 127u);
    const double x = static_cast<double>(bits >> 11) * 0x1.0p-53 * z.x[i];
    if (x < z.x[i + 1]) {
      v = ziggurat_signed(x, bits);
      continue;
    }
    // The edge (1.2% of draws) takes further draws from the member stream: hand the state over and back.
    s_[0] = s0; s_[1] = s1; s_[2] = s2; s_[3] = s3;
    v = ziggurat_edge(i, x, (bits & 128u) ? -1.0 : 1.0);
    s0 = s_[0]; s1 = s_[1]; s2 = s_[2]; s3 = s_[3];
  }
  s_[0] = s0; s_[1] = s1; s_[2] = s2; s_[3] = s3;
}

double RngStream::exponential(double rate) {
  AC_CHECK(rate > 0.0);
  return -std::log1p(-uniform01()) / rate;
}

double RngStream::rayleigh_power() { return exponential(1.0); }

}  // namespace autocast
