// The named logger of omnimapper::core ("core"); private to src/core.
#pragma once

#include <spdlog/spdlog.h>

namespace omnimapper::core::detail {

/// The "core" logger, created on first use (or the one the application
/// registered under that name, so the CLI can set its level and sinks).
spdlog::logger& coreLogger();

}  // namespace omnimapper::core::detail
