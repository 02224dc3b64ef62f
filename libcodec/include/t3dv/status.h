// Error values for every fallible t3dv call. No exception crosses the public API: functions
// return Status (no value) or Result<T> (a value or the Status saying why not).
//
// Public API (installed with t3dv::decoder and t3dv::codec; stable within a major version,
// docs/architecture.md "Public API and internals"). Status and Result are values, safe to pass
// between threads.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace t3dv {

/// What kind of failure a Status reports. Stable: tools map them to messages and exit codes.
enum class StatusCode : std::uint8_t {
  kOk = 0,
  kInvalidArgument,  ///< a caller-supplied value or option is out of range
  kNotFound,         ///< a file or named item does not exist
  kIoError,          ///< the operating system failed a read or write
  kParseError,       ///< a text or binary input does not follow its format
  kCorrupt,          ///< a file follows its format but its content is inconsistent or damaged
  kUnsupported,      ///< valid input using a feature this build does not implement
  kLimitExceeded,    ///< input exceeds a caller-set resource limit
  kInternal,         ///< a bug in t3dv
  /// Not a failure of the input: a push stream (ContainerReader::stream) has not yet received
  /// the bytes this request needs. The value matches the C interface's T3DV_NEED_MORE_INPUT.
  kNeedMoreInput = 10,
};

/// Name of a status code ("parse error", ...), for messages.
const char* status_code_name(StatusCode code);

/// Success, or a failure code with a message naming what is wrong and where
/// (file, line or byte offset). Cheap to return on success.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  /// "parse error: a.obj:12: ..." — the code's name then the message.
  std::string to_string() const;

  /// Returns a copy whose message is prefixed by `context` ("reading capture: ..."), unless the
  /// message already starts with "<context>:".
  Status with_context(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

/// Either a T or the non-ok Status explaining why there is none.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}        // NOLINT(google-explicit-constructor)
  Result(Status status) : v_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    if (std::get<Status>(v_).ok())
      v_ = Status(StatusCode::kInternal, "Result built from ok Status");
  }

  bool ok() const { return std::holds_alternative<T>(v_); }
  /// The failure; an ok Status when a value is held.
  Status status() const { return ok() ? Status() : std::get<Status>(v_); }
  /// Precondition: ok().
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

// Convenience constructors.
inline Status invalid_argument(std::string m) {
  return {StatusCode::kInvalidArgument, std::move(m)};
}
inline Status not_found(std::string m) {
  return {StatusCode::kNotFound, std::move(m)};
}
inline Status io_error(std::string m) {
  return {StatusCode::kIoError, std::move(m)};
}
inline Status parse_error(std::string m) {
  return {StatusCode::kParseError, std::move(m)};
}
inline Status corrupt(std::string m) {
  return {StatusCode::kCorrupt, std::move(m)};
}
inline Status unsupported(std::string m) {
  return {StatusCode::kUnsupported, std::move(m)};
}
inline Status limit_exceeded(std::string m) {
  return {StatusCode::kLimitExceeded, std::move(m)};
}
inline Status internal_error(std::string m) {
  return {StatusCode::kInternal, std::move(m)};
}

/// "path:line: what" — the conventional position prefix of text-format errors.
std::string at_line(const std::string& path, std::uint64_t line, const std::string& what);
/// "path: byte N: what" — the position prefix of binary-format errors.
std::string at_byte(const std::string& path, std::uint64_t offset, const std::string& what);
/// A number as messages print it: at most 10 significant digits, exponent form for very large
/// or small magnitudes ("1e+300", not 300 digits), "nan" / "inf" as such.
std::string number_text(double v);

}  // namespace t3dv

#define T3DV_CONCAT_INNER_(a, b) a##b
#define T3DV_CONCAT_(a, b) T3DV_CONCAT_INNER_(a, b)

/// Returns the Status of `expr` from the enclosing function when it is not ok.
#define T3DV_RETURN_IF_ERROR(expr)               \
  do {                                           \
    ::t3dv::Status t3dv_status_ = (expr);        \
    if (!t3dv_status_.ok()) return t3dv_status_; \
  } while (0)

/// `T3DV_ASSIGN_OR_RETURN(auto x, f());` — binds the value or returns the failure.
#define T3DV_ASSIGN_OR_RETURN(decl, expr) \
  T3DV_ASSIGN_OR_RETURN_IMPL_(T3DV_CONCAT_(t3dv_result_, __LINE__), decl, expr)
#define T3DV_ASSIGN_OR_RETURN_IMPL_(tmp, decl, expr) \
  auto tmp = (expr);                                 \
  if (!tmp.ok()) return tmp.status();                \
  decl = std::move(tmp).value()
