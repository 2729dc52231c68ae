// p25 base: Status and StatusOr, the error type every public p25 API returns.
//
// No exceptions cross module boundaries (STYLE.md §4). A Status carries a code and a message that
// names the element and the byte offset or line ("mp4: stts entry_count 4294967295 exceeds box size
// at offset 0x2f1"). Safe for any use; holds no resources but the message string.
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace p25 {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // the caller passed something unusable (bad flag, bad settings)
  kCorruptData,      // the input violates its format
  kTruncated,        // the input ends before the format says it should
  kUnsupported,      // valid input using a feature p25 does not implement
  kResourceLimit,    // a DecodeLimits bound (memory, counts, nesting) would be exceeded
  kIo,               // the file system refused (open, read, write, rename)
};

// Returns a stable lower-case name for `code` ("corrupt data").
const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "corrupt data: <message>", or "ok".
  std::string ToString() const;

  // Returns a copy whose message is "<prefix>: <message>" (adds context while unwinding).
  Status WithContext(const std::string& prefix) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgumentError(std::string m) {
  return Status(StatusCode::kInvalidArgument, std::move(m));
}
inline Status CorruptDataError(std::string m) {
  return Status(StatusCode::kCorruptData, std::move(m));
}
inline Status TruncatedError(std::string m) { return Status(StatusCode::kTruncated, std::move(m)); }
inline Status UnsupportedError(std::string m) {
  return Status(StatusCode::kUnsupported, std::move(m));
}
inline Status ResourceLimitError(std::string m) {
  return Status(StatusCode::kResourceLimit, std::move(m));
}
inline Status IoError(std::string m) { return Status(StatusCode::kIo, std::move(m)); }

// Either a value or a non-ok Status. Accessing value() of an error is a programmer error.
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(const Status& status) : status_(status) {}  // NOLINT: implicit like absl
  StatusOr(Status&& status) : status_(std::move(status)) {}  // NOLINT
  StatusOr(const T& value) : value_(value) {}  // NOLINT
  StatusOr(T&& value) : value_(std::move(value)) {}  // NOLINT

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T& operator*() & { return *value_; }
  const T& operator*() const& { return *value_; }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace p25

#define P25_STATUS_CONCAT_INNER_(a, b) a##b
#define P25_STATUS_CONCAT_(a, b) P25_STATUS_CONCAT_INNER_(a, b)

// Returns from the enclosing function if `expr` (a Status) is not ok.
#define P25_RETURN_IF_ERROR(expr)                 \
  do {                                            \
    ::p25::Status p25_status_ = (expr);           \
    if (!p25_status_.ok()) return p25_status_;    \
  } while (0)

// `lhs = value of expr` (a StatusOr), or returns its Status from the enclosing function.
#define P25_ASSIGN_OR_RETURN(lhs, expr) \
  P25_ASSIGN_OR_RETURN_IMPL_(P25_STATUS_CONCAT_(p25_statusor_, __LINE__), lhs, expr)
#define P25_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                               \
  if (!tmp.ok()) return tmp.status();              \
  lhs = std::move(tmp).value()
