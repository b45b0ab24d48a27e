// Random streams. Each component draws from its own stream, derived from (run seed, component name,
// entity id), so adding a draw in one component never shifts another's numbers. The generator is
// xoshiro256** seeded through SplitMix64; the distributions are ours because std:: distributions
// differ between standard libraries and would break cross-machine reproducibility.
#pragma once

#include <bit>
#include <cstdint>
#include <span>
#include <string_view>

namespace autocast {

// SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mixer.
constexpr std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// FNV-1a 64-bit: stable across platforms, unlike std::hash.
constexpr std::uint64_t fnv1a64(std::string_view s) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (char c : s) { h ^= static_cast<unsigned char>(c); h *= 0x100000001B3ull; }
  return h;
}

class RngStream {
 public:
  // The stream for (run seed, component, entity). Entity is e.g. a vehicle index or link id.
  RngStream(std::uint64_t run_seed, std::string_view component, std::uint64_t entity = 0);
  // A stream straight from a 64-bit seed (tests, sub-streams).
  explicit RngStream(std::uint64_t seed);

  inline std::uint64_t next_u64();
  double uniform01();                                   // [0, 1), 53 random bits
  double uniform(double lo, double hi);                 // [lo, hi)
  std::int64_t uniform_int(std::int64_t lo, std::int64_t hi);  // inclusive, unbiased (rejection)
  bool bernoulli(double p);
  double normal(double mean = 0.0, double stddev = 1.0);  // Box-Muller, polar form
  // A standard normal by the ziggurat method (Marsaglia, Tsang 2000, J. Stat. Softw. 5(8)): one
  // 64-bit draw and no logarithm in 98.8% of calls, several times cheaper than normal(). For hot
  // loops (LiDAR range noise); a different sequence from normal(), so streams keep one or the other.
  inline double ziggurat_normal();
  // out.size() draws of ziggurat_normal(), the same numbers in the same order, with the generator's
  // state held in registers across the loop (a member stream's state goes back to memory every draw).
  void ziggurat_normals(std::span<double> out);
  double exponential(double rate);
  double rayleigh_power();  // |h|^2 of a unit-mean Rayleigh channel, i.e. Exp(1)

 private:
  double ziggurat_edge(int layer, double x, double sign);  // the wedge and tail cases (1.2% of draws)
  void seed_from(std::uint64_t seed);
  std::uint64_t s_[4]{};
  bool has_spare_normal_ = false;
  double spare_normal_ = 0.0;
};

// xoshiro256** (Blackman, Vigna 2018); inline, as every draw starts here.
std::uint64_t RngStream::next_u64() {
  auto rotl = [](std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); };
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

// The ziggurat's 128 layers (rng.cc): x[i] the right edge of layer i, f[i] = exp(-x[i]^2 / 2).
struct ZigguratLayers {
  static constexpr int kLayers = 128;
  static constexpr double kR = 3.442619855899, kV = 9.91256303526217e-3;  // Marsaglia, Tsang 2000
  double x[kLayers + 1], f[kLayers + 1];
  ZigguratLayers();
};
extern const ZigguratLayers kZigguratNormal;

// x (>= 0) with bit 7 of bits as its sign: (bit 7 ? -1 : 1) * x, the same double, as a sign-bit flip
// instead of a branch that a random bit mispredicts half the time.
inline double ziggurat_signed(double x, std::uint64_t bits) {
  return std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) ^ ((bits & 128u) << 56));
}

// Inline: the LiDAR draws one per return, and the common case is a multiply and a compare.
double RngStream::ziggurat_normal() {
  const std::uint64_t bits = next_u64();
  const int i = static_cast<int>(bits & 127u);                  // layer: bits 0-6
  const double x = static_cast<double>(bits >> 11) * 0x1.0p-53 * kZigguratNormal.x[i];  // bits 11-63
  if (x < kZigguratNormal.x[i + 1]) return ziggurat_signed(x, bits);  // inside the rectangle under the next layer
  return ziggurat_edge(i, x, (bits & 128u) ? -1.0 : 1.0);
}

}  // namespace autocast
