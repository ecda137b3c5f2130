// StageClock: the CPU time of the calling thread between laps, for the
// per-stage timings plugins report in their stats (private: included by
// plugin .cpp files only). Thread CPU time (CLOCK_THREAD_CPUTIME_ID) rather
// than wall time because the figures are meant to compare stages and runs on
// shared machines, where wall time also counts other processes; on an idle
// core the two agree. Not thread-safe: one clock per thread.
#pragma once

#include <time.h>

namespace omnimapper::plugins::detail {

class StageClock {
 public:
  StageClock() : last_(now()) {}
  /// Seconds of this thread's CPU since construction or the previous lap().
  double lap() {
    const double t = now();
    const double s = t - last_;
    last_ = t;
    return s;
  }

 private:
  static double now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
  double last_;
};

}  // namespace omnimapper::plugins::detail
