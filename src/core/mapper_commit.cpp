// Mapper: the commit path (commit thread only). It moves what has left the
// queueing window into the backend, joins new poses to the chain through the
// PoseSplicer, optimises and publishes a snapshot.
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_set>

#include "omnimapper/core/base/logger.h"
#include "omnimapper/core/mapper/mapper.h"
#include "omnimapper/core/graph/prior_factor.h"
#include "pose_ops.h"
#include "pose_splicer.h"
#include "trajectory_manager.h"

namespace omnimapper::core {

namespace {

constexpr const char* kAnchorName = "anchor";

// latest - delay, saturating at the smallest stamp.
Timestamp windowCutoff(Timestamp latest, double delay_s) {
  const auto delay = static_cast<std::int64_t>(std::llround(delay_s * 1e9));
  const std::int64_t lo = std::numeric_limits<std::int64_t>::min();
  return Timestamp(latest.nanoseconds() < lo + delay ? lo : latest.nanoseconds() - delay);
}

}  // namespace

Result<CommitResult> Mapper::commit() {
  if (finished_.load()) return Status::Error("Mapper::commit after finish");
  return runCommit(/*final=*/false);
}

Result<CommitResult> Mapper::finish() {
  if (finished_.exchange(true)) return Status::Error("Mapper::finish called twice");
  return runCommit(/*final=*/true);
}

Result<CommitResult> Mapper::runCommit(bool final) {
  std::lock_guard<std::mutex> commit_lock(commit_mutex_);
  CommitResult result;

  // 1. The poses that have left the queueing window, in time order.
  std::vector<Candidate> candidates;
  Timestamp latest;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    latest = trajectory_->latest().value_or(Timestamp());
    const Timestamp cutoff = final ? Timestamp(std::numeric_limits<std::int64_t>::max())
                                   : windowCutoff(latest, options_.commit_delay_s);
    for (auto& [t, rec] : trajectory_->uncommittedUpTo(cutoff)) {
      candidates.push_back({t, rec.key, rec.initial});
    }
    if (bounded_) dropLateLocked(candidates);
  }

  // 2. Join each to the committed chain, splicing where it falls inside a
  //    committed interval. A pose whose sources are not ready stops the pass:
  //    later poses would otherwise be linked across it and spliced again.
  const double patience_s = options_.commit_delay_s + options_.max_source_wait_s;
  for (const Candidate& c : candidates) {
    const bool give_up = final || secondsBetween(c.t, latest) > patience_s;
    bool waiting = false;
    if (Status s = commitPose(c, give_up, result, waiting); !s) return s;
    if (waiting) {
      result.waiting_for_source = true;
      break;
    }
  }

  // 3. The queued factors whose variables are all in the backend now (with
  //    the non-pose variables they bring in).
  std::vector<PendingFactor> ready;
  std::vector<std::pair<Key, PendingVariable>> variables;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<PendingFactor> waiting;
    for (PendingFactor& pf : pending_factors_) {
      bool all = true;
      for (Key k : pf.factor->keys()) {
        if (trajectory_->isPose(k) && !trajectory_->isCommitted(k)) all = false;
      }
      if (!all) {
        waiting.push_back(std::move(pf));
        continue;
      }
      for (Key k : pf.factor->keys()) {
        if (auto it = pending_variables_.find(k); it != pending_variables_.end()) {
          variables.emplace_back(k, std::move(it->second));
          pending_variables_.erase(it);
        }
      }
      ready.push_back(std::move(pf));
    }
    pending_factors_ = std::move(waiting);
    result.pending_factors = pending_factors_.size();
    result.pending_poses = trajectory_->numUncommitted();
  }
  commitFactors(std::move(ready), std::move(variables), result);

  // 4. Optimise and publish to the output plugins.
  optimiseAndPublish(final, result);
  return result;
}

Status Mapper::commitPose(const Candidate& c, bool give_up_waiting, CommitResult& result,
                          bool& waiting) {
  detail::PoseSplicer::Plan plan;
  detail::PoseSplicer::Counters counters;
  if (!splicer_->plan(c.t, c.key, give_up_waiting, plan, counters)) {
    waiting = true;
    return Status::Ok();
  }
  // Re-initialise from the (optimised) neighbour and the new link: the value
  // computed at creation may predate several optimisations.
  const Variable initial = splicer_->initialFromNeighbours(plan, *backend_).value_or(c.initial);
  if (Status s = backend_->addVariable(c.key, initial); !s) {
    return Status::Error("commit: pose " + c.key.toString() + " at " + c.t.toString() + ": " +
                         s.message());
  }
  graph_.addVertex(GraphVertex{c.key, initial.type(), initial, true, c.t});
  graph_.addToCluster(c.t, c.key);
  if (!anchored_) {
    if (Status s = anchor(c.key, initial); !s) return s;
    anchored_ = true;
  }
  splicer_->apply(plan, *backend_, graph_, counters);

  result.poses_committed += 1;
  result.splices += plan.splice ? 1 : 0;
  result.links_added += counters.links_added;
  result.links_removed += counters.links_removed;

  std::lock_guard<std::mutex> lock(mutex_);
  trajectory_->markCommitted(c.key);
  stats_.committed_poses += 1;
  stats_.splices += plan.splice ? 1 : 0;
  stats_.source_timeouts += counters.timeouts;
  stats_.invalid_source_answers += counters.invalid;
  stats_.continuous_factors += counters.continuous_added;
  stats_.continuous_factors -= counters.continuous_removed;
  stats_.null_motion_factors += counters.null_added;
  stats_.null_motion_factors -= counters.null_removed;
  return Status::Ok();
}

