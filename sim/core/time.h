// Simulation time: an integer count of nanoseconds. No floating-point clock anywhere in the loop.
#pragma once

#include <compare>
#include <cstdint>
#include <cmath>

namespace autocast {

struct Time {
  std::int64_t ns = 0;  // nanoseconds since the start of the run

  static constexpr Time from_ns(std::int64_t v) { return Time{v}; }
  static constexpr Time from_ms(std::int64_t v) { return Time{v * 1'000'000}; }
  static constexpr Time from_us(std::int64_t v) { return Time{v * 1'000}; }
  // Rounds to the nearest nanosecond so that 0.1 s is exactly 100'000'000 ns.
  static Time from_seconds(double s) { return Time{static_cast<std::int64_t>(std::llround(s * 1e9))}; }
  constexpr double seconds() const { return static_cast<double>(ns) * 1e-9; }

  constexpr auto operator<=>(const Time&) const = default;
  constexpr Time operator+(Time o) const { return Time{ns + o.ns}; }
  constexpr Time operator-(Time o) const { return Time{ns - o.ns}; }
  constexpr Time& operator+=(Time o) { ns += o.ns; return *this; }
  constexpr Time operator*(std::int64_t k) const { return Time{ns * k}; }
};

}  // namespace autocast
