// Atomic file output: the content is written to a temporary file in the same
// folder and renamed over the target, so an interrupted run never leaves a
// truncated file behind. The error names the path and the system reason.
// A kill -9 mid-write can still leave the temporary: removeStaleTemporaries
// clears those at the next run, and the run manifest below tells a complete
// output folder from an interrupted one.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "omnimapper/core/base/status.h"

namespace omnimapper::io {

core::Status writeFileAtomic(const std::filesystem::path& path, const std::string& content);

/// Removes the temporaries writeFileAtomic leaves when its process is killed
/// mid-write (SIGKILL, a crash): files "<name>.tmp.<pid>.<n>" directly in
/// `dir` whose process <pid> no longer runs (a live process may be writing
/// them). Returns how many were removed; a missing folder removes nothing.
/// Not an error when one cannot be removed (it is left, and not counted).
std::size_t removeStaleTemporaries(const std::filesystem::path& dir);

/// The run manifest (the input policy, docs/config.md): the last file a run
/// writes into its output folder, listing every file the run wrote there, so a
/// folder without it is incomplete (a run in progress or killed) and a folder
/// with it holds exactly one run's outputs.
///   beginRun(dir)   removes the previous manifest and every file it lists
///                   (the previous run's outputs), so the files that follow
///                   are this run's only; files it does not list stay.
///   finishRun(dir, since)  writes `kManifestName` (atomically) listing the
///                   regular files of `dir` modified at or after `since`,
///                   other than temporaries, one "<bytes>\t<name>" per line.
inline constexpr const char* kManifestName = "manifest.txt";
/// Returns how many files of the previous run were removed.
core::Result<std::size_t> beginRun(const std::filesystem::path& dir);
core::Status finishRun(const std::filesystem::path& dir, std::filesystem::file_time_type since);

}  // namespace omnimapper::io
