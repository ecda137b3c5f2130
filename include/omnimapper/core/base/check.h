// OMNIMAPPER_CHECK: the assert tier of the error model (STYLE.md "three
// tiers"). A check guards an invariant that only a programming error can
// break (an index out of range, a factor built with mismatched sizes); bad
// input from files or configs is a Status, never a CHECK.
//
//   OMNIMAPPER_CHECK(it != values_.end(), "Values::at: no variable {}", key.toString());
//
// On failure it logs "file:line: check 'cond' failed: <message>" through the
// "core" logger at critical level and aborts. Active in every build type
// (unlike assert). The message is fmt-formatted and only built on failure.
#pragma once

#include <spdlog/fmt/fmt.h>

#include <string>

namespace omnimapper::core::detail {

/// Logs the failed check and aborts (never returns).
[[noreturn]] void checkFailed(const char* file, int line, const char* condition,
                              const std::string& message);

}  // namespace omnimapper::core::detail

#define OMNIMAPPER_CHECK(cond, ...)                                                        \
  do {                                                                                     \
    if (!(cond)) {                                                                         \
      ::omnimapper::core::detail::checkFailed(__FILE__, __LINE__, #cond,                   \
                                              ::fmt::format(__VA_ARGS__));                 \
    }                                                                                      \
  } while (false)
