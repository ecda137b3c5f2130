// ImuPreintegrationPlugin ("imu_preintegration"): IMU samples as preintegrated
// inertial factors (Forster et al., T-RO 2017; core/graph/imu_factor.h) between
// the consecutive poses of the trajectory, with a velocity V(n) and an IMU
// bias B(n) for every pose X(n) -- the vertex cluster of that time. See
// docs/plugins/imu_preintegration.md and docs/imu.md.
//
// Role: a continuous pose source (core::PosePlugin) that answers
// link(t0, X(a), t1, X(b)) with its own factors instead of one between
// factor:
//   ImuFactor(X(a), V(a), B(a), X(b), V(b))   the samples of [t0, t1]
//   BiasRandomWalkFactor(B(a), B(b))          the bias random walk over t1 - t0
// and, on the first link of a chain, priors on B(a) and V(a) (and X(a) when
// configured). V(n), B(n) use the index of X(n), so the cluster of a pose is
// created once, by the first link that touches it. Poses come from any
// plugin (GPS fixes, lidar keyframes, pose_period); splicing a pose into an
// interval re-integrates both halves, so no sample is counted twice.
//
// Integration over [t0, t1]: each sample is held until the next one
// (zero-order hold, as core::PreintegratedImu assumes); the sample that
// straddles t0 or t1 contributes only its part inside the interval.
// Answers: NotYetAvailable while the samples do not reach t1; Never when t0
// is before the first sample kept, or the interval holds a gap longer than
// max_gap (the preintegration breaks there: the Mapper's null motion joins
// the interval and the next link starts a new chain, with a bias prior at
// the last bias estimate).
//
// Frames: poses T_world_base; the IMU at T_base_imu = the sensor's extrinsic
// (sensors section; identity without one); gravity in the world frame.
// Samples (core::ImuSample) in the IMU frame: rad/s and m/s^2.
//
// Initial state (first link): `static` aligns gravity with the mean
// accelerometer over static_window seconds from the first pose (roll and
// pitch; yaw and position from the Mapper's estimate), takes the mean gyro
// as the gyro bias and zero velocity; `ground_truth` takes pose, velocity and
// biases from an ASL/EuRoC state CSV (the nearest row within
// ground_truth_tolerance). The plugin sets that pose as the first pose's
// value (RelativeMotion::T_world_b0), so use mapper.anchor mode none (GNSS)
// or constant: a prior anchor pins the Mapper's initial_pose instead.
//
// Bad input (process()): a sample without gyro or accelerometer, a
// non-finite value, a stamp not after the previous sample or a value at or
// beyond the saturation limits is an error naming the element (file:line)
// under error_policy fail, or dropped and counted under skip.
//
// Threads: process() on the run loop; link()/relativePose() on the commit
// thread, concurrently (one mutex guards the samples and the cached states;
// it is never held while the plugin calls the Mapper).
#pragma once

#include <Eigen/Core>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/graph/imu_preintegration.h"
#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/mapper/mapper_context.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/core/plugin/pose_plugin.h"

namespace omnimapper::plugins {

struct ImuPreintegrationPluginOptions {
  enum class Init { kStatic, kGroundTruth };
  enum class Policy { kFail, kSkip };

  std::vector<std::string> sensors;  ///< exactly one IMU sensor id
  /// Noise densities (defaults: EuRoC's ADIS16448 datasheet, imu0/sensor.yaml)
  /// and gravity; T_body_imu is taken from the sensor's extrinsic at start().
  core::ImuPreintegrationOptions imu;
  /// Multiplies both white-noise densities (gyro_noise_density,
  /// accel_noise_density); >= 1 models what the datasheet leaves out
  /// (vibration, timing, ground-truth error). Range [0.01, 1000].
  double noise_inflation = 1.0;
  /// An interval holding a gap between samples longer than this (s) is not
  /// preintegrated. Range (0, 1e3].
  double max_gap_s = 1.0;
  Policy error_policy = Policy::kFail;
  /// Per-axis limits |w| (rad/s) and |a| (m/s^2); a sample at or beyond one
  /// is bad input. 0: no check. Range [0, 1e6].
  double gyro_saturation = 0.0;
  double accel_saturation = 0.0;

