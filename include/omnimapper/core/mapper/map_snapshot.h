// MapSnapshot: a read-only picture of the map after one optimisation, handed
// to output plugins (and available from Mapper::latestSnapshot()).
//
// A snapshot is immutable and self-contained (values copied, the graph shared
// as a const copy), so output plugins may keep it, read it from any thread and
// take as long as they like without blocking the mapper.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "omnimapper/core/graph/backend.h"
#include "omnimapper/core/data/element.h"
#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/core/graph/high_level_graph.h"
#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/mapper/frozen_poses.h"
#include "omnimapper/core/mapper/sensor_frames.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/graph/values.h"

namespace omnimapper::core {

/// Counters of a run so far (for progress lines and the final summary).
struct MapperStatistics {
  std::size_t commits = 0;
  std::size_t poses = 0;                   ///< pose variables created
  std::size_t committed_poses = 0;         ///< of which in the backend
  std::size_t factors_added = 0;           ///< accepted by addFactor (plugins)
  std::size_t factors_committed = 0;       ///< plugin factors moved into the backend
  std::size_t factors_pending = 0;         ///< plugin factors still queued
  std::size_t factors_rejected = 0;        ///< refused by the backend at commit (logged)
  std::size_t continuous_factors = 0;      ///< from pose plugins, currently in the graph
  std::size_t null_motion_factors = 0;     ///< null-motion links, currently in the graph
  std::size_t splices = 0;                 ///< poses spliced into committed intervals
  std::size_t source_timeouts = 0;         ///< "not yet available" answers given up on
  std::size_t invalid_source_answers = 0;  ///< wrong pose type or bad covariance
  std::size_t loop_closures = 0;
  /// Bounded history (MapperOptions::history): poses retired from the graph
  /// (MapSnapshot::frozen), and the factors and loop closures retired with
  /// them. The snapshot's graph holds the rest; graph + retired = the run.
  std::size_t retired_poses = 0;
  std::size_t retired_factors = 0;
  std::size_t retired_loop_closures = 0;
  std::map<std::string, std::size_t> retired_factors_by_plugin;
  /// Poses and factors refused because they fell before the retired past
  /// (older than the fixed lag; they cannot be joined to the chain any more).
  std::size_t late_poses_dropped = 0;
  std::size_t late_factors_dropped = 0;
  std::size_t output_errors = 0;     ///< OutputPlugin calls that returned an error
  double optimisation_time_s = 0.0;  ///< sum of UpdateStats::wall_time_s
};

/// Sensor data a plugin kept with a pose (Mapper::attachSensorData) so that
/// output plugins can build maps from the optimised poses: the scan or cloud
/// is in its sensor's frame, observed at the pose's stamp.
struct AttachedData {
  Key pose;
  Timestamp stamp;
  std::string sensor;
  std::shared_ptr<const RawData> data;
};

struct MapSnapshot {
  std::uint64_t sequence = 0;  ///< 1 for the first commit, then increasing
  bool final = false;          ///< made by Mapper::finish()
  int dimension = 3;           ///< 2: poses are Pose2, 3: Pose3
  Timestamp latest_time;       ///< newest dataset time the mapper has seen
  /// Committed poses in time order (T_world_base at each stamp). With bounded
  /// history only the live ones (not yet retired); the rest are in `frozen`.
  std::map<Timestamp, Key> trajectory;
  /// Estimates of every variable in the backend (bounded history: of the
  /// live ones; frozen poses carry their own).
  Values estimates;
  /// Bounded history: the retired poses with their final estimates, older
  /// than every live pose except for the odd late splice. Never null; empty
  /// with full history. Shared between snapshots (see frozen_poses.h).
  std::shared_ptr<const FrozenPoses> frozen = std::make_shared<const FrozenPoses>();
  /// Marginal covariances of the trajectory poses (tangent space), filled
  /// only when an output plugin asks (OutputPlugin::wantsCovariances).
  std::map<Key, Eigen::MatrixXd> covariances;
  std::shared_ptr<const HighLevelGraph> graph;
  /// Every AttachedData so far, in attach order (never null).
  std::shared_ptr<const std::vector<AttachedData>> attached =
      std::make_shared<const std::vector<AttachedData>>();
  /// The Mapper's sensor extrinsics (T_base_sensor per sensor id, copied
  /// from Mapper::sensorFrames() when the snapshot is made), so that output
  /// plugins can place `attached` data in the world without a Mapper
  /// reference: T_world_sensor = estimate(pose) * T_base_sensor(stamp).
  /// Never null; empty when no extrinsic is configured (sensor = base).
  std::shared_ptr<const SensorFrames> sensor_frames = std::make_shared<const SensorFrames>();
  UpdateStats update;  ///< the optimisation that produced this snapshot
  double chi2 = 0.0;   ///< backend chi2 after it
  MapperStatistics stats;

  /// Estimate of the pose at exactly `t`, live or frozen (nullopt when there
  /// is none).
  std::optional<Variable> poseAt(Timestamp t) const;
  /// Estimate of any variable: the live estimate, else the frozen pose's;
  /// nullopt when neither has it.
  std::optional<Variable> estimateOf(Key key) const;
  /// Committed poses of the whole run: live + frozen.
  std::size_t numPoses() const { return trajectory.size() + frozen->size(); }
};

/// The snapshot's committed poses, frozen and live, as T_world_base in time
/// order (Pose2 estimates lifted to SE(3): z = 0, yaw rotation); poses
/// without an estimate (marginalised, not retained, full history) are left out. What the trajectory output
/// writes and what a run reports.
Trajectory trajectoryOf(const MapSnapshot& snapshot);

/// A pose variable as T_world_base in SE(3): a Pose3 as is, a Pose2 lifted
/// (z = 0, yaw rotation), the way trajectoryOf and the map outputs place data.
Pose3 poseAsPose3(const Variable& pose);

}  // namespace omnimapper::core
