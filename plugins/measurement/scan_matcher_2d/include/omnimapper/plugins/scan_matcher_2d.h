// ScanMatcher2dPlugin ("scan_matcher_2d"): 2D laser SLAM front end and loop
// closure. See docs/plugins/scan_matcher_2d.md.
//
// Tracking (run-loop thread, in process()): every scan is matched against a
// local submap -- the points of the last `submap_keyframes` keyframes,
// expressed in the last keyframe's laser frame with the front end's own
// chain of matched poses. The guess is the odometry stored with the scan
// (LaserScan::odometry_pose, e.g. CARMEN's) or else the previous scan's
// motion. After scans without odometry the next reading's step counts from
// the scan of the last reading. Point-to-line ICP from the guess; when its inlier fraction is low
// (poor odometry), a correlative search around the guess
// (scan2d::correlativeSearch) finds a better start and ICP refines it; a
// degenerate match (a corridor) skips the search, and a refined match must
// not be degenerate to replace the first. When
// the matched motion since the last keyframe exceeds keyframe_distance or
// keyframe_angle, the scan becomes a keyframe: the plugin asks the Mapper for
// the pose at its stamp, adds a BetweenPose2Factor from the previous
// keyframe with the ICP covariance (floored, scaled), and attaches the scan
// to the pose (Mapper::attachSensorData, for the occupancy grid). The matched
// poses of the scans in between are attached to the previous keyframe as a
// core::PoseTrack2 (base frame), so the trajectory output can write a pose at
// every scan (every_measurement); flush() attaches the last, open track.
//
// Loop closure (its own worker thread, so process() returns quickly): for
// each new keyframe, older keyframes whose optimised position (Mapper
// estimates) lies within loop_search_radius and which are at least
// loop_min_path_gap metres of travel and loop_min_time_gap seconds back are
// candidates, closest first. The keyframe's scan is matched against a submap
// around the candidate (keyframes less than loop_min_path_gap of travel back
// are left out of it): a correlative search over the local loop window, the
// full loop window for the closest candidate only, then ICP;
// and accepted only when the correlative score, the ICP inlier fraction and
// the covariance all pass their thresholds; accepted loops become
// BetweenPose2Factors with a robust kernel (Cauchy by default), so one false
// match cannot wreck the map.
//
// Frames: scans are in their sensor's frame; factors are for the base frame
// via the Mapper's SensorFrames (identity for a sensor without an entry).
// The Mapper must be 2D.
//
// Thread-safety: process/flush/stop on the run-loop thread; the worker only
// calls the Mapper's thread-safe methods and reads keyframes under a mutex.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "omnimapper/core/plugin/measurement_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/core/data/pose_track.h"
#include "omnimapper/core/graph/robust_kernel.h"
#include "omnimapper/plugins/scan_matching_2d.h"

namespace omnimapper::plugins {

struct ScanMatcher2dOptions {
  std::vector<std::string> sensors;  ///< laser sensor ids (at least one)
  double min_range = 0.1;            ///< m; shorter returns are dropped
  double max_range = 30.0;           ///< m; longer returns are dropped
  double voxel = 0.05;               ///< m, downsampling of each scan (0: none)
  double normal_radius = 0.25;       ///< m, neighbourhood of the reference normals
  double keyframe_distance = 0.3;    ///< m travelled since the last keyframe
  double keyframe_angle = 10.0 * M_PI / 180.0;  ///< rad turned since the last keyframe
  int submap_keyframes = 10;         ///< keyframes in the tracking submap (1: scan-to-scan)
  /// Correlative search while tracking: when ICP from the guess keeps fewer
  /// than correlative_inlier_fraction of the points as inliers, or always.
  bool correlative = true;
  bool correlative_always = false;
  double correlative_inlier_fraction = 0.8;
  /// Cell budget of each correlative search grid (tracking and loop): a
  /// submap spanning more is cut to this many cells around its keyframe
  /// (ScanMatcher2dStats::grids_clipped), so memory stays bounded.
  int max_grid_cells = static_cast<int>(scan2d::CorrelativeGrid::kDefaultMaxCells);
  /// An odometry step between two scans longer than this (m), or not finite,
  /// is implausible: the guess falls back to the previous scan's motion and
  /// the scan counts in odometry_jumps. 0: no check.
  double max_odometry_step = 10.0;
  scan2d::CorrelativeOptions tracking_search{0.3, 10.0 * M_PI / 180.0, 0.03, 0.05, 8, 0.0};
  scan2d::IcpOptions icp;
  double covariance_scale = 1.0;     ///< multiplies the ICP covariance
  /// Added in quadrature to each relative-pose sigma (m, rad): sigma^2 += min^2.
  double min_sigma_xy = 0.01;
  double min_sigma_theta = 0.2 * M_PI / 180.0;

