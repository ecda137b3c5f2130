// JSON reports: the machine-readable form of every report the library and the
// CLI print (`eval --json`, `optimize --json`). A report is built as an
// nlohmann::ordered_json document (keys keep their insertion order, so the
// output reads in the order the report documents) and serialised by
// dumpJsonReport(), which refuses what JSON cannot hold.
//
// JSON has no NaN or infinity, and a library that writes them as `null`
// hides a diverged solve or an empty statistic behind a value that parses.
// So a non-finite number anywhere in the document is an error naming its key
// path (`ape.rot_deg.rmse`, `alignment.rotation[1][2]`); a value that is
// absent on purpose is written as an explicit null by the report builder.
//
// Threads: pure functions of their argument.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "omnimapper/core/base/status.h"

namespace omnimapper::eval {

/// The document type of every report (insertion-ordered keys).
using JsonDocument = nlohmann::ordered_json;

/// OK when every number in `doc` is finite; else an error naming the first
/// non-finite value's key path and its value ("JSON report: ape.rmse is nan;
/// a JSON number must be finite").
core::Status checkFiniteNumbers(const JsonDocument& doc);

/// `doc` as one line of compact JSON (no trailing newline), or the error of
/// checkFiniteNumbers. Strings are written as UTF-8; invalid UTF-8 bytes are
/// replaced (U+FFFD) rather than failing.
core::Result<std::string> dumpJsonReport(const JsonDocument& doc);

}  // namespace omnimapper::eval
