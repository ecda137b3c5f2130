// runMapping: one offline mapping run from a parsed config -- the loop behind
// `omnimapper run`, callable from any program (examples/custom_plugin).
//
//   reader  = registry.createDatasetReader(dataset.type, ...)   window, laziness, memory budget
//   plugins = registry.create*Plugin(...)                       pose, measurement, output
//   mapper  = core::Mapper on the Ceres backend, sensor extrinsics from `sensors`
//   loop:   element = reader.next(); clock.waitUntil(element.stamp);
//           dispatch to the plugins subscribed to its sensor; mapper.commit()
//   end:    flush plugins, mapper.finish() (final batch; output plugins write), stop plugins
//
// The loop stops early, and still finishes the mapper and writes every
// output, when *control.stop becomes true (a SIGINT handler sets it; the
// clock is interrupted from a watcher thread, so a paced wait ends within
// ~20 ms), when the reader fails, or when a plugin rejects an element under
// run.element_errors = fail. Such runtime problems are reported in
// RunSummary::status; setup problems (unknown plugin types, bad parameters,
// sensors the dataset does not have, an output folder that cannot be
// created) are the Result's error and nothing runs.
//
// Reserved plugin parameters (the runner sets them): "sensors" (comma-
// separated, pose and measurement plugins, when the entry lists sensors),
// "output_dir" (output plugins), and for the reader "path" (when
// dataset.path is set) and "error_policy".
//
// Raw data: an element whose subscribers include a measurement plugin that
// needs raw data is loaded (lazy mode) before dispatch and released once the
// mapper has a factor citing it or it is older than the queueing window plus
// max_source_wait; elements only pose plugins consume are released right
// after dispatch.
//
// Logging: sets the level of spdlog's default and of the "core", "io",
// "runner" and "plugin.*" loggers from config.logging.level.
//
// Threads: runs on the caller's thread (plus a small watcher thread while it
// runs). on_progress is called on the caller's thread.
#pragma once

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "omnimapper/core/data/clock.h"
#include "omnimapper/core/mapper/map_snapshot.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/io/config.h"