  bool loop_closure = true;
  bool loop_thread = true;           ///< false: loop search inline (deterministic, slower)
  /// Keyframes waiting for the loop worker before process() blocks (back-pressure).
  int loop_max_queue = 2;
  double loop_search_radius = 5.0;   ///< m between optimised keyframe positions
  double loop_min_path_gap = 10.0;   ///< m of travel between the two keyframes
  double loop_min_time_gap = 0.0;    ///< s between them
  int loop_max_candidates = 2;       ///< tried per keyframe, closest first
  int loop_submap_keyframes = 5;     ///< candidate +- this many keyframes
  scan2d::CorrelativeOptions loop_search{1.5, 20.0 * M_PI / 180.0, 0.05, 0.05, 8, 0.0};
  /// Each candidate is first searched in this smaller window (m, rad); only
  /// the closest candidate falls back to the full loop_search window.
  double loop_local_linear_window = 0.5;
  double loop_local_angular_window = 10.0 * M_PI / 180.0;
  /// Wide search (0: off): when a keyframe found no loop, every
  /// loop_wide_every-th such keyframe also searches the closest keyframe
  /// within loop_wide_radius over +- loop_wide_linear_window at the coarser
  /// loop_wide_resolution (with a submap of +- loop_wide_submap_keyframes),
  /// accepted from loop_min_score_wide. It closes a loop whose drift outgrew
  /// the fixed window: a place first revisited after a long detour (raw ACES:
  /// 6-8 m after 800 s), whose later loops would otherwise build a second
  /// copy of the corridors.
  double loop_wide_linear_window = 0.0;  ///< m
  double loop_wide_radius = 12.0;        ///< m
  double loop_wide_resolution = 0.1;     ///< m
  int loop_wide_every = 4;
  int loop_wide_submap_keyframes = 15;
  double loop_min_score_wide = 0.6;
  /// A wide-search loop is added only once a second one, found within
  /// 3 x loop_wide_every keyframes, agrees with it through the front end's
  /// chain to within these (m, rad): look-alike corridors rarely give two
  /// consistent false matches.
  double loop_wide_consistency_xy = 0.3;
  double loop_wide_consistency_theta = 3.0 * M_PI / 180.0;
  /// Robust kernel of the (confirmed) wide loops. None by default: such a loop
  /// corrects metres, many sigma, which a Cauchy kernel would all but ignore.
  core::RobustKernel loop_wide_kernel;
  double loop_min_score = 0.5;           ///< correlative score of the match (0..1)
  double loop_min_inlier_fraction = 0.6; ///< ICP fitness
  double loop_max_sigma_xy = 0.1;        ///< m, largest accepted translation sigma
  /// Added in quadrature to each loop factor's sigma, on top of min_sigma_xy /
  /// min_sigma_theta (m, rad; 0: none). The ICP covariance of a loop (a few
  /// mm) says how well the scan fits the submap, not how well the submap's
  /// chain agrees with the rest of the map: two loops that disagree by a few
  /// decimetres then squeeze the chain between them, where it is weakest
  /// (a corridor, held by odometry alone).
  double loop_min_sigma_xy = 0.0;
  double loop_min_sigma_theta = 0.0;
  core::RobustKernel loop_kernel =       ///< robust kernel of the loop factors
      core::RobustKernel::create(core::RobustKernel::Type::kCauchy, 1.0).value();

