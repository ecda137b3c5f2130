// Strict number parsing and "file:line: " prefixes shared by the CSV dataset
// readers (kaist, euroc). Private: not installed, included by plugin .cpp files.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace omnimapper::plugins::detail {

/// "<file name>:<line>: ", the prefix of a row's error message.
inline std::string where(const std::filesystem::path& file, std::uint64_t line) {
  return file.filename().string() + ":" + std::to_string(line) + ": ";
}

/// The whole of `text` as a base-10 int64; false on anything else or overflow.
inline bool parseInt64(const std::string& text, std::int64_t* out) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) return false;
  *out = static_cast<std::int64_t>(v);
  return true;
}

/// The whole of `text` as a finite double; false on anything else (NaN, Inf included).
inline bool parseDouble(const std::string& text, double* out) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

}  // namespace omnimapper::plugins::detail
