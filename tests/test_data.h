// Where tests find ../shared/data: the OMNIMAPPER_DATA environment variable,
// else the folder configured at build time (OMNIMAPPER_DATA cache variable,
// default ../shared/data beside the source tree). Never the working directory.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace omnimapper::testing {

inline std::filesystem::path dataDir() {
  if (const char* env = std::getenv("OMNIMAPPER_DATA"); env != nullptr && *env != '\0') {
    return std::filesystem::path(env);
  }
  return std::filesystem::path(OMNIMAPPER_DATA_DEFAULT);
}

inline std::filesystem::path dataPath(const std::string& relative) { return dataDir() / relative; }

/// A fresh, empty scratch folder under the system temp directory.
inline std::filesystem::path scratchDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("omnimapper_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace omnimapper::testing
