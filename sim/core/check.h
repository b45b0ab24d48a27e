// Programmer-error checks: print the failed condition with its values and abort.
// Recoverable errors (config, files, SUMO, SQLite) use Expected<T> from status.h instead.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

namespace autocast::detail {
[[noreturn]] inline void check_failed(const char* file, int line, const char* cond, const std::string& msg) {
  std::fprintf(stderr, "%s:%d: check failed: %s %s\n", file, line, cond, msg.c_str());
  std::abort();
}
template <class A, class B>
std::string values(const A& a, const B& b) {
  std::ostringstream os;
  os << "(" << a << " vs " << b << ")";
  return os.str();
}
}  // namespace autocast::detail

#define AC_CHECK(cond) \
  do { if (!(cond)) ::autocast::detail::check_failed(__FILE__, __LINE__, #cond, ""); } while (0)
#define AC_CHECK_MSG(cond, msg) \
  do { if (!(cond)) ::autocast::detail::check_failed(__FILE__, __LINE__, #cond, (msg)); } while (0)
#define AC_CHECK_OP(a, op, b) \
  do { if (!((a)op(b))) ::autocast::detail::check_failed(__FILE__, __LINE__, #a " " #op " " #b, ::autocast::detail::values((a), (b))); } while (0)
#define AC_CHECK_LT(a, b) AC_CHECK_OP(a, <, b)
#define AC_CHECK_LE(a, b) AC_CHECK_OP(a, <=, b)
#define AC_CHECK_GE(a, b) AC_CHECK_OP(a, >=, b)
#define AC_CHECK_EQ(a, b) AC_CHECK_OP(a, ==, b)