  Init init = Init::kStatic;
  double static_window_s = 1.0;            ///< s of samples from the first pose (static). (0, 60]
  std::filesystem::path ground_truth;      ///< ASL state CSV (ground_truth)
  double ground_truth_tolerance_s = 0.05;  ///< s, nearest row allowed. (0, 10]
  /// Prior sigmas of the first cluster: bias (rad/s, m/s^2), velocity (m/s),
  /// first pose (m, rad; 0: no pose prior). Ranges (0, 1e6] / [0, 1e6].
  double initial_gyro_bias_sigma = 0.01;
  double initial_accel_bias_sigma = 0.1;
  double initial_velocity_sigma = 0.1;
  double initial_position_sigma = 0.0;
  double initial_rotation_sigma = 0.0;

  /// Ask the Mapper for a pose every this many seconds of samples; 0: never
  /// (the other plugins' poses only). Range [0, 1e6].
  double pose_period_s = 0.0;
  /// Samples older than this (s) behind the newest are dropped; intervals
  /// must be committed (and spliced) within it. Range [1, 1e6].
  double buffer_s = 120.0;

  /// The densities the factors use (imu with noise_inflation applied).
  core::ImuPreintegrationOptions effectiveImu() const;
  /// Ranges as in schema(), one sensor, valid densities, a ground-truth file
  /// for init ground_truth.
  core::Status validate() const;
};

/// Counters for the run summary and tests.
struct ImuPreintegrationStats {
  std::size_t samples = 0;  ///< kept
  std::size_t skipped = 0;  ///< bad samples dropped (skip policy)
  std::size_t links = 0;    ///< link() answers with factors
  std::size_t gaps = 0;     ///< link() answers Never for a gap > max_gap
  std::size_t chains = 0;   ///< chain starts (priors added)
  double max_gap_s = 0.0;   ///< largest time between kept samples
  /// Cluster predictions and chain priors held now. Bounded: entries older
  /// than the sample buffer (`buffer`) are dropped, as no link can start
  /// there any more, so a long run keeps memory flat (issue 12).
  std::size_t cached_states = 0;
};

class ImuPreintegrationPlugin : public core::PosePlugin {
 public:
  using Options = ImuPreintegrationPluginOptions;

  /// Reads the ground-truth file for init ground_truth (errors name file and line).
  static core::Result<std::unique_ptr<ImuPreintegrationPlugin>> create(std::string name,
                                                                       const Options& options);
  static core::Result<Options> optionsFrom(const core::ParameterMap& params);
  /// The parameters (docs/plugins/imu_preintegration.md holds schema().table()).
  static const core::ParamSchema<Options>& schema();

  std::string name() const override { return name_; }
  std::vector<std::string> sensors() const override { return options_.sensors; }
  /// Keeps the context; needs a 3D map. T_body_imu: the sensor's extrinsic.
  core::Status start(core::MapperContext& context) override;
  /// One core::ImuSample (see the file comment for bad input).
  core::Status process(const core::Element& element) override;
  /// Adds one sample directly (tests, programs); same checks as process().
  core::Status addSample(core::Timestamp t, const Eigen::Vector3d& gyro,
                         const Eigen::Vector3d& accel, const std::string& where = "sample");

  /// Never: the IMU's motion needs the velocity and bias of t0, which only
  /// link() knows (the Mapper initialises a committed pose from link()).
  core::RelativeMotion relativePose(core::Timestamp t0, core::Timestamp t1) const override;
  core::RelativeMotion link(core::Timestamp t0, core::Key k0, core::Timestamp t1,
                            core::Key k1) const override;

  ImuPreintegrationStats stats() const;

 private:
  struct Sample {
    core::Timestamp t;
    Eigen::Vector3d gyro, accel;
  };
  struct State {  ///< the plugin's latest value of a cluster
    core::NavState nav;
    core::ImuBias bias;
  };

  struct CachedState {  ///< a cluster prediction and its stamp (for pruning)
    core::Timestamp t;
    State state;
  };