Status Mapper::anchor(Key key, const Variable& value) {
  switch (options_.anchor) {
    case AnchorMode::kNone:
      return Status::Ok();
    case AnchorMode::kConstant:
      graph_.setOptimisable(key, false);
      return backend_->setConstant(key, true);
    case AnchorMode::kPrior:
      break;
  }
  auto noise = detail::priorNoise(options_.dimension, options_.anchor_sigma_translation,
                                  options_.anchor_sigma_rotation);
  if (!noise.ok()) return noise.status();
  auto factor = std::make_shared<PriorFactor>(key, value, *noise);
  auto id = backend_->addFactor(factor);
  if (!id.ok())
    return Status::Error("commit: anchor prior on " + key.toString() + ": " + id.error());
  FactorMetadata meta;
  meta.plugin = kAnchorName;
  graph_.addEdge(makeGraphEdge(*id, *factor, meta, TimeRange::at(*graph_.vertex(key)->time)));
  return Status::Ok();
}

void Mapper::commitFactors(std::vector<PendingFactor> factors,
                           std::vector<std::pair<Key, PendingVariable>> variables,
                           CommitResult& result) {
  for (auto& [key, var] : variables) {
    if (Status s = backend_->addVariable(key, var.initial); !s) {
      namedLogger("core")->error("commit: variable {}: {}", key.toString(), s.message());
      continue;
    }
    if (var.constant) backend_->setConstant(key, true);
    graph_.addVertex(GraphVertex{key, var.initial.type(), var.initial, !var.constant, var.time});
    if (var.time) graph_.addToCluster(*var.time, key);
  }
  for (PendingFactor& pf : factors) {
    auto id = backend_->addFactor(pf.factor);
    if (!id.ok()) {
      // The mapper checked keys and types at addFactor; what is left is the
      // backend's own validation (e.g. NaN in a value). Counted and logged,
      // so a broken plugin is visible in the summary.
      ++result.factors_rejected;
      namedLogger("core")->warn("commit: {} factor from '{}' refused: {}", pf.factor->typeName(),
                                pf.metadata.plugin, id.error());
      continue;
    }
    // Without a time in the metadata, the edge spans its pose variables.
    std::optional<TimeRange> span;
    for (Key k : pf.factor->keys()) {
      const GraphVertex* v = graph_.vertex(k);
      if (v == nullptr || !v->time) continue;
      span =
          span ? TimeRange::between(std::min(span->start, *v->time), std::max(span->end, *v->time))
               : TimeRange::at(*v->time);
    }
    graph_.addEdge(makeGraphEdge(*id, *pf.factor, pf.metadata, span.value_or(TimeRange{})));
    ++result.factors_committed;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.factors_committed += result.factors_committed;
  stats_.factors_rejected += result.factors_rejected;
}

void Mapper::optimiseAndPublish(bool final, CommitResult& result) {
  const bool changed = result.poses_committed + result.factors_committed + result.links_removed > 0;
  if (!final && (!changed || !options_.optimize_on_commit)) return;
  if (backend_->numVariables() > 0) {
    result.update =
        (final && options_.batch_on_finish) ? backend_->optimizeBatch() : backend_->update();
    result.optimised = true;
    retire(result.update);
    forgetRetiredInSources();
  }
  auto snapshot = makeSnapshot(final, result.update);
  for (const auto& output : outputs_) {
    const Status s = final ? output->onFinish(*snapshot) : output->onUpdate(*snapshot);
    if (s) continue;
    namedLogger("core")->error("output '{}': {}", output->name(), s.message());
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.output_errors;
  }
}

void Mapper::dropLateLocked(std::vector<Candidate>& candidates) {
  if (!retired_until_) return;
  std::size_t dropped = 0;
  std::unordered_set<Key> late;
  for (const Candidate& c : candidates) {
    if (c.t > *retired_until_) continue;
    late.insert(c.key);
    trajectory_->erase(c.key);
    ++dropped;
  }
  if (dropped == 0) return;
  candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                  [&](const Candidate& c) { return late.count(c.key) > 0; }),
                   candidates.end());
  std::size_t factors = 0;
  std::vector<PendingFactor> kept;
  for (PendingFactor& pf : pending_factors_) {
    const auto& keys = pf.factor->keys();
    if (std::any_of(keys.begin(), keys.end(), [&](Key k) { return late.count(k) > 0; })) {
      ++factors;
    } else {
      kept.push_back(std::move(pf));
    }
  }
  pending_factors_ = std::move(kept);
  // The first drop is worth a warning; the counters carry the rest to the summary.
  if (stats_.late_poses_dropped == 0) {
    namedLogger("core")->warn(
        "commit: {} pose(s) at or before {} s arrived after that part of the trajectory "
        "retired (older than the fixed lag); dropped with {} factor(s). Later drops are "
        "counted in the summary only",
        dropped, retired_until_->toString(), factors);
  }
  stats_.late_poses_dropped += dropped;
  stats_.late_factors_dropped += factors;
}

