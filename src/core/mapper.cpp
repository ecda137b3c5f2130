// Mapper: construction, configuration and the thread-safe API plugins call
// (pose lookup/creation, factor and variable queueing). The commit path is
// in mapper_commit.cpp.
#include "omnimapper/core/mapper/mapper.h"

#include "pose_ops.h"
#include "pose_splicer.h"
#include "trajectory_manager.h"

namespace omnimapper::core {

Result<std::unique_ptr<Mapper>> Mapper::create(const MapperOptions& options,
                                               std::unique_ptr<Backend> backend) {
  if (Status s = options.validate(); !s) return s;
  if (!backend) return Status::Error("Mapper::create: null backend");
  if (options.history == HistoryMode::kBounded &&
      backend->options().mode != BackendMode::kFixedLag) {
    return Status::Error("mapper.history: bounded needs backend.mode: fixed_lag (only a "
                         "fixed-lag backend marginalises the past); use auto or full");
  }
  return std::unique_ptr<Mapper>(new Mapper(options, std::move(backend)));
}

bool Mapper::boundedHistory(HistoryMode history, BackendMode mode) {
  switch (history) {
    case HistoryMode::kFull:
      return false;
    case HistoryMode::kBounded:
      return true;
    case HistoryMode::kAuto:
      break;
  }
  return mode == BackendMode::kFixedLag;
}

Mapper::Mapper(const MapperOptions& options, std::unique_ptr<Backend> backend)
    : options_(options),
      backend_(std::move(backend)),
      bounded_(boundedHistory(options.history, backend_->options().mode)),
      trajectory_(std::make_unique<detail::TrajectoryManager>(options.time_tolerance_ns)) {
  // validate() bounded the sigmas, so the model always exists.
  auto null_noise = detail::betweenNoise(options_.dimension, options_.null_motion_sigma_translation,
                                         options_.null_motion_sigma_rotation);
  splicer_ = std::make_unique<detail::PoseSplicer>(options_, sources_, *null_noise);
}

Mapper::~Mapper() = default;

void Mapper::addPoseSource(std::shared_ptr<PosePlugin> source) {
  if (source) sources_.push_back(std::move(source));
}

void Mapper::addOutput(std::shared_ptr<OutputPlugin> output) {
  if (output) outputs_.push_back(std::move(output));
}

// ---- poses -------------------------------------------------------------------

Variable Mapper::initialValue(Timestamp t,
                              const std::optional<std::pair<Timestamp, Variable>>& nearest) const {
  if (!nearest) {
    return options_.dimension == 2 ? Variable::fromPose2(options_.initial_pose2)
                                   : Variable::fromPose3(options_.initial_pose3);
  }
  const auto& [tn, xn] = *nearest;
  const VariableType want = detail::poseType(options_.dimension);
  for (const auto& source : sources_) {
    // Sources answer for t0 < t1 only; a pose before its neighbour uses the
    // inverse motion.
    const bool forward = tn < t;
    const RelativeMotion m = forward ? source->relativePose(tn, t) : source->relativePose(t, tn);
    if (!m.isAvailable() || m.T_b0_b1.type() != want || !m.T_b0_b1.isValid()) continue;
    return detail::composePoses(xn, forward ? m.T_b0_b1 : detail::inversePose(m.T_b0_b1));
  }
  return xn;
}

Key Mapper::getSymbolAtTime(Timestamp t) {
  std::optional<std::pair<Timestamp, Variable>> nearest;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    trajectory_->observe(t);
    if (auto key = trajectory_->find(t)) return *key;
    if (const auto* n = trajectory_->nearest(t)) {
      const Variable* est =
          latest_snapshot_ ? latest_snapshot_->estimates.find(n->second.key) : nullptr;
      nearest.emplace(n->first, est ? *est : n->second.initial);
    }
  }
  // Pose sources are plugin code: query them without the lock so they may
  // call back into the mapper. Another thread may create t meanwhile; the
  // second lookup below keeps one pose per stamp.
  Variable initial = initialValue(t, nearest);
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto key = trajectory_->find(t)) return *key;
  ++stats_.poses;
  return trajectory_->create(t, std::move(initial));
}

std::optional<Key> Mapper::findSymbolAtTime(Timestamp t) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return trajectory_->find(t);
}

std::optional<Timestamp> Mapper::timeOf(Key key) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return trajectory_->timeOf(key);
}

Status Mapper::attachSensorData(Key pose, const std::string& sensor,
                                std::shared_ptr<const RawData> data) {
  if (!data) return Status::Error("attachSensorData: null data for sensor '" + sensor + "'");
  std::lock_guard<std::mutex> lock(mutex_);
  const std::optional<Timestamp> t = trajectory_->timeOf(pose);
  if (!t) {
    return Status::Error("attachSensorData: " + pose.toString() +
                         " is not a pose made by getSymbolAtTime");
  }
  attached_.push_back({pose, *t, sensor, std::move(data)});
  return Status::Ok();
}

