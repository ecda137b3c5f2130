// Atomic file output: the content is written to a temporary file in the same
// folder and renamed over the target, so an interrupted run never leaves a
// truncated file behind. The error names the path and the system reason.
#pragma once

#include <filesystem>
#include <string>

#include "omnimapper/core/base/status.h"

namespace omnimapper::io {

core::Status writeFileAtomic(const std::filesystem::path& path, const std::string& content);

}  // namespace omnimapper::io
