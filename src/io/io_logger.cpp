#include "io_logger.h"

#include "omnimapper/core/base/logger.h"

namespace omnimapper::io::detail {

spdlog::logger& ioLogger() {
  static const std::shared_ptr<spdlog::logger> logger = core::namedLogger("io");
  return *logger;
}

}  // namespace omnimapper::io::detail
