#include "sim/core/rng.h"

#include <cmath>

#include "sim/core/check.h"

namespace autocast {
namespace {
constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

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

// xoshiro256** (Blackman, Vigna 2018).
std::uint64_t RngStream::next_u64() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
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

double RngStream::exponential(double rate) {
  AC_CHECK(rate > 0.0);
  return -std::log1p(-uniform01()) / rate;
}

double RngStream::rayleigh_power() { return exponential(1.0); }

}  // namespace autocast
