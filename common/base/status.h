// Error policy (see README "Contributing"): runtime failures (config, files, DDS, bad samples)
// travel as a Status / Result<T> that must be used; programmer errors (shape mismatch, broken
// invariants) fail fast through SSC_CHECK, which prints the values and aborts. Only main()
// turns a Status into an exit code and a one-line message.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <variant>

namespace ssc {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // bad config value, bad flag, bad input file
  kNotFound,         // missing file, unknown name
  kDataLoss,         // corrupted or truncated checkpoint
  kFailedPrecondition,
  kUnavailable,      // transport / DDS failure
  kCancelled,        // shutdown requested
  kInternal,
};

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status Ok() { return {}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // Adds context in front: "loading checkpoint: file truncated".
  Status WithContext(const std::string& context) const {
    if (ok()) return *this;
    return Status(code_, context + ": " + message_);
  }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
inline Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status DataLoss(std::string m) { return {StatusCode::kDataLoss, std::move(m)}; }
inline Status FailedPrecondition(std::string m) { return {StatusCode::kFailedPrecondition, std::move(m)}; }
inline Status Unavailable(std::string m) { return {StatusCode::kUnavailable, std::move(m)}; }
inline Status Cancelled(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }
inline Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

// A value or a non-ok Status.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(Status status) : v_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    if (std::get<Status>(v_).ok()) v_ = Status(StatusCode::kInternal, "Result built from an ok Status");
  }
  bool ok() const { return std::holds_alternative<T>(v_); }
  const Status& status() const {
    static const Status kOk;
    return ok() ? kOk : std::get<Status>(v_);
  }
  T& value() & { return std::get<T>(v_); }
  const T& value() const& { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  std::variant<T, Status> v_;
};

}  // namespace ssc

#define SSC_CONCAT_INNER(a, b) a##b
#define SSC_CONCAT(a, b) SSC_CONCAT_INNER(a, b)

// Returns the Status from the enclosing function if it is not ok.
#define SSC_RETURN_IF_ERROR(expr)            \
  do {                                       \
    ::ssc::Status ssc_status_ = (expr);      \
    if (!ssc_status_.ok()) return ssc_status_; \
  } while (0)

// `SSC_ASSIGN_OR_RETURN(auto x, MakeX());`
#define SSC_ASSIGN_OR_RETURN(lhs, expr) \
  SSC_ASSIGN_OR_RETURN_IMPL(SSC_CONCAT(ssc_result_, __LINE__), lhs, expr)
#define SSC_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                              \
  if (!tmp.ok()) return tmp.status();             \
  lhs = std::move(tmp).value()
