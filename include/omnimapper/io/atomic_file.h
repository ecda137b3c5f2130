// Atomic file output: the content is written to a temporary file in the same
// folder and renamed over the target, so an interrupted run never leaves a
// truncated file behind. The error names the path and the system reason.
// A kill -9 mid-write can still leave the temporary: removeStaleTemporaries
// clears those at the next run, and the run manifest below tells a complete
// output folder from an interrupted one.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <string_view>

#include "omnimapper/core/base/status.h"

namespace omnimapper::io {

core::Status writeFileAtomic(const std::filesystem::path& path, const std::string& content);

/// Receives the pieces of a streamed file, in order.
using AtomicFileSink = std::function<void(std::string_view piece)>;

/// Same, with the content produced piece by piece: `produce(sink)` calls
/// sink(piece) for each piece, so a large file (a 10^6-pose trajectory) never
/// has to exist in memory as one string. After a write error the remaining
/// pieces are ignored and the error is returned; the target is untouched.
core::Status writeFileAtomicStreamed(const std::filesystem::path& path,
                                     const std::function<void(const AtomicFileSink& sink)>& produce);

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
///                   are this run's only; files it does not list stay, and
///                   their modification times are remembered.
///   finishRun(dir, start)  writes `kManifestName` (atomically) listing the
///                   regular files of `dir` that are new or changed since
///                   beginRun, other than temporaries, one "<bytes>\t<name>"
///                   per line. Files the run did not touch (yours) are not listed.
inline constexpr const char* kManifestName = "manifest.txt";
struct RunStart {
  std::size_t removed = 0;  ///< files of the previous run removed
  std::map<std::string, std::filesystem::file_time_type> existing;  ///< the rest, by name
};
core::Result<RunStart> beginRun(const std::filesystem::path& dir);
core::Status finishRun(const std::filesystem::path& dir, const RunStart& start);

}  // namespace omnimapper::io
