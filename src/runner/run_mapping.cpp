// The run loop: read, pace, dispatch, commit; then finish and summarise.
// Setup is in run_setup.cpp, the summary text in run_summary.cpp.
#include "omnimapper/runner/run_mapping.h"

#include <chrono>
#include <thread>

#include "omnimapper/core/data/data_batch.h"
#include "omnimapper/core/mapper/sensor_frames.h"
#include "omnimapper/eval/evaluation.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/runner/run_record.h"
#include "loop_closure_report.h"
#include "run_setup.h"
#include "wall_clock.h"

namespace omnimapper::runner {

using core::Element;
using core::Result;
using core::Status;
using core::Timestamp;
using detail::runnerLogger;
using detail::SteadyClock;

namespace {

// Interrupts the playback clock when the stop flag rises, so a paced wait
// for a distant element ends promptly (a signal handler may only set a flag).
class StopWatcher {
 public:
  StopWatcher(const std::atomic<bool>* stop, core::Clock& clock) {
    if (stop == nullptr) return;
    thread_ = std::thread([this, stop, &clock] {
      while (!done_.load()) {
        if (stop->load()) {
          clock.interrupt();
          return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  }
  ~StopWatcher() {
    done_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  StopWatcher(const StopWatcher&) = delete;
  StopWatcher& operator=(const StopWatcher&) = delete;

 private:
  std::atomic<bool> done_{false};
  std::thread thread_;
};

class RunLoop {
 public:
  RunLoop(detail::RunSetup& run, const io::Config& config, const RunControl& control,
          RunSummary& summary)
      : run_(run), config_(config), control_(control), summary_(summary) {}

  // Reads every element (or until stopped), then finishes the mapper.
  Status loop() {
    while (true) {
      if (control_.stop != nullptr && control_.stop->load()) return interrupted();
      auto next = run_.reader->next();
      if (!next.ok()) return next.status();
      if (!next->has_value()) return Status::Ok();
      Element element = std::move(**next);
      noteElement(element);
      if (run_.clock->waitUntil(element.stamp) == core::WaitResult::kInterrupted) {
        run_.budget->release(element);
        return interrupted();
      }
      if (Status s = dispatch(element); !s) return s;
      run_.mapper->notifyTime(element.stamp);
      if (Status s = commitIfDue(element.stamp); !s) return s;
      reportProgress(false);
    }
  }

  // Flush, final batch (the output plugins write), stop. Runs after any loop outcome.
  Status finish() {
    for (const auto& m : run_.measurement_plugins) m->flush();
    Status status = Status::Ok();
    auto result = run_.mapper->finish();
    if (!result.ok()) status = result.status();
    else record(*result, summary_.dataset_time.end);
    for (const auto& m : run_.measurement_plugins) m->stop();
    for (const auto& p : run_.pose_plugins) p->stop();
    inflight_.releaseRaw([](const Element&) { return true; }, run_.budget.get());
    inflight_.clear();
    return status;
  }

  void reportProgress(bool done) {
    if (!control_.on_progress) return;
    const double now = detail::secondsSince(start_);
    if (!done && now - last_progress_ < control_.progress_period_s) return;
    last_progress_ = now;
    RunProgress p;
    p.elements = summary_.elements_read;
    p.first_stamp = summary_.dataset_time.start;
    p.stamp = summary_.dataset_time.end;
    if (run_.extent) {
      const double span = core::secondsBetween(run_.extent->start, run_.extent->end);
      const double done_s = core::secondsBetween(run_.extent->start, p.stamp);
      p.fraction = std::clamp(done_s / span, 0.0, 1.0);  // < 1 when interrupted
    }
    p.poses = run_.mapper->statistics().committed_poses;
    p.wall_time_s = now;
    p.done = done;
    control_.on_progress(p);
  }

 private:
  void record(const core::CommitResult& r, Timestamp stamp) {
    if (!r.optimised) return;
    CommitRecord c;
    c.stamp_s = core::secondsBetween(summary_.dataset_time.start, stamp);
    c.wall_s = detail::secondsSince(start_);
    c.update_ms = r.update.wall_time_s * 1e3;
    c.chi2 = 2.0 * r.update.final_cost;
    c.iterations = r.update.iterations;
    c.poses = run_.mapper->statistics().committed_poses;
    c.batch = r.update.batch;
    summary_.history.push_back(c);
  }

  Status interrupted() {
    summary_.interrupted = true;
    runnerLogger().info("interrupted: finishing with the {} elements read", summary_.elements_read);
    return Status::Ok();
  }

  void noteElement(const Element& e) {
    if (summary_.elements_read == 0) {
      summary_.dataset_time = core::TimeRange::at(e.stamp);
      run_.clock->start(e.stamp);
      last_commit_ = e.stamp;
    }
    summary_.dataset_time.end = std::max(summary_.dataset_time.end, e.stamp);
    ++summary_.elements_read;
  }

  // Hands the element to every plugin subscribed to its sensor.
  Status dispatch(Element& e) {
    auto it = run_.subscribers.find(e.sensor);
    if (it == run_.subscribers.end()) {
      run_.budget->release(e);
      return Status::Ok();
    }
    const detail::Subscribers& sub = it->second;
    Status s = Status::Ok();
    if (sub.needs_raw && !e.hasRaw()) s = run_.reader->load(e);
    for (std::size_t k = 0; s && k < sub.pose.size(); ++k) {
      s = timed(*sub.pose[k], e);
    }
    for (std::size_t k = 0; s && k < sub.measurement.size(); ++k) {
      s = timed(*sub.measurement[k], e);
    }
    ++summary_.elements_dispatched;
    if (sub.keep_until_factor && s) {
      inflight_.pushBack(e);
    } else {
      run_.budget->release(e);
    }
    if (s) return s;
    if (config_.run.element_errors == io::ElementErrorPolicy::kFail) return s;
    if (summary_.element_errors++ < 10) runnerLogger().warn("skipped: {}", s.message());
    return Status::Ok();
  }

  // process() with its wall time added to the plugin's total (two clock
  // reads per call: negligible next to any plugin's work).
  template <typename Plugin>
  Status timed(Plugin& plugin, Element& e) {
    const auto t0 = SteadyClock::now();
    Status s = plugin.process(e);
    summary_.plugin_time_s[plugin.name()] += detail::secondsSince(t0);
    ++summary_.plugin_elements[plugin.name()];
    return s;
  }

  Status commitIfDue(Timestamp stamp) {
    if (core::secondsBetween(last_commit_, stamp) < config_.run.commit_period_s)
      return Status::Ok();
    last_commit_ = stamp;
    auto r = run_.mapper->commit();
    if (!r.ok()) return r.status();
    record(*r, stamp);
    // Raw data is released once its factors exist, or once the element is
    // older than anything the mapper may still wait for.
    const double keep_s = config_.mapper.commit_delay_s + config_.mapper.max_source_wait_s;
    const Timestamp horizon(stamp.nanoseconds() - static_cast<std::int64_t>(keep_s * 1e9));
    core::Mapper& mapper = *run_.mapper;
    inflight_.releaseRaw(
        [&](const Element& e) { return mapper.hasFactorsFor(e.id) || e.stamp < horizon; },
        run_.budget.get());
    while (!inflight_.empty() && !inflight_.front().hasRaw()) inflight_.popFront();
    return Status::Ok();
  }

  detail::RunSetup& run_;
  const io::Config& config_;
  const RunControl& control_;
  RunSummary& summary_;
  core::DataBatch inflight_;  ///< dispatched elements whose raw data a plugin may still need
  Timestamp last_commit_;
  const SteadyClock::time_point start_ = SteadyClock::now();
  double last_progress_ = -1e300;
};

Status startPlugins(detail::RunSetup& run) {
  for (const auto& p : run.pose_plugins) {
    if (Status s = p->start(*run.mapper); !s) {
      return Status::Error("pose plugin '" + p->name() + "': start: " + s.message());
    }
  }
  for (const auto& m : run.measurement_plugins) {
    if (Status s = m->start(*run.mapper); !s) {
      return Status::Error("measurement plugin '" + m->name() + "': start: " + s.message());
    }
  }
  return Status::Ok();
}

// The same conversion as the trajectory output plugin's (core::trajectoryOf),
// so callers such as compare need no file round trip.
core::Trajectory finalTrajectory(const core::MapSnapshot& snapshot) {
  return core::trajectoryOf(snapshot);
}

// The reader's reference in the estimate's frame: every reference pose is
// premultiplied by T = est(t0) * ref(t0)^-1, t0 the first estimated stamp the
// reference covers, so the written file overlays the trajectory directly.
// (The reported ATE aligns by SE(3) over all poses and does not depend on it.)
core::Result<core::Trajectory> anchoredReference(const core::Trajectory& reference,
                                                 const core::Trajectory& estimate) {
  for (const core::StampedPose3& e : estimate) {
    const auto r = reference.interpolate(e.stamp);
    if (!r) continue;
    const core::Pose3 T = e.pose * r->inverse();
    core::Trajectory out;
    out.reserve(reference.size());
    for (const core::StampedPose3& p : reference) {
      if (Status s = out.append(p.stamp, T * p.pose); !s) return s;
    }
    return out;
  }
  return Status::Error("the reference trajectory covers none of the estimated stamps (" +
                       estimate.startTime().toString() + " .. " + estimate.endTime().toString() +
                       " s; reference " + reference.startTime().toString() + " .. " +
                       reference.endTime().toString() + " s)");
}

// OUT/ground_truth.tum and the ATE / RPE of the final trajectory against it.
void reportGroundTruth(const detail::RunSetup& run, RunSummary& summary) {
  std::optional<core::Trajectory> reference = run.reader->groundTruth();
  if (!reference && summary.ground_truth_path) {
    auto read = io::readTrajectory(*summary.ground_truth_path);
    if (!read.ok()) {
      summary.ground_truth_error = read.error();
      return;
    }
    reference = std::move(read).value();
  }
  if (!reference || reference->empty() || summary.trajectory.size() < 2) return;
  auto anchored = anchoredReference(*reference, summary.trajectory);
  if (!anchored.ok()) {
    summary.ground_truth_error = anchored.error();
    return;
  }
  RunSummary::GroundTruthReport report;
  report.written = summary.output_dir / "ground_truth.tum";
  if (Status s = io::writeTum(report.written, *anchored); !s) {
    summary.ground_truth_error = s.message();
    return;
  }
  auto result = eval::evaluate(*anchored, summary.trajectory);
  if (!result.ok()) {
    summary.ground_truth_error = result.error();
    return;
  }
  report.pairs = result->matched.size();
  report.ate_rmse_m = result->ape.translation.rmse;
  report.rpe_rmse_m = result->rpe.translation.rmse;
  report.rpe_rot_deg = result->rpe.rotation_deg.rmse;
  if (auto snapshot = run.mapper->latestSnapshot(); snapshot && snapshot->graph) {
    const detail::LoopClosureCounts loops =
        detail::evaluateLoopClosures(*snapshot->graph, *anchored, summary.trajectory);
    report.loops = loops.loops;
    report.loop_true_positives = loops.true_positives;
    report.revisits = loops.revisits;
    report.revisits_found = loops.revisits_found;
  }
  summary.ground_truth = report;
}

void fillSummary(const detail::RunSetup& run, RunSummary& summary) {
  summary.mapper = run.mapper->statistics();
  summary.optimisation_time_s = summary.mapper.optimisation_time_s;
  summary.loop_closures = summary.mapper.loop_closures;
  summary.ground_truth_path = run.reader->groundTruthPath();
  if (auto snapshot = run.mapper->latestSnapshot()) {
    summary.poses = snapshot->numPoses();
    summary.trajectory = finalTrajectory(*snapshot);
    summary.final_chi2 = snapshot->chi2;
    for (const auto& [key, value] : snapshot->estimates) {
      const core::VariableKind kind = value.type().kind;
      if (kind == core::VariableKind::kPoint2 || kind == core::VariableKind::kPoint3 ||
          kind == core::VariableKind::kPlane3) {
        ++summary.landmarks[value.type().name()];
      }
    }
    if (snapshot->graph) {
      // Bounded history: the graph holds the live window; the factors that
      // retired with the past are counted in the statistics.
      const core::MapperStatistics& retired = snapshot->stats;
      summary.factors = snapshot->graph->numEdges() + retired.retired_factors;
      summary.factors_by_plugin = snapshot->graph->edgeCountByPlugin();
      for (const auto& [plugin, n] : retired.retired_factors_by_plugin)
        summary.factors_by_plugin[plugin] += n;
      summary.loop_closures = snapshot->graph->numLoopClosures() + retired.retired_loop_closures;
      summary.poses_unconnected =
          detail::countUnconnectedPoses(*snapshot->graph, snapshot->trajectory);
      for (const auto& [id, edge] : snapshot->graph->edges()) {
        if (!edge.loop_closure || edge.vertices.size() != 2) continue;
        const core::GraphVertex* a = snapshot->graph->vertex(edge.vertices[0]);
        const core::GraphVertex* b = snapshot->graph->vertex(edge.vertices[1]);
        if (a && b && a->time && b->time)
          summary.loop_closure_edges.emplace_back(*a->time, *b->time);
      }
    }
  }
  summary.raw_peak_bytes = run.budget->peak();
  summary.budget_refusals = run.budget->refusals();
  summary.input_skipped = run.reader->skippedInput();
  reportGroundTruth(run, summary);
}

}  // namespace

Result<RunSummary> runMapping(const io::Config& config, const core::PluginRegistry& registry,
                              const RunControl& control) {
  const auto start = SteadyClock::now();
  if (Status s = detail::applyLogLevel(config.logging.level); !s) return s;
  if (Status s = config.validate(); !s) return s;
  auto setup = detail::buildRun(config, registry, control);
  if (!setup.ok()) return setup.status();
  detail::RunSetup& run = *setup;

  RunSummary summary;
  summary.output_dir = config.output.dir;
  // The output folder holds one run at a time (docs/config.md, input policy):
  // temporaries of a killed writer go, the previous run's files (its
  // manifest lists them) go, and the manifest is written again last.
  if (const std::size_t n = io::removeStaleTemporaries(config.output.dir); n > 0) {
    runnerLogger().info("removed {} stale temporary file(s) of a killed run from {}", n,
                        config.output.dir.string());
  }
  auto previous = io::beginRun(config.output.dir);
  if (!previous.ok()) return previous.status();
  if (previous->removed > 0) {
    runnerLogger().info("removed the previous run's {} output file(s) from {}", previous->removed,
                        config.output.dir.string());
  }
  if (Status s = startPlugins(run); !s) {
    for (const auto& m : run.measurement_plugins) m->stop();
    for (const auto& p : run.pose_plugins) p->stop();
    return s;
  }
  RunLoop loop(run, config, control, summary);
  {
    StopWatcher watcher(control.stop, *run.clock);
    summary.status = loop.loop();
  }
  if (!summary.status) runnerLogger().error("{}", summary.status.message());
  // Whatever stopped the loop, everything read so far is optimised and written.
  const Status finished = loop.finish();
  if (summary.status && !finished) summary.status = finished;
  fillSummary(run, summary);
  if (summary.status && summary.mapper.output_errors > 0) {
    summary.status = Status::Error(std::to_string(summary.mapper.output_errors) +
                                   " output plugin call(s) failed (see the log above)");
  }
  // Last: the manifest says the folder is complete (an interrupted or failed
  // run still wrote every output with the data so far).
  if (Status s = io::finishRun(config.output.dir, *previous); !s) {
    runnerLogger().error("{}", s.message());
    if (summary.status) summary.status = s;
  }
  summary.peak_memory_kb = peakResidentKb();
  summary.wall_time_s = detail::secondsSince(start);
  // The record (summary.json, config.yaml, report.html) is part of the
  // outputs: a failure to write it fails the run like an output plugin's.
  if (Status s = writeRunRecord(summary, config); !s) {
    runnerLogger().error("{}", s.message());
    if (summary.status) summary.status = s;
  }
  loop.reportProgress(true);
  return summary;
}

}  // namespace omnimapper::runner