namespace omnimapper::runner {

/// A progress report (on_progress).
struct RunProgress {
  std::size_t elements = 0;     ///< elements read so far
  core::Timestamp first_stamp;  ///< of the first element
  core::Timestamp stamp;        ///< of the latest element
  /// Fraction of the dataset (or of the window) done, when the reader knows
  /// its extent (DatasetReader::extent()); nullopt otherwise.
  std::optional<double> fraction;
  std::size_t poses = 0;     ///< committed poses
  double wall_time_s = 0.0;  ///< since the loop started
  bool done = false;         ///< the last report, after finish()
};

/// One backend update of the run (a commit that optimised, or the final
/// batch): what the report plots as latency and chi2 over time.
struct CommitRecord {
  double stamp_s = 0.0;    ///< data time of the commit, seconds after the first element
  double wall_s = 0.0;     ///< wall time since the loop started, seconds
  double update_ms = 0.0;  ///< backend wall time of this update, milliseconds
  double chi2 = 0.0;       ///< 2 x the final cost of the active set after the update
  int iterations = 0;      ///< solver iterations
  std::size_t poses = 0;   ///< committed poses after the update
  bool batch = false;      ///< a full batch solve (the final one is)
};

struct RunSummary {
  /// OK, or the runtime error that stopped the loop (outputs were still written).
  core::Status status;
  bool interrupted = false;  ///< stopped by control.stop
  std::size_t elements_read = 0;
  std::size_t elements_dispatched = 0;  ///< handed to at least one plugin
  std::size_t element_errors = 0;       ///< rejected by a plugin (run.element_errors: skip)
  std::size_t poses = 0;                ///< committed poses in the final map
  std::size_t factors = 0;              ///< factors in the final graph
  std::map<std::string, std::size_t> factors_by_plugin;
  /// Wall time each pose and measurement plugin spent in process() on the
  /// run loop's thread, seconds, by instance name (work a plugin does on its
  /// own threads, such as a loop-closure worker, is not included).
  std::map<std::string, double> plugin_time_s;
  /// Elements each of those plugins received, by instance name.
  std::map<std::string, std::size_t> plugin_elements;
  std::size_t loop_closures = 0;
  /// Committed poses that no chain of measurement factors joins to the first
  /// pose or to an absolute measurement (only the Mapper's null-motion links
  /// hold them): tracking was lost and no loop closure found them again. 0
  /// for a connected map.
  std::size_t poses_unconnected = 0;
  /// Landmark variables of the final map (every non-pose estimate whose
  /// type is a landmark: Point2, Point3, Plane3), by type name.
  std::map<std::string, std::size_t> landmarks;
  /// The loop-closure factors of the final graph as the stamps of the two
  /// poses they join (for the report's trajectory plot).
  std::vector<std::pair<core::Timestamp, core::Timestamp>> loop_closure_edges;
  double final_chi2 = 0.0;
  double optimisation_time_s = 0.0;           ///< backend time, all commits and the final batch
  double wall_time_s = 0.0;                   ///< the whole run, set-up included
  std::optional<std::size_t> peak_memory_kb;  ///< VmHWM of this process (Linux)
  std::size_t raw_peak_bytes = 0;             ///< MemoryBudget peak of raw data
  std::size_t budget_refusals = 0;
  /// Input the reader dropped under dataset.error_policy skip / reorder, by
  /// reason (DatasetReader::skippedInput(): "malformed", "odometry jump", ...).
  std::map<std::string, std::size_t> input_skipped;
  core::TimeRange dataset_time;  ///< stamps of the first and last element read
  core::MapperStatistics mapper;
  /// Every update that ran the backend, in order; the last is the final batch.
  std::vector<CommitRecord> history;
  std::filesystem::path output_dir;
  /// The final optimised trajectory (T_world_base of every committed pose
  /// with an estimate, Pose2 lifted to SE(3) with z = 0), as the trajectory
  /// output plugin would write it; empty when nothing was committed.
  core::Trajectory trajectory;
  /// The reader's reference trajectory file (DatasetReader::groundTruthPath()).
  std::optional<std::filesystem::path> ground_truth_path;
  /// When the reader knows the ground truth (DatasetReader::groundTruth(), else
  /// the file groundTruthPath() names): what the run wrote and measured.
  struct GroundTruthReport {
    /// OUT/ground_truth.tum: the reference moved into the trajectory's frame
    /// (its pose at the first estimated stamp made equal to the estimate's).
    std::filesystem::path written;
    std::size_t pairs = 0;       ///< estimated poses associated with the reference
    double ate_rmse_m = 0.0;     ///< APE translation RMSE after SE(3) alignment
    double rpe_rmse_m = 0.0;     ///< RPE translation RMSE, consecutive poses
    double rpe_rot_deg = 0.0;    ///< RPE rotation RMSE
    /// Loop closures against the reference: loop factors evaluated, and those
    /// within 0.5 m / 2 deg of the reference's relative pose (precision =
    /// loop_true_positives / loops); revisits (runs of poses the reference
    /// puts within 5 m of a pose >= 30 s older) and those a true positive
    /// ends in (recall = revisits_found / revisits).
    std::size_t loops = 0;
    std::size_t loop_true_positives = 0;
    std::size_t revisits = 0;
    std::size_t revisits_found = 0;
  };
  std::optional<GroundTruthReport> ground_truth;
  /// Why there is no report although the reader has a reference (unreadable,
  /// no overlap, ...); empty otherwise. Never fails the run.
  std::string ground_truth_error;
};

struct RunControl {
  /// Set to true (from any thread or a signal handler) to finish early.
  const std::atomic<bool>* stop = nullptr;
  /// Periodic progress, every progress_period_s of wall time and once at the end.
  std::function<void(const RunProgress&)> on_progress;
  double progress_period_s = 0.5;
  /// Wall clock of the playback clock; null: std::chrono::steady_clock (tests inject a fake).
  std::shared_ptr<core::TimeSource> time_source;
};

/// Runs the mapping job `config` describes with the plugins `registry` knows.
core::Result<RunSummary> runMapping(const io::Config& config, const core::PluginRegistry& registry,
                                    const RunControl& control = RunControl());

/// The end-of-run summary as text lines (poses, factors by plugin, loop
/// closures, optimisation and wall time, peak memory, ...).
std::string formatSummary(const RunSummary& summary);

/// VmHWM (peak resident set) from /proc/self/status, kB; nullopt where unavailable.
std::optional<std::size_t> peakResidentKb();

/// Resets VmHWM to the current resident set (writes "5" to
/// /proc/self/clear_refs, Linux >= 4.0), so that several runs in one process
/// each report their own peak; false where that is unavailable.
bool resetPeakResident();

}  // namespace omnimapper::runner
