// The record a run leaves in its output folder besides the output plugins'
// files: OUT/summary.json (the RunSummary), OUT/config.yaml (the config the
// run used, overrides applied) and OUT/report.html (report::writeRunReport,
// when config.output.report). runMapping writes it at the end of every run
// that got as far as running; `omnimapper report OUT` rebuilds the HTML from
// the first two files alone.
//
// summary.json (docs/report.md lists every key): one object with the
// summary's counters and times, "factors_by_plugin", "plugin_time_s",
// "plugin_elements", "mapper" (core::MapperStatistics), "history" (every
// CommitRecord), "ground_truth" (or null) and "ground_truth_error", the final
// "trajectory" ({"stamps_ns": [...], "poses": [[x, y, z, qx, qy, qz, qw], ...]},
// stamps as integer nanoseconds so that they round-trip exactly),
// "loop_closure_edges" ([[stamp_ns, stamp_ns], ...]) and "summary_text"
// (formatSummary). Built as eval::JsonDocument; a non-finite number is an
// error naming its key, and nothing is written then.
//
// Threads: pure functions of their arguments plus file writes.
#pragma once

#include <string>

#include "omnimapper/core/base/status.h"
#include "omnimapper/io/config.h"
#include "omnimapper/runner/run_mapping.h"

namespace omnimapper::runner {

/// The summary.json text (one line), or the error of a non-finite number.
core::Result<std::string> summaryJson(const RunSummary& summary);

/// Writes OUT/summary.json, OUT/config.yaml and, when config.output.report,
/// OUT/report.html into summary.output_dir, each atomically. The error names
/// the file that could not be written or built.
core::Status writeRunRecord(const RunSummary& summary, const io::Config& config);

}  // namespace omnimapper::runner
