// Fail-fast checks for programmer errors (never for user input: that is a Status).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

namespace ssc::internal {
[[noreturn]] inline void CheckFailed(const char* file, int line, const char* cond, const std::string& msg) {
  std::fprintf(stderr, "%s:%d: check failed: %s %s\n", file, line, cond, msg.c_str());
  std::fflush(stderr);
  std::abort();
}
template <typename A, typename B>
std::string CheckOpMessage(const A& a, const B& b) {
  std::ostringstream os;
  os << "(" << a << " vs " << b << ")";
  return os.str();
}
}  // namespace ssc::internal

#define SSC_CHECK(cond)                                                        \
  do {                                                                         \
    if (!(cond)) ::ssc::internal::CheckFailed(__FILE__, __LINE__, #cond, ""); \
  } while (0)

#define SSC_CHECK_MSG(cond, msg)                                                  \
  do {                                                                            \
    if (!(cond)) ::ssc::internal::CheckFailed(__FILE__, __LINE__, #cond, (msg)); \
  } while (0)

#define SSC_CHECK_OP(a, op, b)                                                  \
  do {                                                                          \
    const auto& ssc_a_ = (a);                                                   \
    const auto& ssc_b_ = (b);                                                   \
    if (!(ssc_a_ op ssc_b_))                                                    \
      ::ssc::internal::CheckFailed(__FILE__, __LINE__, #a " " #op " " #b,       \
                                   ::ssc::internal::CheckOpMessage(ssc_a_, ssc_b_)); \
  } while (0)

#define SSC_CHECK_EQ(a, b) SSC_CHECK_OP(a, ==, b)
#define SSC_CHECK_NE(a, b) SSC_CHECK_OP(a, !=, b)
#define SSC_CHECK_LT(a, b) SSC_CHECK_OP(a, <, b)
#define SSC_CHECK_LE(a, b) SSC_CHECK_OP(a, <=, b)
#define SSC_CHECK_GT(a, b) SSC_CHECK_OP(a, >, b)
#define SSC_CHECK_GE(a, b) SSC_CHECK_OP(a, >=, b)
