// Mapper: the trajectory manager at the heart of OmniMapper (OmniMapper
// paper section III-C). Plugins ask it for the pose variable at a timestamp
// and hand it factors; it keeps the pose chain connected with the continuous
// pose sources, delays commits by a queueing window, splices late poses into
// committed intervals, drives the Backend and publishes snapshots to the
// output plugins.
//
// Poses. One pose variable X(n) per timestamp at which any measurement
// arrives (n counts creations, so keys are unique but not time ordered);
// each is T_world_base at its stamp, a Pose2 or Pose3 (options.dimension).
// getSymbolAtTime(t) creates the pose on first request; its initial value is
// the nearest existing pose composed with a pose source's relative motion
// (the first source that answers), else the nearest pose's value, else
// options.initial_pose*.
//
// Continuous sources. At commit, every pair of consecutive committed poses
// (t_a, t_b) is joined by one between factor per PosePlugin answering
// relativePose(t_a, t_b) with Available; sources answering NotYetAvailable
// hold the interval back (at most max_source_wait_s); if all answer Never,
// the null motion model adds a weak identity factor. The chain is therefore
// always connected.
//
// Queueing window. commit() moves into the backend the poses with stamp <=
// latest_time - commit_delay_s (latest_time: newest stamp seen by
// getSymbolAtTime/notifyTime) and the queued factors whose variables are all
// committed; newer ones wait. finish() commits everything.
//
// Pose splicing. A pose committed at t inside an already committed interval
// t_a < t < t_b removes the continuous-source factors of (t_a, t_b) from the
// backend and adds those of (t_a, t) and (t, t_b) from the same sources, so
// no motion information is counted twice. The result equals inserting the
// pose in order (tested to 1e-9 on chi2 and estimates).
//
// Threads and locking.
//   - Any thread (plugin workers included): getSymbolAtTime, findSymbolAtTime,
//     timeOf, addFactor, addVariable, allocateKey, attachSensorData, notifyTime,
//     estimate, latestSnapshot, statistics, hasFactorsFor. These take one mutex that
//     guards the trajectory, the queue of pending factors and variables, the
//     cached estimates and the counters. It is never held while plugin code
//     runs (pose sources are queried outside it), so a plugin may call any of
//     these from relativePose() or from an output callback.
//   - The commit thread (whoever calls commit()/finish(); calls are
//     serialised by a second mutex): the Backend and the HighLevelGraph are
//     touched only here. Lock order: commit mutex, then state mutex.
//   - Configuration (addPoseSource, addOutput, sensorFrames() setters) before
//     the run starts, from one thread.
//
// History (MapperOptions::history). With full history every pose and factor
// of the run stays in the HighLevelGraph, and each commit copies the
// estimates and the graph into its snapshot: O(run) per commit. With bounded
// history (a fixed-lag backend; `auto` picks it there) a variable the
// backend marginalises retires at that update: a pose leaves the graph, the
// trajectory table and the splicer, keeping only its stamp, key and final
// estimate in MapSnapshot::frozen (chunks shared between snapshots); its
// factors leave the graph and are counted (MapperStatistics::retired_*).
// The snapshot's trajectory, estimates and graph then hold the live window,
// so a commit costs the same at pose 10^3 and at pose 10^6, and memory grows
// by the frozen pose (about 100 bytes) and nothing else -- attached sensor
// data excepted, which the plugins choose to keep. After each retirement the
// pose sources hear PosePlugin::forgetBefore(newest retired stamp), so they
// can drop the samples only the retired past needed.
//   Late data: a pose older than the newest retired stamp cannot be joined
//   to the chain (its neighbours are marginalised). It is dropped at commit
//   with the factors queued for it, counted (late_poses_dropped,
//   late_factors_dropped) and logged. A factor naming a retired pose is
//   refused by addFactor with an error that says so.
//
// Limitation with full history and a fixed-lag backend: a pose older than
// the lag cannot be spliced either; the backend refuses its link factors and
// the refusal is logged.
//
// Plugins see the Mapper only through MapperContext (mapper_context.h).
//
// Errors are Status/Result; nothing throws.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "omnimapper/core/graph/backend.h"
#include "omnimapper/core/graph/factor.h"
#include "omnimapper/core/graph/factor_metadata.h"
#include "omnimapper/core/graph/high_level_graph.h"
#include "omnimapper/core/mapper/frozen_poses.h"
#include "omnimapper/core/mapper/map_snapshot.h"
#include "omnimapper/core/mapper/mapper_context.h"
#include "omnimapper/core/mapper/mapper_options.h"
#include "omnimapper/core/plugin/output_plugin.h"
#include "omnimapper/core/plugin/pose_plugin.h"
#include "omnimapper/core/mapper/sensor_frames.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::core {

