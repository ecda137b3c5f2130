// Whole-file reads for the text formats (graphs, trajectories, logs), plain
// or gzip-compressed (detected from the content, not the name).
#pragma once

#include <filesystem>
#include <string>

#include "omnimapper/core/base/status.h"

namespace omnimapper::io {

/// The whole decompressed content of `path`. Errors name the file: missing,
/// a directory, unreadable, truncated or corrupt gzip data.
core::Result<std::string> readWholeFile(const std::filesystem::path& path);

}  // namespace omnimapper::io
