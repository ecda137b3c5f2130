// namedLogger: the one way OmniMapper modules and plugins get their spdlog
// logger ("core", "io", "runner", "plugin.<name>", ...).
//
// The logger is created on first use with a coloured stderr sink, or the one
// the application registered under that name first is returned, so a program
// controls level and sinks by registering its own before the run.
// Thread-safe: concurrent first calls for the same name return the same
// logger (spdlog's registry is synchronised; a lost creation race falls back
// to the winner's logger). Never returns null.
#pragma once

#include <spdlog/spdlog.h>

#include <memory>
#include <string>

namespace omnimapper::core {

std::shared_ptr<spdlog::logger> namedLogger(const std::string& name);

}  // namespace omnimapper::core