  /// The ranges of ScanMatcher2dPlugin::schema() plus the rules between keys.
  core::Status validate() const;
};

struct ScanMatcher2dStats {
  std::size_t scans = 0;
  std::size_t keyframes = 0;
  std::size_t match_failures = 0;  ///< scans tracked on the guess alone
  std::size_t degenerate = 0;      ///< keyframe matches with an unconstrained direction
  std::size_t odometry_jumps = 0;  ///< odometry steps above max_odometry_step, ignored
  /// Scans without odometry after one with it (guessed from the previous motion).
  std::size_t scans_without_odometry = 0;
  /// Matched keyframes with no laser factor: every keyframe of the submap was
  /// placed on a guess (failed matches), so the match had no matched reference.
  std::size_t keyframes_unlinked = 0;
  /// Scans before the first keyframe with too few usable returns to start
  /// the map (all of them, for a log whose readings are all at max range).
  std::size_t scans_without_returns = 0;
  std::size_t grids_clipped = 0;  ///< search grids cut to max_grid_cells
  std::size_t loop_candidates = 0;
  std::size_t loops_accepted = 0;
  std::size_t loops_rejected = 0;
  std::size_t wide_searches = 0;   ///< of them wide (loop_wide_linear_window)
  std::size_t loops_wide = 0;      ///< loops accepted by a wide search (confirmed pairs)
  std::size_t loops_wide_unconfirmed = 0;  ///< wide matches no second match agreed with
  double tracking_time_s = 0.0;
  double loop_time_s = 0.0;
};

class ScanMatcher2dPlugin : public core::MeasurementPlugin {
 public:
  static core::Result<std::unique_ptr<ScanMatcher2dPlugin>> create(
      std::string name, const ScanMatcher2dOptions& options);
  /// Options from plugin parameters (keys in docs/plugins/scan_matcher_2d.md).
  static core::Result<ScanMatcher2dOptions> optionsFrom(const core::ParameterMap& params);
  /// The parameters (docs/plugins/scan_matcher_2d.md holds schema().table()).
  static const core::ParamSchema<ScanMatcher2dOptions>& schema();
  ~ScanMatcher2dPlugin() override;

  std::string name() const override { return name_; }
  std::vector<std::string> sensors() const override { return options_.sensors; }
  /// Error unless the Mapper is 2D. Starts the loop-closure worker.
  core::Status start(core::MapperContext& context) override;
  /// One scan (core::LaserScan). Error for another payload type.
  core::Status process(const core::Element& element) override;
  /// Waits until the loop-closure worker has handled every keyframe.
  void flush() override;
  void stop() override;

  ScanMatcher2dStats stats() const;

 private:
  struct Keyframe {
    core::Key key;
    core::Timestamp stamp;
    std::string sensor;
    core::ElementId element = 0;
    core::Pose2 local;          ///< the front end's T_odom_laser chain
    bool matched = false;       ///< `local` from a match (or the first keyframe), not a guess
    double path = 0.0;          ///< metres travelled by the front end up to here
    scan2d::Points points;      ///< downsampled, laser frame
    core::Pose2 T_base_laser;
  };

  ScanMatcher2dPlugin(std::string name, const ScanMatcher2dOptions& options)
      : name_(std::move(name)), options_(options) {}
  core::Status addKeyframe(const core::Element& e, const core::LaserScan& scan,
                           scan2d::Points points, const core::Pose2& T_kf_scan,
                           const scan2d::MatchResult& match);
  using KeyframeList = std::vector<std::shared_ptr<const Keyframe>>;
  /// The laser factor of new keyframe `kf` (matched as T_kf_scan from `prev`):
  /// from `prev`, or through the chain from `base`, the last matched keyframe
  /// of the submap; none (keyframes_unlinked) when there is no such keyframe.
  core::Status addTrackingFactor(const std::shared_ptr<const Keyframe>& prev,
                                 const std::shared_ptr<const Keyframe>& base, const Keyframe& kf,
                                 core::ElementId element, const core::Pose2& T_kf_scan,
                                 const scan2d::MatchResult& match);

