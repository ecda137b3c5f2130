// The libFuzzer program of one target: OMNIMAPPER_FUZZ_TARGET is the entry
// function's name (fuzz_targets.h), set per executable by CMakeLists.txt.
// Logging is switched off, since the readers log every rejected input.
#include <spdlog/spdlog.h>

#include <cstddef>
#include <cstdint>

#include "fuzz_targets.h"

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  spdlog::set_level(spdlog::level::off);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)omnimapper::fuzz::OMNIMAPPER_FUZZ_TARGET(data, size);
  return 0;
}
