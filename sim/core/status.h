// Recoverable errors: an Error carries one line a user can act on (file, key, value, what was expected).
// Expected<T> holds either a value or an Error (std::expected is C++23; g++ 12 in C++20 mode lacks it).
#pragma once

#include <string>
#include <utility>
#include <variant>

#include "sim/core/check.h"

namespace autocast {

struct Error {
  std::string message;
  bool operator==(const Error&) const = default;
};

template <class T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : v_(std::move(value)) {}          // NOLINT: implicit by design
  Expected(Error error) : v_(std::move(error)) {}      // NOLINT: implicit by design

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & { AC_CHECK_MSG(ok(), error_unchecked().message); return std::get<0>(v_); }
  const T& value() const& { AC_CHECK_MSG(ok(), error_unchecked().message); return std::get<0>(v_); }
  T&& value() && { AC_CHECK_MSG(ok(), error_unchecked().message); return std::get<0>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const { AC_CHECK(!ok()); return std::get<1>(v_); }

 private:
  const Error& error_unchecked() const {
    static const Error none{};
    return ok() ? none : std::get<1>(v_);
  }
  std::variant<T, Error> v_;
};

// Expected<void>: success or an Error.
struct Ok {};
using Status = Expected<Ok>;
inline Status ok_status() { return Ok{}; }

}  // namespace autocast