  /// Tracking guess of scan `e` in the last keyframe's frame (`kf_local` its
  /// chain pose): the odometry step from the anchor, else the previous scan's
  /// motion. *anchor: the scan's reading becomes the next anchor.
  core::Pose2 trackingGuess(const core::Element& e, const std::optional<core::Pose2>& odometry,
                            const core::Pose2& kf_local, bool* anchor);
  /// Tracking: ICP of `points` onto the submap from `guess`, with the
  /// correlative search when that match looks poor (or always).
  scan2d::MatchResult matchToSubmap(const scan2d::Points& points, const core::Pose2& guess);
  void rebuildSubmap();
  /// Attaches track_ to the last keyframe (closed by `next` when given), clears it.
  core::Status attachTrack(std::optional<core::PoseTrack2::Next> next);
  void loopWorker();
  void searchLoops(std::size_t index);
  /// The optimised T_world_laser of a keyframe (Mapper estimate), if any.
  std::optional<core::Pose2> worldPoseOf(const Keyframe& kf) const;
  /// Indices of the loop candidates of keyframe `index`, closest first.
  std::vector<std::size_t> loopCandidates(const KeyframeList& kfs, std::size_t index,
                                          const core::Pose2& cur_world, double radius) const;
  /// The accepted match of keyframe `index` against candidate `j` from
  /// `guess` (T_candidate_current), or nullopt when a threshold fails.
  std::optional<scan2d::MatchResult> matchLoop(const KeyframeList& kfs, std::size_t index,
                                               std::size_t j, bool closest,
                                               const core::Pose2& guess) const;
  /// The wide search of keyframe `index` against candidate `j` (see
  /// loop_wide_linear_window), then ICP and the same checks as matchLoop.
  std::optional<scan2d::MatchResult> matchLoopWide(const KeyframeList& kfs, std::size_t index,
                                                   std::size_t j, const core::Pose2& guess) const;
  struct WideOutcome {
    std::size_t searches = 0, accepted = 0, unconfirmed = 0;
  };
  /// One wide search of keyframe `index` (see loop_wide_linear_window): the
  /// closest candidate within loop_wide_radius, matched by matchLoopWide; the
  /// match is added, with the pending one, when confirmsPendingWide, else it
  /// becomes the pending one. Loop worker only (touches pending_wide_).
  WideOutcome searchWide(const KeyframeList& kfs, std::size_t index, const core::Pose2& cur_world);
  /// True when wide match `m` of keyframe `index` against `j` agrees with the
  /// pending one through the front end's chain (loop_wide_consistency_*).
  bool confirmsPendingWide(const KeyframeList& kfs, std::size_t index, std::size_t j,
                           const scan2d::MatchResult& m) const;
  /// The candidate submap of `j` (+- half keyframes, in its laser frame).
  scan2d::Points loopSubmap(const KeyframeList& kfs, std::size_t index, std::size_t j,
                            std::size_t half) const;
  /// ICP from `start` and the acceptance checks (inliers, degeneracy, sigma).
  std::optional<scan2d::MatchResult> verifyLoop(scan2d::Points submap, const scan2d::Points& points,
                                                const core::Pose2& start) const;
  core::Status addRelative(const Keyframe& from, const Keyframe& to, const core::Pose2& T_l0_l1,
                           const Eigen::Matrix3d& covariance, bool loop,
                           std::vector<core::ElementId> elements, bool wide = false);

  const std::string name_;
  const ScanMatcher2dOptions options_;
  core::MapperContext* context_ = nullptr;

  // Run-loop thread.
  /// The last odometry reading (laser frame) and the front end's chain pose
  /// (Keyframe::local frame) of its scan. Scans without odometry in between
  /// (a reader that left out stale readings, e.g. carmen's odometry_repeats:
  /// raw MIT CSAIL repeats one reading for up to 1 s while the robot turns
  /// 40 deg) are guessed from the previous motion, and the next reading's
  /// step counts from here, not from the scan before it.
  struct OdometryAnchor {
    core::Pose2 odometry;
    core::Pose2 local;
  };
  std::optional<OdometryAnchor> odometry_anchor_;
  bool anchor_is_last_ = false;  ///< the anchor is the previous scan
  core::Pose2 last_step_;                     ///< previous scan's motion (no-odometry guess)
  core::Pose2 T_kf_last_;                     ///< last scan in the last keyframe's frame
  /// Scans since the last keyframe (its base frame), attached to it as a PoseTrack2.
  std::vector<core::PoseTrack2::Entry> track_;
  std::unique_ptr<scan2d::ReferenceCloud> submap_;
  std::unique_ptr<scan2d::CorrelativeGrid> submap_grid_;

  // Shared with the worker.
  mutable std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::vector<std::shared_ptr<const Keyframe>> keyframes_;
  std::deque<std::size_t> jobs_;
  bool busy_ = false;
  bool stopping_ = false;
  std::thread worker_;
  ScanMatcher2dStats stats_;
  mutable std::atomic<std::size_t> loop_grids_clipped_{0};  ///< matchLoop is const
  /// Keyframes without a loop since the last wide search (searchLoops only:
  /// the worker thread, or the run loop with loop_thread false).
  int wide_countdown_ = 0;
  struct PendingLoop {
    std::size_t candidate = 0, current = 0;  ///< keyframe indices
    scan2d::MatchResult match;
  };
  std::optional<PendingLoop> pending_wide_;  ///< waiting for a consistent second one
};

/// Registers "scan_matcher_2d" as a measurement plugin.
core::Status registerScanMatcher2dPlugin(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
