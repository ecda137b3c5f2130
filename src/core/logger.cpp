#include "omnimapper/core/base/logger.h"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <cstdlib>

#include "omnimapper/core/base/check.h"

namespace omnimapper::core {

std::shared_ptr<spdlog::logger> namedLogger(const std::string& name) {
  if (auto existing = spdlog::get(name)) return existing;
  try {
    return spdlog::stderr_color_mt(name);
  } catch (const spdlog::spdlog_ex&) {
    // Another thread registered the name between get() and creation.
    return spdlog::get(name);
  }
}

namespace detail {

void checkFailed(const char* file, int line, const char* condition, const std::string& message) {
  namedLogger("core")->critical("{}:{}: check '{}' failed: {}", file, line, condition, message);
  namedLogger("core")->flush();
  std::abort();
}

}  // namespace detail

}  // namespace omnimapper::core
