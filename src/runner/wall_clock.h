// Wall-clock timing of the runner's jobs (private to omnimapper::runner).
#pragma once

#include <chrono>

namespace omnimapper::runner::detail {

using SteadyClock = std::chrono::steady_clock;

/// Seconds of std::chrono::steady_clock since t0.
inline double secondsSince(SteadyClock::time_point t0) {
  return std::chrono::duration<double>(SteadyClock::now() - t0).count();
}

}  // namespace omnimapper::runner::detail