namespace detail {
class TrajectoryManager;
class PoseSplicer;
}  // namespace detail

/// What one commit() or finish() did.
struct CommitResult {
  std::size_t poses_committed = 0;
  std::size_t factors_committed = 0;  ///< plugin factors moved into the backend
  std::size_t factors_rejected = 0;   ///< refused by the backend (logged)
  std::size_t links_added = 0;        ///< continuous-source and null-motion factors added
  std::size_t links_removed = 0;      ///< removed by splicing
  std::size_t splices = 0;
  std::size_t pending_poses = 0;  ///< still inside the window (or waiting)
  std::size_t pending_factors = 0;
  bool waiting_for_source = false;  ///< a source answered "not yet available"
  bool optimised = false;           ///< the backend ran
  UpdateStats update;
};

class Mapper final : public MapperContext {
 public:
  /// Fails when the options do not validate, `backend` is null, or history
  /// is bounded and the backend is not fixed_lag.
  static Result<std::unique_ptr<Mapper>> create(const MapperOptions& options,
                                                std::unique_ptr<Backend> backend);
  /// True when `history` resolves to bounded with a backend in `mode`.
  static bool boundedHistory(HistoryMode history, BackendMode mode);
  ~Mapper();
  Mapper(const Mapper&) = delete;
  Mapper& operator=(const Mapper&) = delete;

  // ---- configuration (before the run) -------------------------------------
  /// A continuous pose source; asked in the order added. Shared with the run
  /// loop, which feeds its process().
  void addPoseSource(std::shared_ptr<PosePlugin> source);
  /// Called after each optimisation and at finish, in the order added.
  void addOutput(std::shared_ptr<OutputPlugin> output);
  /// Sensor-to-base transforms; configure before the run, then read-only.
  SensorFrames& sensorFrames() { return frames_; }
  const SensorFrames& sensorFrames() const override { return frames_; }
  const MapperOptions& options() const override { return options_; }

  // ---- any thread ----------------------------------------------------------
  /// The pose key at t, created on first request (see the file comment).
  /// After finish() poses can still be looked up; new ones are never committed.
  Key getSymbolAtTime(Timestamp t) override;
  /// The pose key at t (within the tolerance) without creating one.
  std::optional<Key> findSymbolAtTime(Timestamp t) const override;
  /// The stamp of pose `key`; nullopt for non-pose or unknown keys.
  std::optional<Timestamp> timeOf(Key key) const;

  /// Queues a factor. Error when the factor is null, one of its keys was not
  /// created by getSymbolAtTime/addVariable, a key's type differs from the
  /// variable's, or the mapper has finished.
  Status addFactor(FactorPtr factor, FactorMetadata metadata) override;
  /// Declares a non-pose variable (landmark, velocity, bias) with its initial
  /// value; it enters the backend with the first committed factor that uses
  /// it. `time` puts it in the vertex cluster of that time instance.
  /// Error for a pose-symbol key ('x'), a key already declared or an invalid value.
  Status addVariable(Key key, const Variable& initial, std::optional<Timestamp> time = std::nullopt,
                     bool constant = false) override;
  /// A fresh key of symbol `symbol` (0, 1, 2, ... per symbol, skipping keys
  /// already declared). Error for 'x' (poses are created by getSymbolAtTime).
  Result<Key> allocateKey(char symbol) override;
  /// Keeps `data` (a scan, a cloud... in the frame of `sensor`) with pose
  /// `pose` for output plugins, which find it in MapSnapshot::attached from
  /// the next snapshot on (maps rebuilt from the optimised poses: occupancy
  /// grids, point-cloud maps). The mapper holds the shared_ptr until it is
  /// destroyed, so attach keyframes, not every measurement. Error for a key
  /// that is not a pose made by getSymbolAtTime, or null data.
  Status attachSensorData(Key pose, const std::string& sensor,
                          std::shared_ptr<const RawData> data) override;
  /// Tells the mapper dataset time has reached t (advances the window even
  /// when no measurement creates a pose).
  void notifyTime(Timestamp t);

