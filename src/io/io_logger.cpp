#include "io_logger.h"

#include <spdlog/sinks/stdout_color_sinks.h>

namespace omnimapper::io::detail {

spdlog::logger& ioLogger() {
  static std::shared_ptr<spdlog::logger> logger = [] {
    if (auto existing = spdlog::get("io")) return existing;
    return spdlog::stderr_color_mt("io");
  }();
  return *logger;
}

}  // namespace omnimapper::io::detail
