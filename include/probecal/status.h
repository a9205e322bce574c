// probecal::Status: the outcome of a library call that can fail.
//
// The library throws nothing across its boundary (as Ceres does): file I/O
// and validation return a Status with a message a user can act on; the
// command-line tool alone turns it into an exit code.
#ifndef PROBECAL_STATUS_H_
#define PROBECAL_STATUS_H_

#include <string>
#include <utility>

namespace probecal {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // Bad options or bad data handed to the library.
  kParseError,  // A file's content is malformed (message names file:line:col).
  kIoError,     // A file could not be opened, read or written.
  kNumericalError,  // A computation failed (singular, diverged, non-finite).
};

class [[nodiscard]] Status {
 public:
  Status() = default;  // OK.
  Status(StatusCode code, std::string message)
      : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string message) {
    return Status(StatusCode::kInvalidArgument, std::move(message));
  }
  static Status ParseError(std::string message) {
    return Status(StatusCode::kParseError, std::move(message));
  }
  static Status IoError(std::string message) {
    return Status(StatusCode::kIoError, std::move(message));
  }
  static Status NumericalError(std::string message) {
    return Status(StatusCode::kNumericalError, std::move(message));
  }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

// Name of a status code, e.g. "parse error".
const char* StatusCodeName(StatusCode code);

}  // namespace probecal

#endif  // PROBECAL_STATUS_H_
