// The fuzz targets of tests/fuzz: one entry function per input format. Each
// takes the raw fuzz input, feeds it to the OmniMapper code that reads that
// format (a dataset reader, the graph, trajectory or config parser) and
// reports what happened. The same functions back the libFuzzer programs
// (libfuzzer_main.cpp, built with OMNIMAPPER_FUZZ=ON and clang) and the
// regression replayer fuzz_regression_test (a gtest in the normal build).
//
// Contract of every entry: any input gives an outcome, never a crash, an
// abort, a sanitizer report or unbounded memory. A rejected input is a normal
// outcome (ok = false, error = the reader's message).
//
// Multi-file inputs: a reader takes a folder, so its input is split into
// parts at each line "@@@@" (kPartSeparator) and part i is written to the
// target's i-th file (fuzz_folder.h); missing parts leave later files absent.
//
// Threads: an entry uses one per-process scratch folder; call entries from
// one thread at a time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace omnimapper::fuzz {

/// What one input did.
struct FuzzOutcome {
  bool ok = false;           ///< the input was accepted (opened / parsed)
  std::size_t elements = 0;  ///< elements read, poses/edges parsed, plugins configured
  std::string error;         ///< the rejection message when !ok
};

using FuzzEntry = FuzzOutcome (*)(const std::uint8_t* data, std::size_t size);

struct FuzzTarget {
  const char* name;  ///< the folder name under tests/fuzz/{seeds,regressions}/
  FuzzEntry entry;
};

/// Every target, in a fixed order.
const std::vector<FuzzTarget>& fuzzTargets();

// Dataset readers (reader_targets.cpp).
FuzzOutcome fuzzCarmen(const std::uint8_t* data, std::size_t size);
FuzzOutcome fuzzTumRgbd(const std::uint8_t* data, std::size_t size);
FuzzOutcome fuzzPcdSequence(const std::uint8_t* data, std::size_t size);
FuzzOutcome fuzzKaist(const std::uint8_t* data, std::size_t size);
FuzzOutcome fuzzCsvLog(const std::uint8_t* data, std::size_t size);
FuzzOutcome fuzzKittiVelodyne(const std::uint8_t* data, std::size_t size);
FuzzOutcome fuzzSevenScenes(const std::uint8_t* data, std::size_t size);
FuzzOutcome fuzzRedwood(const std::uint8_t* data, std::size_t size);
FuzzOutcome fuzzEuroc(const std::uint8_t* data, std::size_t size);
FuzzOutcome fuzzG2oReader(const std::uint8_t* data, std::size_t size);
// Text formats (text_targets.cpp).
FuzzOutcome fuzzGraphFile(const std::uint8_t* data, std::size_t size);
FuzzOutcome fuzzTrajectoryFile(const std::uint8_t* data, std::size_t size);
FuzzOutcome fuzzConfig(const std::uint8_t* data, std::size_t size);

}  // namespace omnimapper::fuzz
