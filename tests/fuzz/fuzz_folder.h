// Scratch folders and multi-file inputs for the fuzz targets.
//
// splitParts: the input cut at every "\n@@@@\n" (kPartSeparator), so one
// fuzz input can hold several files (a log, its calibration, an image).
//
// ScratchFolder: one folder per process, created on first use and reused by
// every iteration (cleared by reset()), removed at exit. It lives under
// $OMNIMAPPER_FUZZ_DIR when set (scripts/fuzz.sh points it at /dev/shm),
// else /dev/shm when writable, else the system temp folder; the process id is
// in its name, so libFuzzer's -fork/-jobs workers do not share one.
// Not thread-safe (one fuzz loop per process).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace omnimapper::fuzz {

inline constexpr const char* kPartSeparator = "\n@@@@\n";

/// The parts of `data` between separators (one part when there is none).
std::vector<std::string> splitParts(const std::uint8_t* data, std::size_t size);

class ScratchFolder {
 public:
  /// The process's folder (created on the first call).
  static const std::filesystem::path& root();
  /// Empties root() (keeps the folder itself).
  static void reset();
  /// Writes `bytes` to root()/relative, creating parent folders; returns the path.
  static std::filesystem::path write(const std::string& relative, const std::string& bytes);
};

/// Writes the parts of `data` to `files` (part i to files[i]) in a reset
/// scratch folder and returns that folder. Extra parts are ignored; files
/// without a part are not created.
std::filesystem::path writeParts(const std::uint8_t* data, std::size_t size,
                                 const std::vector<std::string>& files);

}  // namespace omnimapper::fuzz