  struct ChainPriors {
    State state;         ///< the prior means
    bool first = false;  ///< the run's first chain: velocity (and pose) priors too
  };

  ImuPreintegrationPlugin(std::string name, Options options)
      : name_(std::move(name)), options_(std::move(options)) {}

  using SampleIt = std::deque<Sample>::const_iterator;

  /// The Mapper's current values of a cluster (each absent until a snapshot holds it).
  struct ClusterEstimate {
    std::optional<core::Variable> pose, velocity, bias;
  };

  /// The state a link starts from, and where it came from.
  struct LinkStart {
    State state;
    bool chain_start = false;  ///< no estimate nor prediction at t0: a chain starts here
    bool pose_known = false;   ///< the initial state set the first pose's value
  };

  /// The nearest ground-truth row to t0 within ground_truth_tolerance; nullopt
  /// with *error otherwise.
  std::optional<State> groundTruthStateAt(core::Timestamp t0, std::string* error) const;
  /// Gravity alignment over the static window from t0, keeping the yaw and
  /// position of T_world_b0; nullopt while the window is not covered (error
  /// empty) or without usable samples (*error set). mutex_ held.
  std::optional<State> staticStateLocked(core::Timestamp t0, const core::Pose3& T_world_b0,
                                         std::string* error) const;
  /// The last sample at or before t0 (samples_ must start at or before t0).
  SampleIt firstSampleLocked(core::Timestamp t0) const;
  /// Whether two consecutive samples from `first` up to t1 are more than max_gap apart.
  bool gapBeforeLocked(SampleIt first, core::Timestamp t1) const;
  /// The state at t0: the Mapper's estimate, else the cached prediction, else
  /// a chain start (the configured initial state for the run's first chain,
  /// the last bias after a break). nullopt with *answer (not yet / never)
  /// when the initial state is not available. mutex_ held.
  std::optional<LinkStart> linkStartLocked(core::Timestamp t0, core::Key k0,
                                           const ClusterEstimate& estimate,
                                           core::RelativeMotion* answer) const;
  /// The samples of [t0, t1] from `first`, preintegrated at `bias`; nullopt
  /// (logged) when a sample is rejected. mutex_ held.
  std::optional<core::PreintegratedImu> integrateLocked(SampleIt first, core::Timestamp t0,
                                                        core::Timestamp t1,
                                                        const core::ImuBias& bias) const;
  /// Records a chain start at t0 (its priors, the first pose's value). mutex_ held.
  void rememberChainStartLocked(core::Timestamp t0, core::Key k0, const LinkStart& start,
                                core::RelativeMotion& m) const;

  /// Drops the cache_ and chain_priors_ entries before the oldest kept
  /// sample (mutex_ held): link() answers never there, so they are dead.
  void pruneLocked() const;

  /// The priors of a chain start on (x0, v0, b0), appended to `out`.
  void addPriorsLocked(const ChainPriors& priors, core::Key x0, core::Key v0, core::Key b0,
                       std::vector<core::FactorPtr>& out) const;

  const std::string name_;
  const Options options_;
  core::ImuPreintegrationOptions imu_;  ///< effective, with T_body_imu (start)
  std::vector<std::pair<core::Timestamp, State>> ground_truth_;  ///< sorted
  core::MapperContext* context_ = nullptr;

  mutable std::mutex mutex_;
  std::deque<Sample> samples_;
  std::optional<core::Timestamp> last_stamp_;           ///< newest sample seen (kept)
  std::optional<core::Timestamp> last_pose_;            ///< pose_period
  mutable std::map<core::Key, CachedState> cache_;      ///< predicted clusters, by pose key
  mutable std::optional<core::Timestamp> chain_start_;  ///< of the first chain
  mutable std::map<core::Timestamp, ChainPriors> chain_priors_;  ///< by chain start
  mutable std::optional<State> last_state_;                      ///< of the newest link end
  mutable ImuPreintegrationStats stats_;
};

/// Registers "imu_preintegration" as a pose plugin. Error when already registered.
core::Status registerImuPreintegrationPlugin(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
