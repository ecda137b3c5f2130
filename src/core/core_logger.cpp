#include "core_logger.h"

#include <spdlog/sinks/stdout_color_sinks.h>

namespace omnimapper::core::detail {

spdlog::logger& coreLogger() {
  // A function-local static makes creation thread-safe; reusing a logger the
  // application registered first keeps level and sinks under its control.
  static std::shared_ptr<spdlog::logger> logger = [] {
    if (auto existing = spdlog::get("core")) return existing;
    auto created = spdlog::stderr_color_mt("core");
    return created;
  }();
  return *logger;
}

}  // namespace omnimapper::core::detail
