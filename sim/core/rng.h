// Random streams. Each component draws from its own stream, derived from (run seed, component name,
// entity id), so adding a draw in one component never shifts another's numbers. The generator is
// xoshiro256** seeded through SplitMix64; the distributions are ours because std:: distributions
// differ between standard libraries and would break cross-machine reproducibility.
#pragma once

#include <cstdint>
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

  std::uint64_t next_u64();
  double uniform01();                                   // [0, 1), 53 random bits
  double uniform(double lo, double hi);                 // [lo, hi)
  std::int64_t uniform_int(std::int64_t lo, std::int64_t hi);  // inclusive, unbiased (rejection)
  bool bernoulli(double p);
  double normal(double mean = 0.0, double stddev = 1.0);  // Box-Muller, polar form
  double exponential(double rate);
  double rayleigh_power();  // |h|^2 of a unit-mean Rayleigh channel, i.e. Exp(1)

 private:
  void seed_from(std::uint64_t seed);
  std::uint64_t s_[4]{};
  bool has_spare_normal_ = false;
  double spare_normal_ = 0.0;
};

}  // namespace autocast
