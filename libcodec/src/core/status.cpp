#include "t3dv/status.h"

#include <cstdio>

namespace t3dv {

const char* status_code_name(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kInvalidArgument:
      return "invalid argument";
    case StatusCode::kNotFound:
      return "not found";
    case StatusCode::kIoError:
      return "I/O error";
    case StatusCode::kParseError:
      return "parse error";
    case StatusCode::kCorrupt:
      return "corrupt data";
    case StatusCode::kUnsupported:
      return "unsupported";
    case StatusCode::kLimitExceeded:
      return "limit exceeded";
    case StatusCode::kInternal:
      return "internal error";
    case StatusCode::kNeedMoreInput:
      return "need more input";
  }
  return "unknown error";
}

std::string Status::to_string() const {
  if (ok()) return "ok";
  return std::string(status_code_name(code_)) + ": " + message_;
}

Status Status::with_context(const std::string& context) const {
  if (ok()) return *this;
  // A message that already starts with this context (an error raised with the file's name and
  // passed up through a caller that adds it too) keeps it once: "x.t3dv: byte 8: ...".
  if (message_.size() > context.size() && message_.compare(0, context.size(), context) == 0 &&
      message_[context.size()] == ':')
    return *this;
  return Status(code_, context + ": " + message_);
}

std::string at_line(const std::string& path, std::uint64_t line, const std::string& what) {
  return path + ":" + std::to_string(line) + ": " + what;
}

std::string at_byte(const std::string& path, std::uint64_t offset, const std::string& what) {
  return path + ": byte " + std::to_string(offset) + ": " + what;
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

}  // namespace t3dv
