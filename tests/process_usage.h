// This process's memory and CPU time, for the tests that bound how a long run
// grows (Linux: /proc/self/statm and clock_gettime).
#pragma once

#include <time.h>
#include <unistd.h>

#include <cstddef>
#include <fstream>
#ifdef __GLIBC__
#include <malloc.h>
#endif

// Under AddressSanitizer freed memory waits in a quarantine (256 MB by
// default) before it is reused, so the resident set grows with every
// allocation whatever the code under test does: a test of memory
// flatness measures nothing there and skips (scripts/test.sh's step 5).
#if defined(__SANITIZE_ADDRESS__)
#define OMNIMAPPER_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define OMNIMAPPER_UNDER_ASAN 1
#endif
#endif
#ifdef OMNIMAPPER_UNDER_ASAN
#define OMNIMAPPER_SKIP_MEMORY_TEST_UNDER_ASAN() \
  GTEST_SKIP() << "resident memory under ASan includes its quarantine of freed blocks"
#else
#define OMNIMAPPER_SKIP_MEMORY_TEST_UNDER_ASAN() static_cast<void>(0)
#endif

namespace omnimapper::testing {

/// Resident set size in bytes. Freed heap pages go back to the kernel first
/// (glibc malloc_trim), so the figure counts what is still allocated, not what
/// the allocator keeps cached. 0 when /proc is not readable.
inline std::size_t residentBytes() {
#ifdef __GLIBC__
  malloc_trim(0);
#endif
  std::ifstream statm("/proc/self/statm");
  std::size_t size_pages = 0, resident_pages = 0;
  statm >> size_pages >> resident_pages;
  return resident_pages * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

/// CPU seconds of `clock` (CLOCK_THREAD_CPUTIME_ID: this thread only, so the
/// other tests' threads do not count; CLOCK_PROCESS_CPUTIME_ID: all threads).
inline double cpuSeconds(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace omnimapper::testing
