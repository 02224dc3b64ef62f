// Internal: reading a JSON object from a file's bytes with the position of a syntax error, so a
// malformed labels.json says where ("labels.json:3:14: ..."), not only that it is malformed.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "t3dv/io.h"
#include "t3dv/status.h"

namespace t3dv::io_detail {

/// Parses `bytes` (the contents of `path`) as one JSON object. Errors: kParseError
/// "path:line:column: <what>" for malformed JSON, "path: not a JSON object" for another value.
inline Result<nlohmann::json> parse_json_object(const std::string& path,
                                                const std::vector<std::uint8_t>& bytes) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(bytes.begin(), bytes.end());
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte counts from 1 and points just past the offending character.
    const std::size_t at = e.byte == 0 ? 0 : std::min<std::size_t>(e.byte - 1, bytes.size());
    std::uint64_t line = 1, column = 1;
    for (std::size_t i = 0; i < at; ++i) {
      if (bytes[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    // "[json.exception.parse_error.101] parse error at line 1, column 5: syntax error ..."
    if (const auto colon = what.find(": "); colon != std::string::npos) what.erase(0, colon + 2);
    return parse_error(path + ":" + std::to_string(line) + ":" + std::to_string(column) +
                       ": malformed JSON: " + what);
  }
  if (!j.is_object()) return parse_error(path + ": not a JSON object");
  return j;
}

/// The "fps" of a labels.json object, if it has one. Errors naming the file and the key:
/// kParseError (not a number), kInvalidArgument (breaks validate_fps).
inline Result<std::optional<double>> labels_fps(const nlohmann::json& j, const std::string& path) {
  const auto it = j.find("fps");
  if (it == j.end()) return std::optional<double>();
  if (!it->is_number()) return parse_error(path + ": \"fps\" is not a number");
  const double fps = it->get<double>();
  const Status valid = validate_fps(fps);
  if (!valid.ok()) return invalid_argument(path + ": \"fps\": " + valid.message());
  return std::optional<double>(fps);
}

}  // namespace t3dv::io_detail