void Mapper::notifyTime(Timestamp t) {
  std::lock_guard<std::mutex> lock(mutex_);
  trajectory_->observe(t);
}

// ---- factors and variables -------------------------------------------------

Status Mapper::checkFactorKeysLocked(const Factor& factor) const {
  const VariableType pose = detail::poseType(options_.dimension);
  for (std::size_t k = 0; k < factor.keys().size(); ++k) {
    const Key key = factor.keys()[k];
    const VariableType& type = factor.variableTypes()[k];
    VariableType have;
    if (trajectory_->isPose(key)) {
      have = pose;
    } else if (auto it = variable_types_.find(key); it != variable_types_.end()) {
      have = it->second;
    } else if (bounded_ && key.chr() == 'x' && key.index() < trajectory_->created()) {
      return Status::Error(factor.typeName() + " factor: pose " + key.toString() +
                           " has retired: it is older than the fixed lag and was marginalised "
                           "(mapper.history: bounded)");
    } else {
      return Status::Error(factor.typeName() + " factor: key " + key.toString() +
                           " is unknown (create poses with getSymbolAtTime, other variables "
                           "with addVariable" +
                           (bounded_ ? "; or it retired with the past older than the fixed lag)"
                                     : ")"));
    }
    if (have != type) {
      return Status::Error(factor.typeName() + " factor: key " + key.toString() + " is a " +
                           have.name() + ", the factor expects a " + type.name());
    }
  }
  return Status::Ok();
}

Status Mapper::addFactor(FactorPtr factor, FactorMetadata metadata) {
  if (!factor) return Status::Error("addFactor: null factor from '" + metadata.plugin + "'");
  std::lock_guard<std::mutex> lock(mutex_);
  // Checked under the lock: finish() sets the flag before it drains the
  // queue under the same lock, so a factor is either drained or refused,
  // never silently left behind.
  if (finished_.load()) return Status::Error("addFactor: the mapper has finished");
  if (Status s = checkFactorKeysLocked(*factor); !s) {
    return Status::Error("addFactor from '" + metadata.plugin + "': " + s.message());
  }
  for (ElementId id : metadata.source_elements) elements_with_factors_.insert(id);
  if (metadata.loop_closure) ++stats_.loop_closures;
  ++stats_.factors_added;
  pending_factors_.push_back({std::move(factor), std::move(metadata)});
  return Status::Ok();
}

Status Mapper::addVariable(Key key, const Variable& initial, std::optional<Timestamp> time,
                           bool constant) {
  if (key.chr() == 'x') {
    return Status::Error("addVariable: " + key.toString() +
                         " uses the pose symbol 'x'; poses come from getSymbolAtTime");
  }
  if (!initial.isValid())
    return Status::Error("addVariable: invalid initial value for " + key.toString());
  std::lock_guard<std::mutex> lock(mutex_);
  if (!variable_types_.emplace(key, initial.type()).second) {
    return Status::Error("addVariable: " + key.toString() + " is already declared");
  }
  pending_variables_.emplace(key, PendingVariable{initial, time, constant});
  return Status::Ok();
}

Result<Key> Mapper::allocateKey(char symbol) {
  if (symbol == 'x') return Status::Error("allocateKey: 'x' is reserved for poses");
  std::lock_guard<std::mutex> lock(mutex_);
  std::uint64_t& next = next_index_[symbol];
  // Skip indices a plugin declared by hand, so allocated keys never collide.
  while (variable_types_.count(Key(symbol, next)) > 0) ++next;
  return Key(symbol, next++);
}

// ---- reading ---------------------------------------------------------------

std::optional<Variable> Mapper::estimate(Key key) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (latest_snapshot_) {
    if (auto v = latest_snapshot_->estimateOf(key)) return v;
  }
  if (const auto* rec = trajectory_->recordOf(key)) return rec->initial;
  if (auto it = pending_variables_.find(key); it != pending_variables_.end())
    return it->second.initial;
  return std::nullopt;
}

std::shared_ptr<const MapSnapshot> Mapper::latestSnapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_snapshot_;
}

MapperStatistics Mapper::statistics() const {
  std::lock_guard<std::mutex> lock(mutex_);
  MapperStatistics s = stats_;
  s.factors_pending = pending_factors_.size();
  return s;
}

bool Mapper::hasFactorsFor(ElementId id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return elements_with_factors_.count(id) > 0;
}

}  // namespace omnimapper::core
