// The named logger of omnimapper::io ("io"); private to src/io.
#pragma once

#include <spdlog/spdlog.h>

namespace omnimapper::io::detail {

/// The "io" logger, created on first use (or the one the application
/// registered under that name, so it controls level and sinks).
spdlog::logger& ioLogger();

}  // namespace omnimapper::io::detail