void Mapper::retire(const UpdateStats& update) {
  if (!bounded_ || update.marginalized.empty()) return;
  MapperStatistics counts;
  std::vector<Key> poses, others;
  std::vector<ElementId> elements;
  for (const auto& [key, value] : update.marginalized) {
    const GraphVertex* vertex = graph_.vertex(key);
    const std::optional<Timestamp> t = vertex ? vertex->time : std::nullopt;
    for (const GraphEdge& e : graph_.retireVertex(key)) {
      ++counts.retired_factors;
      ++counts.retired_factors_by_plugin[e.plugin];
      if (e.loop_closure) ++counts.retired_loop_closures;
      elements.insert(elements.end(), e.source_elements.begin(), e.source_elements.end());
    }
    if (key.chr() != 'x') {
      others.push_back(key);
      continue;
    }
    if (!t || !value.type().isPose()) continue;
    frozen_.add(FrozenPose(*t, key, value));
    splicer_->forget(*t);
    poses.push_back(key);
  }
  retired_until_ = frozen_.newestTime();
  std::lock_guard<std::mutex> lock(mutex_);
  for (Key k : poses) trajectory_->erase(k);
  // Retired non-pose variables (velocities, biases, landmarks) are forgotten
  // too; a factor naming one is refused as unknown.
  for (Key k : others) variable_types_.erase(k);
  // The raw data of these elements was released long ago; nothing asks again.
  for (ElementId id : elements) elements_with_factors_.erase(id);
  stats_.retired_poses += poses.size();
  stats_.retired_factors += counts.retired_factors;
  stats_.retired_loop_closures += counts.retired_loop_closures;
  for (const auto& [plugin, n] : counts.retired_factors_by_plugin)
    stats_.retired_factors_by_plugin[plugin] += n;
}

void Mapper::forgetRetiredInSources() {
  // Outside the state mutex: pose sources are plugin code. Nothing asks for
  // an interval that starts before the retired past (dropLateLocked).
  if (!retired_until_) return;
  for (const auto& source : sources_) source->forgetBefore(*retired_until_);
}

std::shared_ptr<const MapSnapshot> Mapper::makeSnapshot(bool final, const UpdateStats& update) {
  auto s = std::make_shared<MapSnapshot>();
  s->sequence = ++sequence_;
  s->final = final;
  s->dimension = options_.dimension;
  s->trajectory = splicer_->committed();
  // Bounded history: the live estimates only; the retired poses come with
  // their own (shared, not copied) in `frozen`.
  s->estimates = bounded_ ? backend_->activeEstimates() : backend_->estimates();
  s->frozen = frozen_.publish();
  bool covariances = false;
  for (const auto& output : outputs_) covariances = covariances || output->wantsCovariances();
  if (covariances) {
    for (const auto& [t, key] : s->trajectory) {
      auto cov = backend_->marginalCovariance(key);
      if (cov.ok()) s->covariances.emplace(key, std::move(cov).value());
    }
  }
  s->update = update;
  s->chi2 = backend_->chi2();
  // Estimates in the graph copy are the new ones (set before copying).
  for (const auto& [key, value] : s->estimates) graph_.setEstimate(key, value);
  s->graph = std::make_shared<const HighLevelGraph>(graph_);
  // A copy per snapshot (a few entries), so a snapshot stays self-contained
  // and immutable even if a program reconfigures frames between runs.
  s->sensor_frames = std::make_shared<const SensorFrames>(frames_);
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.commits += 1;
  stats_.optimisation_time_s += update.wall_time_s;
  s->latest_time = trajectory_->latest().value_or(Timestamp());
  s->stats = stats_;
  s->stats.factors_pending = pending_factors_.size();
  if (!attached_published_ || attached_published_->size() != attached_.size()) {
    attached_published_ = std::make_shared<const std::vector<AttachedData>>(attached_);
  }
  s->attached = attached_published_;
  latest_snapshot_ = s;
  return s;
}

}  // namespace omnimapper::core