  /// Latest estimate of a variable (the backend's after the last commit,
  /// else its initial value); nullopt for unknown keys.
  std::optional<Variable> estimate(Key key) const override;
  /// The snapshot of the last optimisation (null before the first).
  std::shared_ptr<const MapSnapshot> latestSnapshot() const;
  MapperStatistics statistics() const;
  /// True when a factor citing element `id` in its metadata was added, i.e.
  /// the element's raw data may be released.
  bool hasFactorsFor(ElementId id) const;
  bool finished() const { return finished_.load(); }

  // ---- commit thread -------------------------------------------------------
  /// Commits what has left the queueing window, optimises, notifies outputs.
  /// Error after finish().
  Result<CommitResult> commit();
  /// Commits everything (sources still "not yet available" count as
  /// "never"), runs the final optimisation, calls every output's onFinish.
  /// Error when called twice.
  Result<CommitResult> finish();

  /// The backend, for inspection on the commit thread (between commits).
  const Backend& backend() const { return *backend_; }
  /// The high-level graph, same rule.
  const HighLevelGraph& graph() const { return graph_; }

 private:
  struct PendingFactor {
    FactorPtr factor;
    FactorMetadata metadata;
  };
  struct PendingVariable {
    Variable initial;
    std::optional<Timestamp> time;
    bool constant = false;
  };
  struct Candidate {
    Timestamp t;
    Key key;
    Variable initial;
  };

  Mapper(const MapperOptions& options, std::unique_ptr<Backend> backend);

  Variable initialValue(Timestamp t,
                        const std::optional<std::pair<Timestamp, Variable>>& nearest) const;
  Result<CommitResult> runCommit(bool final);
  Status commitPose(const Candidate& c, bool give_up_waiting, CommitResult& result, bool& waiting);
  Status anchor(Key key, const Variable& value);
  void commitFactors(std::vector<PendingFactor> factors,
                     std::vector<std::pair<Key, PendingVariable>> variables, CommitResult& result);
  void optimiseAndPublish(bool final, CommitResult& result);
  std::shared_ptr<const MapSnapshot> makeSnapshot(bool final, const UpdateStats& update);
  /// Bounded history: retires what `update` marginalised (see the file comment).
  void retire(const UpdateStats& update);
  /// Bounded history: PosePlugin::forgetBefore(retired past) on every source.
  void forgetRetiredInSources();
  /// Bounded history: drops the candidates older than the retired past, with
  /// their queued factors. Under the state mutex.
  void dropLateLocked(std::vector<Candidate>& candidates);
  Status checkFactorKeysLocked(const Factor& factor) const;

  const MapperOptions options_;
  std::unique_ptr<Backend> backend_;
  const bool bounded_;  ///< history resolved to bounded
  SensorFrames frames_;
  std::vector<std::shared_ptr<PosePlugin>> sources_;
  std::vector<std::shared_ptr<OutputPlugin>> outputs_;

  // Commit thread only (serialised by commit_mutex_).
  std::mutex commit_mutex_;
  HighLevelGraph graph_;
  std::unique_ptr<detail::PoseSplicer> splicer_;
  bool anchored_ = false;
  std::uint64_t sequence_ = 0;
  FrozenPosesBuilder frozen_;

  // Guarded by mutex_.
  mutable std::mutex mutex_;
  std::unique_ptr<detail::TrajectoryManager> trajectory_;
  std::vector<PendingFactor> pending_factors_;
  std::unordered_map<Key, PendingVariable> pending_variables_;
  std::unordered_map<Key, VariableType> variable_types_;  ///< every non-pose variable declared
  std::unordered_map<char, std::uint64_t> next_index_;
  std::unordered_set<ElementId> elements_with_factors_;
  std::vector<AttachedData> attached_;
  /// The attached_ copy of the last snapshot (reused while nothing was attached).
  std::shared_ptr<const std::vector<AttachedData>> attached_published_;
  /// The last optimisation's snapshot; its estimates are the cached ones.
  std::shared_ptr<const MapSnapshot> latest_snapshot_;
  /// Bounded history: the newest retired stamp (nothing at or before it can
  /// be committed any more).
  std::optional<Timestamp> retired_until_;
  MapperStatistics stats_;

  std::atomic<bool> finished_{false};
};

}  // namespace omnimapper::core
