// The check every folder-based dataset reader makes first. Private: not
// installed, included by plugin .cpp files.
#pragma once

#include <filesystem>
#include <string>
#include <system_error>

#include "omnimapper/core/base/status.h"

namespace omnimapper::plugins::detail {

/// Ok when `folder` is a directory; else "<type>: <what> folder '<folder>'
/// does not exist" or "... is not a folder" (it exists, but is a file).
/// `what` names the folder as the reader's docs do ("dataset", "sequence").
inline core::Status checkDatasetFolder(const std::string& type, const char* what,
                                       const std::filesystem::path& folder) {
  std::error_code ec;
  if (std::filesystem::is_directory(folder, ec)) return core::Status::Ok();
  return core::Status::Error(
      type + ": " + what + " folder '" + folder.string() +
      (std::filesystem::exists(folder, ec) ? "' is not a folder" : "' does not exist"));
}

}  // namespace omnimapper::plugins::detail
