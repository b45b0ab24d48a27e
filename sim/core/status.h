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

// Error propagation: the enclosing function (returning Status or any Expected<U>) returns the error
// of `expr` when it failed.
//   AC_TRY(store.write_run(...));                 // a Status or an Expected whose value is not needed
//   AC_ASSIGN_OR_RETURN(auto net, read_network());  // declares `net` from an Expected's value
// AC_ASSIGN_OR_RETURN expands to several statements: under an `if`, put it in braces.
#define AC_CONCAT_INNER(a, b) a##b
#define AC_CONCAT(a, b) AC_CONCAT_INNER(a, b)
#define AC_TRY(expr)                                        \
  do {                                                      \
    auto&& ac_try_result_ = (expr);                         \
    if (!ac_try_result_) return ac_try_result_.error();     \
  } while (0)
#define AC_ASSIGN_OR_RETURN(lhs, expr) AC_ASSIGN_OR_RETURN_IMPL(AC_CONCAT(ac_expected_, __LINE__), lhs, expr)
#define AC_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                              \
  if (!tmp) return tmp.error();                   \
  lhs = std::move(*tmp)
