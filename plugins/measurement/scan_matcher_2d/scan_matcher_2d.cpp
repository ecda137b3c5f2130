#include "omnimapper/plugins/scan_matcher_2d.h"

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>

#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/mapper/mapper_context.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"

namespace omnimapper::plugins {

using core::Pose2;

namespace {

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Adjoint of SE(2) for the (x, y, theta) tangent, translation first:
// T Exp(d) T^-1 = Exp(Ad_T d) with Ad_T = [R (t_y, -t_x)^T; 0 1].
Eigen::Matrix3d adjoint(const Pose2& T) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  A.topLeftCorner<2, 2>() = T.rotationMatrix();
  A(0, 2) = T.y();
  A(1, 2) = -T.x();
  return A;
}

}  // namespace

Status ScanMatcher2dOptions::validate() const {
  if (sensors.empty()) return Status::Error("scan_matcher_2d: no laser sensor given (sensors)");
  if (Status s = ScanMatcher2dPlugin::schema().check(*this); !s) return s;
  // Fields that are not parameters (set only by programs).
  for (const auto* search : {&tracking_search, &loop_search}) {
    if (!(search->sigma > 0.0) || search->coarse_factor < 1) {
      return Status::Error("scan_matcher_2d: search sigma must be > 0 and coarse_factor >= 1");
    }
  }
  // The rules that involve two keys.
  if (!(max_range > min_range)) {
    return Status::Error("scan_matcher_2d: need 0 <= min_range < max_range");
  }
  if (icp.max_correspondence_distance < icp.min_correspondence_distance) {
    return Status::Error(
        "scan_matcher_2d: icp needs min_correspondence_distance <= max_correspondence_distance");
  }
  if (icp.max_correspondence_distance > 2.0 * std::max(normal_radius, 0.05)) {
    return Status::Error(
        "scan_matcher_2d: icp_max_correspondence_distance may be at most 2 x normal_radius");
  }
  if (correlative_always && !correlative) {
    return Status::Error(
        "scan_matcher_2d: correlative_always needs correlative: true (else no scan is matched)");
  }
  return Status::Ok();
}

Result<std::unique_ptr<ScanMatcher2dPlugin>> ScanMatcher2dPlugin::create(
    std::string name, const ScanMatcher2dOptions& options) {
  if (Status s = options.validate(); !s) return s;
  return std::unique_ptr<ScanMatcher2dPlugin>(new ScanMatcher2dPlugin(std::move(name), options));
}

ScanMatcher2dPlugin::~ScanMatcher2dPlugin() { stop(); }

Status ScanMatcher2dPlugin::start(core::MapperContext& context) {
  if (context.options().dimension != 2) {
    return Status::Error("scan_matcher_2d '" + name_ + "': needs a 2D map (mapper.dimension: 2)");
  }
  context_ = &context;
  if (options_.loop_closure && options_.loop_thread && !worker_.joinable()) {
    worker_ = std::thread([this] { loopWorker(); });
  }
  return Status::Ok();
}

Status ScanMatcher2dPlugin::process(const core::Element& e) {
  if (context_ == nullptr) return Status::Error("scan_matcher_2d: process() before start()");
  const auto scan = e.rawAs<core::LaserScan>();
  if (!scan) {
    return Status::Error("scan_matcher_2d '" + name_ + "': element " + detail::locationOf(e) +
                         " of sensor '" + e.sensor + "' is not a laser scan");
  }
  const auto t0 = std::chrono::steady_clock::now();
  Pose2 T_bl;
  if (context_->sensorFrames().contains(e.sensor)) {
    auto T = context_->sensorFrames().T_base_sensor2(e.sensor, e.stamp);
    if (!T.ok()) return Status::Error("scan_matcher_2d '" + name_ + "': " + T.error());
    T_bl = *T;
  }
  scan2d::Points points = scan2d::voxelDownsample(
      scan2d::scanToPoints(*scan, options_.min_range, options_.max_range), options_.voxel);
  std::optional<Pose2> odometry;
  if (scan->odometry_pose) odometry = *scan->odometry_pose * T_bl;

  bool first = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.scans;
    first = keyframes_.empty();
  }
  if (first) {
    if (points.size() < static_cast<std::size_t>(options_.icp.min_correspondences)) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.scans_without_returns;
      return Status::Ok();  // wait for a scan that can anchor the submap
    }
    if (odometry) odometry_anchor_ = OdometryAnchor{*odometry, Pose2()};
    anchor_is_last_ = odometry.has_value();
    T_kf_last_ = Pose2();
    const Status s = addKeyframe(e, *scan, std::move(points), Pose2(), scan2d::MatchResult{});
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.tracking_time_s += seconds(t0);
    return s;
  }

  Pose2 kf_local;  // the last keyframe's chain pose (the anchor's frame)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    kf_local = keyframes_.back()->local;
  }
  bool anchor = false;  // this scan's reading becomes the anchor
  const Pose2 guess = trackingGuess(e, odometry, kf_local, &anchor);
  const scan2d::MatchResult match = matchToSubmap(points, guess);
  const Pose2 T_kf_scan = match.ok ? match.T_ref_src : guess;
  last_step_ = T_kf_last_.between(T_kf_scan);
  T_kf_last_ = T_kf_scan;
  if (anchor) odometry_anchor_ = OdometryAnchor{*odometry, kf_local * T_kf_scan};
  anchor_is_last_ = anchor;
  Status s = Status::Ok();
  const bool moved = T_kf_scan.translation().norm() >= options_.keyframe_distance ||
                     std::abs(T_kf_scan.theta()) >= options_.keyframe_angle;
  if (moved) {
    s = addKeyframe(e, *scan, std::move(points), T_kf_scan, match);
  } else {
    const Pose2 T_kf_base = T_bl * T_kf_scan * T_bl.inverse();
    track_.push_back({e.stamp, T_kf_base, T_kf_scan.translation().norm()});
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (!match.ok) ++stats_.match_failures;
  stats_.tracking_time_s += seconds(t0);
  return s;
}

Pose2 ScanMatcher2dPlugin::trackingGuess(const core::Element& e,
                                         const std::optional<Pose2>& odometry,
                                         const Pose2& kf_local, bool* anchor) {
  // Guess: odometry when the scan has it, else the previous scan's motion. An
  // implausible odometry step (a corrupt log field) is not a guess at all.
  // The step counts from the anchor, the scan of the last reading: the
  // previous scan, unless scans without odometry came in between (a reader
  // that left out stale readings: carmen's odometry_repeats), whose motion
  // the constant-velocity guesses only approximated.
  Pose2 guess = T_kf_last_ * last_step_;
  *anchor = false;
  if (odometry && odometry_anchor_) {
    const Pose2 odom_step = odometry_anchor_->odometry.between(*odometry);
    const double length = odom_step.translation().norm();
    *anchor = true;
    if (std::isfinite(length) && std::isfinite(odom_step.theta()) &&
        (options_.max_odometry_step <= 0.0 || length <= options_.max_odometry_step)) {
      // The same product as the anchor chain when the anchor is the previous scan (kept
      // separate so the usual case is bit for bit the plain odometry step).
      guess = anchor_is_last_ ? T_kf_last_ * odom_step
                              : kf_local.between(odometry_anchor_->local * odom_step);
    } else {
      // Re-anchored: a reset odometry counts from here on.
      std::lock_guard<std::mutex> lock(mutex_);
      if (stats_.odometry_jumps++ == 0) {
        core::namedLogger("plugin." + name_)
            ->warn(
                "scan_matcher_2d '{}': {}: odometry step of {} m ignored (max_odometry_step "
                "{} m); further ones are counted",
                name_, detail::locationOf(e), core::formatNumber(length),
                core::formatNumber(options_.max_odometry_step));
      }
    }
  } else if (odometry) {
    *anchor = true;  // the first reading
  } else if (odometry_anchor_) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.scans_without_odometry;
  }
  return guess;
}

scan2d::MatchResult ScanMatcher2dPlugin::matchToSubmap(const scan2d::Points& points,
                                                       const Pose2& guess) {
  // ICP from the guess first; the correlative search only when that match
  // looks poor (or always, if configured): good odometry costs one ICP.
  scan2d::MatchResult match;
  if (!options_.correlative_always) {
    match = scan2d::icpPointToLine(*submap_, points, guess, options_.icp);
  }
  // A degenerate match (a corridor) is left alone: the search would only
  // snap the free direction to whatever ends the submap, and ICP already
  // keeps the guess along it.
  const bool good = match.ok && (match.degenerate ||
                                 match.inlier_fraction >= options_.correlative_inlier_fraction);
  if (options_.correlative && (!good || options_.correlative_always)) {
    if (!submap_grid_) {
      submap_grid_ = std::make_unique<scan2d::CorrelativeGrid>(
          submap_->points(), options_.tracking_search, options_.tracking_search.linear_window,
          static_cast<std::size_t>(options_.max_grid_cells));
      if (submap_grid_->clipped()) {
        std::lock_guard<std::mutex> lock(mutex_);
        ++stats_.grids_clipped;
      }
    }
    const scan2d::CorrelativeResult cr = scan2d::correlativeSearch(*submap_grid_, points, guess);
    if (cr.ok) {
      scan2d::MatchResult refined =
          scan2d::icpPointToLine(*submap_, points, cr.T_ref_src, options_.icp);
      refined.score = cr.score;
      if (refined.ok && !refined.degenerate &&
          (!match.ok || refined.inlier_fraction > match.inlier_fraction)) {
        match = std::move(refined);
      }
    }
  }
  return match;
}

Status ScanMatcher2dPlugin::addKeyframe(const core::Element& e, const core::LaserScan& /*scan*/,
                                        scan2d::Points points, const Pose2& T_kf_scan,
                                        const scan2d::MatchResult& match) {
  auto kf = std::make_shared<Keyframe>();
  kf->key = context_->getSymbolAtTime(e.stamp);
  kf->stamp = e.stamp;
  kf->sensor = e.sensor;
  kf->element = e.id;
  kf->points = std::move(points);
  if (context_->sensorFrames().contains(e.sensor)) {
    auto T = context_->sensorFrames().T_base_sensor2(e.sensor, e.stamp);
    if (T.ok()) kf->T_base_laser = *T;
  }
  std::shared_ptr<const Keyframe> prev, base;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!keyframes_.empty()) prev = keyframes_.back();
    // The factor's reference: the last keyframe whose chain pose is matched
    // (one placed on a guess -- the match failed -- has a chain pose off by
    // the guess's error, and a factor from it would carry that error). Only
    // within the submap, whose points the match was against.
    const std::size_t n = keyframes_.size();
    const auto reach =
        std::min<std::size_t>(n, static_cast<std::size_t>(options_.submap_keyframes));
    for (std::size_t k = 0; k < reach && !base; ++k) {
      if (keyframes_[n - 1 - k]->matched) base = keyframes_[n - 1 - k];
    }
  }
  kf->matched = !prev || match.ok;
  if (prev) {
    const Pose2 T_kf_base = prev->T_base_laser * T_kf_scan * kf->T_base_laser.inverse();
    if (Status s = attachTrack(core::PoseTrack2::Next{kf->key, e.stamp, T_kf_base,
                                                      T_kf_scan.translation().norm()});
        !s) {
      return s;
    }
    kf->local = prev->local * T_kf_scan;
    kf->path = prev->path + T_kf_scan.translation().norm();
    if (match.ok) {
      if (Status s = addTrackingFactor(prev, base, *kf, e.id, T_kf_scan, match); !s) return s;
    }
  }
  if (e.raw) {
    if (Status s = context_->attachSensorData(kf->key, e.sensor, e.raw); !s) return s;
  }
  std::size_t index = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    keyframes_.push_back(kf);
    index = keyframes_.size() - 1;
    ++stats_.keyframes;
  }
  T_kf_last_ = Pose2();
  rebuildSubmap();
  if (options_.loop_closure) {
    if (options_.loop_thread) {
      std::unique_lock<std::mutex> lock(mutex_);
      jobs_.push_back(index);
      wake_.notify_one();
      // Back-pressure: a worker far behind would search with estimates that
      // miss the loops it has not found yet, so results would depend on
      // thread timing; waiting keeps them close to the inline order.
      const auto limit = static_cast<std::size_t>(options_.loop_max_queue);
      idle_.wait(lock, [&] { return stopping_ || jobs_.size() <= limit; });
    } else {
      searchLoops(index);
    }
  }
  return Status::Ok();
}

Status ScanMatcher2dPlugin::addTrackingFactor(const std::shared_ptr<const Keyframe>& prev,
                                              const std::shared_ptr<const Keyframe>& base,
                                              const Keyframe& kf, core::ElementId element,
                                              const Pose2& T_kf_scan,
                                              const scan2d::MatchResult& match) {
  if (match.degenerate) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.degenerate;
  }
  // T_base_new = T_base_prev T_kf_scan; the ICP covariance is of (x, y,
  // theta) in prev's frame, so its translation block turns with T_base_prev.
  // (prev itself, the usual case, is used as is.)
  if (base == prev) {
    if (Status s = addRelative(*prev, kf, T_kf_scan, match.covariance, false,
                               {prev->element, element});
        !s) {
      return s;
    }
  } else if (base) {
    const Pose2 T_base_prev = base->local.between(prev->local);
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    R.topLeftCorner<2, 2>() = T_base_prev.rotationMatrix();
    if (Status s = addRelative(*base, kf, T_base_prev * T_kf_scan,
                               R * match.covariance * R.transpose(), false,
                               {base->element, element});
        !s) {
      return s;
    }
  } else {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.keyframes_unlinked;
  }
  return Status::Ok();
}

Status ScanMatcher2dPlugin::attachTrack(std::optional<core::PoseTrack2::Next> next) {
  std::shared_ptr<const Keyframe> last;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!keyframes_.empty()) last = keyframes_.back();
  }
  if (!last || (track_.empty() && !next)) {
    track_.clear();
    return Status::Ok();
  }
  auto track = std::make_shared<core::PoseTrack2>();
  track->entries = std::move(track_);
  track->next = next;
  track_.clear();
  return context_->attachSensorData(last->key, last->sensor + "/track", std::move(track));
}

void ScanMatcher2dPlugin::rebuildSubmap() {
  std::vector<std::shared_ptr<const Keyframe>> recent;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::size_t n = keyframes_.size();
    const std::size_t k =
        std::min<std::size_t>(n, static_cast<std::size_t>(options_.submap_keyframes));
    recent.assign(keyframes_.end() - static_cast<std::ptrdiff_t>(k), keyframes_.end());
  }
  const Pose2 last_inv = recent.back()->local.inverse();
  scan2d::Points merged;
  for (const auto& kf : recent) {
    const Pose2 T = last_inv * kf->local;
    for (const Eigen::Vector2d& p : kf->points) merged.push_back(T * p);
  }
  merged = scan2d::voxelDownsample(merged, options_.voxel);
  submap_grid_.reset();  // built on demand (process)
  submap_ = std::make_unique<scan2d::ReferenceCloud>(std::move(merged), options_.normal_radius);
}

Status ScanMatcher2dPlugin::addRelative(const Keyframe& from, const Keyframe& to,
                                        const Pose2& T_l0_l1, const Eigen::Matrix3d& covariance,
                                        bool loop, std::vector<core::ElementId> elements,
                                        bool wide) {
  // The ICP covariance is of (x, y, theta) of T_l0_l1 in the l0 frame; the
  // between factor's error is a right perturbation of the measurement, so
  // rotate the translation block into the measurement's frame first.
  Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
  J.topLeftCorner<2, 2>() = T_l0_l1.rotationMatrix().transpose();
  Eigen::Matrix3d cov = options_.covariance_scale * (J * covariance * J.transpose());
  cov(0, 0) += options_.min_sigma_xy * options_.min_sigma_xy;
  cov(1, 1) += options_.min_sigma_xy * options_.min_sigma_xy;
  cov(2, 2) += options_.min_sigma_theta * options_.min_sigma_theta;
  if (loop) {
    cov(0, 0) += options_.loop_min_sigma_xy * options_.loop_min_sigma_xy;
    cov(1, 1) += options_.loop_min_sigma_xy * options_.loop_min_sigma_xy;
    cov(2, 2) += options_.loop_min_sigma_theta * options_.loop_min_sigma_theta;
  }
  // z_base = A T B^-1 (A, B the extrinsics); A T Exp(d) B^-1 = z_base Exp(Ad_B d).
  const Pose2 z = from.T_base_laser * T_l0_l1 * to.T_base_laser.inverse();
  const Eigen::Matrix3d Ad = adjoint(to.T_base_laser);
  cov = Ad * cov * Ad.transpose();
  cov = 0.5 * (cov + cov.transpose());
  auto noise = core::NoiseModel::fromCovariance(cov);
  if (!noise.ok()) return Status::Error("scan_matcher_2d '" + name_ + "': " + noise.error());
  auto factor = std::make_shared<core::BetweenPose2Factor>(
      from.key, to.key, z, *noise,
      wide ? options_.loop_wide_kernel : (loop ? options_.loop_kernel : core::RobustKernel()));
  core::FactorMetadata meta;
  meta.plugin = name_;
  meta.time = core::TimeRange::between(from.stamp, to.stamp);
  meta.source_elements = std::move(elements);
  meta.loop_closure = loop;
  return context_->addFactor(factor, meta);
}

void ScanMatcher2dPlugin::loopWorker() {
  while (true) {
    std::size_t index = 0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
      if (stopping_) return;
      index = jobs_.front();
      jobs_.pop_front();
      busy_ = true;
    }
    searchLoops(index);
    std::lock_guard<std::mutex> lock(mutex_);
    busy_ = false;
    idle_.notify_all();  // flush() waits for empty + idle, process() for a short queue
  }
}

std::optional<Pose2> ScanMatcher2dPlugin::worldPoseOf(const Keyframe& kf) const {
  auto v = context_->estimate(kf.key);
  if (!v || v->type().kind != core::VariableKind::kPose2) return std::nullopt;
  return v->pose2() * kf.T_base_laser;  // T_world_laser
}

std::vector<std::size_t> ScanMatcher2dPlugin::loopCandidates(const KeyframeList& kfs,
                                                             std::size_t index,
                                                             const Pose2& cur_world,
                                                             double radius) const {
  // Far enough back along the path and in time, near in space; closest first.
  const Keyframe& cur = *kfs[index];
  std::vector<std::pair<double, std::size_t>> near;
  for (std::size_t j = 0; j < index; ++j) {
    const Keyframe& kf = *kfs[j];
    if (cur.path - kf.path < options_.loop_min_path_gap) break;  // path grows with j
    if (core::secondsBetween(kf.stamp, cur.stamp) < options_.loop_min_time_gap) continue;
    const std::optional<Pose2> w = worldPoseOf(kf);
    if (!w) continue;
    const double d = (w->translation() - cur_world.translation()).norm();
    if (d <= radius) near.emplace_back(d, j);
  }
  std::sort(near.begin(), near.end());
  // One candidate per submap: the others would match the same keyframes.
  std::vector<std::size_t> chosen;
  const auto k = static_cast<std::size_t>(options_.loop_submap_keyframes);
  for (const auto& [d, j] : near) {
    if (static_cast<int>(chosen.size()) >= options_.loop_max_candidates) break;
    bool close_to_chosen = false;
    for (std::size_t c : chosen) close_to_chosen = close_to_chosen || (j > c ? j - c : c - j) <= k;
    if (!close_to_chosen) chosen.push_back(j);
  }
  return chosen;
}

scan2d::Points ScanMatcher2dPlugin::loopSubmap(const KeyframeList& kfs, std::size_t index,
                                               std::size_t j, std::size_t half) const {
  // Around the candidate, in its laser frame, from the front end's chain;
  // keyframes less than loop_min_path_gap of travel back are left out.
  const Keyframe& cur = *kfs[index];
  const std::size_t lo = j >= half ? j - half : 0;
  const std::size_t hi = std::min(index - 1, j + half);
  const Pose2 inv = kfs[j]->local.inverse();
  scan2d::Points submap;
  for (std::size_t i = lo; i <= hi; ++i) {
    if (cur.path - kfs[i]->path < options_.loop_min_path_gap) continue;
    const Pose2 T = inv * kfs[i]->local;
    for (const Eigen::Vector2d& p : kfs[i]->points) submap.push_back(T * p);
  }
  return submap;
}

std::optional<scan2d::MatchResult> ScanMatcher2dPlugin::verifyLoop(scan2d::Points submap,
                                                                   const scan2d::Points& points,
                                                                   const Pose2& start) const {
  const scan2d::ReferenceCloud ref(std::move(submap), options_.normal_radius);
  scan2d::MatchResult m = scan2d::icpPointToLine(ref, points, start, options_.icp);
  if (!m.ok || m.degenerate || m.inlier_fraction < options_.loop_min_inlier_fraction) {
    return std::nullopt;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(m.covariance.topLeftCorner<2, 2>());
  if (std::sqrt(std::max(0.0, es.eigenvalues()(1))) > options_.loop_max_sigma_xy) {
    return std::nullopt;
  }
  return m;
}

std::optional<scan2d::MatchResult> ScanMatcher2dPlugin::matchLoop(const KeyframeList& kfs,
                                                                  std::size_t index, std::size_t j,
                                                                  bool closest,
                                                                  const Pose2& guess) const {
  const Keyframe& cur = *kfs[index];
  scan2d::Points submap = scan2d::voxelDownsample(
      loopSubmap(kfs, index, j, static_cast<std::size_t>(options_.loop_submap_keyframes)),
      options_.voxel);
  // A local search first (cheap: the map is usually consistent near a
  // recent loop), the full loop window only for the closest candidate.
  const scan2d::CorrelativeOptions& full = options_.loop_search;
  const scan2d::CorrelativeGrid grid(submap, full, full.linear_window,
                                     static_cast<std::size_t>(options_.max_grid_cells));
  if (grid.clipped()) ++loop_grids_clipped_;
  scan2d::CorrelativeResult cr =
      scan2d::correlativeSearch(grid, cur.points, guess, options_.loop_local_linear_window,
                                options_.loop_local_angular_window);
  if ((!cr.ok || cr.score < options_.loop_min_score) && closest) {
    cr =
        scan2d::correlativeSearch(grid, cur.points, guess, full.linear_window, full.angular_window);
  }
  if (!cr.ok || cr.score < options_.loop_min_score) return std::nullopt;
  std::optional<scan2d::MatchResult> m = verifyLoop(std::move(submap), cur.points, cr.T_ref_src);
  if (m) m->score = cr.score;
  return m;
}

std::optional<scan2d::MatchResult> ScanMatcher2dPlugin::matchLoopWide(const KeyframeList& kfs,
                                                                      std::size_t index,
                                                                      std::size_t j,
                                                                      const Pose2& guess) const {
  const Keyframe& cur = *kfs[index];
  const scan2d::Points raw = loopSubmap(
      kfs, index, j, static_cast<std::size_t>(options_.loop_wide_submap_keyframes));
  // Coarse cells keep a window of several metres affordable (the search
  // grows with (window / resolution)^2); the kernel widens with the cell so
  // a point between cells still scores. ICP then refines from the coarse pose
  // (its first gate, icp_max_correspondence_distance, spans several cells).
  scan2d::CorrelativeOptions wide = options_.loop_search;
  wide.resolution = options_.loop_wide_resolution;
  wide.sigma = std::max(wide.sigma, options_.loop_wide_resolution);
  const scan2d::Points coarse_map = scan2d::voxelDownsample(raw, wide.resolution);
  const scan2d::Points coarse_scan = scan2d::voxelDownsample(cur.points, wide.resolution);
  const scan2d::CorrelativeGrid grid(coarse_map, wide, options_.loop_wide_linear_window,
                                     static_cast<std::size_t>(options_.max_grid_cells));
  if (grid.clipped()) ++loop_grids_clipped_;
  const scan2d::CorrelativeResult cr = scan2d::correlativeSearch(
      grid, coarse_scan, guess, options_.loop_wide_linear_window, wide.angular_window);
  if (!cr.ok || cr.score < options_.loop_min_score_wide) return std::nullopt;
  std::optional<scan2d::MatchResult> m =
      verifyLoop(scan2d::voxelDownsample(raw, options_.voxel), cur.points, cr.T_ref_src);
  if (m) m->score = cr.score;
  return m;
}

bool ScanMatcher2dPlugin::confirmsPendingWide(const KeyframeList& kfs, std::size_t index,
                                             std::size_t j, const scan2d::MatchResult& m) const {
  if (!pending_wide_) return false;
  const PendingLoop& p = *pending_wide_;
  const auto window = static_cast<std::size_t>(3 * options_.loop_wide_every);
  const auto near = static_cast<std::size_t>(2 * options_.loop_wide_submap_keyframes);
  if (index - p.current > window || (j > p.candidate ? j - p.candidate : p.candidate - j) > near) {
    return false;
  }
  // T_j_cur predicted by the pending loop: the front end's chain is accurate
  // over these few keyframes at both ends.
  const Pose2 predicted = kfs[j]->local.between(kfs[p.candidate]->local) * p.match.T_ref_src *
                          kfs[p.current]->local.between(kfs[index]->local);
  const Pose2 diff = predicted.between(m.T_ref_src);
  return diff.translation().norm() <= options_.loop_wide_consistency_xy &&
         std::abs(diff.theta()) <= options_.loop_wide_consistency_theta;
}

ScanMatcher2dPlugin::WideOutcome ScanMatcher2dPlugin::searchWide(const KeyframeList& kfs,
                                                                 std::size_t index,
                                                                 const Pose2& cur_world) {
  WideOutcome out;
  const std::vector<std::size_t> far =
      loopCandidates(kfs, index, cur_world, options_.loop_wide_radius);
  if (far.empty()) return out;
  const std::size_t j = far.front();
  const std::optional<Pose2> cand_world = worldPoseOf(*kfs[j]);
  if (!cand_world) return out;
  ++out.searches;
  const Pose2 guess = cand_world->between(cur_world);
  const std::optional<scan2d::MatchResult> m = matchLoopWide(kfs, index, j, guess);
  if (!m) return out;
  if (!confirmsPendingWide(kfs, index, j, *m)) {
    // Kept until a second match agrees (or replaced by the next one).
    if (pending_wide_) ++out.unconfirmed;
    pending_wide_ = PendingLoop{j, index, *m};
    wide_countdown_ = options_.loop_wide_every - 1;  // look again at the next keyframe
    return out;
  }
  const PendingLoop p = *pending_wide_;
  pending_wide_.reset();
  const Keyframe& cur = *kfs[index];
  const Keyframe& pc = *kfs[p.candidate];
  const Keyframe& pk = *kfs[p.current];
  if (addRelative(pc, pk, p.match.T_ref_src, p.match.covariance, true, {pc.element, pk.element},
                  true)) {
    ++out.accepted;
  }
  if (addRelative(*kfs[j], cur, m->T_ref_src, m->covariance, true, {kfs[j]->element, cur.element},
                  true)) {
    ++out.accepted;
  }
  core::namedLogger("plugin." + name_)
      ->debug("wide loops {:.2f} s -> {:.2f} s confirmed: correction {:.3f} m",
              kfs[j]->stamp.toSeconds(), cur.stamp.toSeconds(),
              (guess.translation() - m->T_ref_src.translation()).norm());
  return out;
}

void ScanMatcher2dPlugin::searchLoops(std::size_t index) {
  const auto t0 = std::chrono::steady_clock::now();
  KeyframeList kfs;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    kfs.assign(keyframes_.begin(), keyframes_.begin() + static_cast<std::ptrdiff_t>(index + 1));
  }
  const Keyframe& cur = *kfs[index];
  const std::optional<Pose2> cur_world = worldPoseOf(cur);
  if (!cur_world) return;
  std::vector<std::size_t> chosen =
      loopCandidates(kfs, index, *cur_world, options_.loop_search_radius);
  std::size_t accepted = 0, rejected = 0;
  const auto accept = [&](std::size_t j, const scan2d::MatchResult& m) {
    const Keyframe& cand = *kfs[j];
    return addRelative(cand, cur, m.T_ref_src, m.covariance, true, {cand.element, cur.element})
        .ok();
  };
  for (std::size_t j : chosen) {
    const std::optional<Pose2> cand_world = worldPoseOf(*kfs[j]);
    if (!cand_world) continue;
    const std::optional<scan2d::MatchResult> m =
        matchLoop(kfs, index, j, j == chosen.front(), cand_world->between(*cur_world));
    if (!m) {
      ++rejected;
      continue;
    }
    if (accept(j, *m)) ++accepted;
  }
  // The wide search, rate-limited: only keyframes that closed nothing count.
  WideOutcome wide;
  if (accepted == 0 && options_.loop_wide_linear_window > 0.0 &&
      ++wide_countdown_ >= options_.loop_wide_every) {
    wide_countdown_ = 0;
    wide = searchWide(kfs, index, *cur_world);
  }
  if (accepted > 0) wide_countdown_ = 0;
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.wide_searches += wide.searches;
  stats_.loops_wide += wide.accepted;
  stats_.loops_wide_unconfirmed += wide.unconfirmed;
  stats_.loops_accepted += wide.accepted;
  stats_.loop_candidates += chosen.size();
  stats_.loops_accepted += accepted;
  stats_.loops_rejected += rejected;
  stats_.loop_time_s += seconds(t0);
}

void ScanMatcher2dPlugin::flush() {
  // The scans after the last keyframe: an open track (no next keyframe).
  if (context_ != nullptr && !track_.empty()) {
    if (Status s = attachTrack(std::nullopt); !s) {
      core::namedLogger("plugin." + name_)->warn("scan_matcher_2d '{}': {}", name_, s.message());
    }
  }
  std::unique_lock<std::mutex> lock(mutex_);
  if (!worker_.joinable()) return;
  idle_.wait(lock, [this] { return jobs_.empty() && !busy_; });
}

void ScanMatcher2dPlugin::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!stopping_ && keyframes_.empty() && stats_.scans > 0) {
      // Say why the map is empty here, where the reason is known.
      core::namedLogger("plugin." + name_)
          ->error(
              "scan_matcher_2d '{}': no usable laser returns: none of the {} scans had {} "
              "readings below max range within [{}, {}] m, so no keyframe was made",
              name_, stats_.scans, options_.icp.min_correspondences,
              core::formatNumber(options_.min_range), core::formatNumber(options_.max_range));
    }
    stopping_ = true;
    jobs_.clear();
  }
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  idle_.notify_all();
}

ScanMatcher2dStats ScanMatcher2dPlugin::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  ScanMatcher2dStats out = stats_;
  out.grids_clipped += loop_grids_clipped_.load();
  return out;
}

namespace {

// The schema, in table order: scans, keyframes and the tracking search.
void declareTrackingParams(core::ParamSchema<ScanMatcher2dOptions>& s) {
  using O = ScanMatcher2dOptions;
  using R = core::ParamRange;
  s.names("sensors", &O::sensors, "laser sensor ids (reserved: set from `sensors`)");
  // Scans and keyframes.
  s.real("min_range", &O::min_range, R::atLeast(0.0), "m", "shorter returns are dropped");
  s.real("max_range", &O::max_range, R::above(0.0), "m",
         "longer returns are dropped; > `min_range`");
  s.real("voxel", &O::voxel, R::closed(0.0, 10.0), "m",
         "downsampling cell of scans and submaps (0: none)");
  s.real("normal_radius", &O::normal_radius, R::openLow(0.0, 10.0), "m",
         "neighbourhood for the reference normals");
  s.real("keyframe_distance", &O::keyframe_distance, R::atLeast(0.0), "m",
         "matched translation that makes a keyframe");
  s.angleDeg("keyframe_angle_deg", &O::keyframe_angle, R::closed(0.0, 360.0),
             "matched rotation that makes a keyframe");
  s.integer("submap_keyframes", &O::submap_keyframes, 1, 1000000,
            "keyframes in the tracking submap (1: scan-to-keyframe)");
  // Correlative search while tracking.
  s.flag("correlative", &O::correlative, "allow the correlative search while tracking");
  s.flag("correlative_always", &O::correlative_always,
         "search on every scan (skips the first ICP); needs `correlative`");
  s.real("correlative_inlier_fraction", &O::correlative_inlier_fraction, R::closed(0.0, 1.0), "",
         "search when the ICP inlier fraction is below this");
  s.integer("max_grid_cells", &O::max_grid_cells, 1024, 1 << 30,
            "cell budget of each correlative search grid (12 bytes per cell); a larger "
            "submap is cut to this many cells around its keyframe");
  s.real("max_odometry_step", &O::max_odometry_step, R::closed(0.0, 1e6), "m",
         "longer (or non-finite) odometry steps between scans are ignored as implausible (0: "
         "no check)");
  s.real(
      "search_linear_window", [](O& o) -> double& { return o.tracking_search.linear_window; },
      R::closed(0.0, 100.0), "m", "tracking search ± window in x and y");
  s.angleDeg(
      "search_angular_window_deg",
      [](O& o) -> double& { return o.tracking_search.angular_window; }, R::closed(0.0, 180.0),
      "tracking search ± angle");
  s.real(
      "search_resolution", [](O& o) -> double& { return o.tracking_search.resolution; },
      R::openLow(0.0, 10.0), "m", "tracking likelihood cell and translation step");
  s.real(
      "search_sigma", [](O& o) -> double& { return o.tracking_search.sigma; },
      R::openLow(0.0, 10.0), "m", "σ of the tracking likelihood kernel");
}

// ICP and the factor covariance.
void declareIcpParams(core::ParamSchema<ScanMatcher2dOptions>& s) {
  using O = ScanMatcher2dOptions;
  using R = core::ParamRange;
  // ICP and the factor covariance.
  s.integer(
      "icp_max_iterations", [](O& o) -> int& { return o.icp.max_iterations; }, 1, 1000000,
      "ICP iteration limit");
  s.real(
      "icp_max_correspondence_distance",
      [](O& o) -> double& { return o.icp.max_correspondence_distance; }, R::openLow(0.0, 20.0),
      "m", "initial correspondence gate; ≥ the min, ≤ 2 × max(`normal_radius`, 0.05)");
  s.real(
      "icp_min_correspondence_distance",
      [](O& o) -> double& { return o.icp.min_correspondence_distance; }, R::openLow(0.0, 20.0),
      "m", "final gate (also for the covariance)");
  s.real(
      "icp_trim_fraction", [](O& o) -> double& { return o.icp.trim_fraction; },
      R::openLow(0.0, 1.0), "", "fraction of correspondences kept (smallest residuals)");
  s.real(
      "icp_residual_sigma_floor", [](O& o) -> double& { return o.icp.residual_sigma_floor; },
      R::openLow(0.0, 10.0), "m", "lower bound of the residual σ in the covariance");
  s.real("covariance_scale", &O::covariance_scale, R::openLow(0.0, 1e6), "",
         "multiplies the ICP covariance");
  s.real("min_sigma_xy", &O::min_sigma_xy, R::openLow(0.0, 100.0), "m",
         "σ added in quadrature to x and y of every factor");
  s.angleDeg("min_sigma_theta_deg", &O::min_sigma_theta, R::openLow(0.0, 180.0),
             "σ added in quadrature to θ");
}

// Loop closure (ordinary and wide).
void declareLoopParams(core::ParamSchema<ScanMatcher2dOptions>& s) {
  using O = ScanMatcher2dOptions;
  using R = core::ParamRange;
  // Loop closure.
  s.flag("loop_closure", &O::loop_closure, "search for loop closures");
  s.flag("loop_thread", &O::loop_thread, "`false`: loop search inline (deterministic, slower)");
  s.integer("loop_max_queue", &O::loop_max_queue, 0, 1000000,
            "back-pressure: `process` waits while more keyframes than this wait for the loop "
            "worker (0: fully in step)");
  s.real("loop_search_radius", &O::loop_search_radius, R::openLow(0.0, 1e6), "m",
         "max distance between optimised keyframe positions");
  s.real("loop_min_path_gap", &O::loop_min_path_gap, R::atLeast(0.0), "m",
         "min front-end travel between the two keyframes");
  s.real("loop_min_time_gap", &O::loop_min_time_gap, R::atLeast(0.0), "s",
         "min time between the two keyframes");
  s.integer("loop_max_candidates", &O::loop_max_candidates, 1, 1000000,
            "candidates tried per keyframe, closest first");
  s.integer("loop_submap_keyframes", &O::loop_submap_keyframes, 0, 1000000,
            "candidate ± this many keyframes form the loop submap");
  s.real(
      "loop_linear_window", [](O& o) -> double& { return o.loop_search.linear_window; },
      R::closed(0.0, 100.0), "m", "full loop search ± window (closest candidate only)");
  s.angleDeg(
      "loop_angular_window_deg", [](O& o) -> double& { return o.loop_search.angular_window; },
      R::closed(0.0, 180.0), "full loop search ± angle");
  s.real(
      "loop_resolution", [](O& o) -> double& { return o.loop_search.resolution; },
      R::openLow(0.0, 10.0), "m", "loop likelihood cell and translation step");
  s.real("loop_local_linear_window", &O::loop_local_linear_window, R::closed(0.0, 100.0), "m",
         "first, local loop search ± window");
  s.angleDeg("loop_local_angular_window_deg", &O::loop_local_angular_window,
             R::closed(0.0, 180.0), "local loop search ± angle");
  s.real("loop_wide_linear_window", &O::loop_wide_linear_window, R::closed(0.0, 100.0), "m",
         "wide loop search ± window for keyframes that closed no loop (0: off)");
  s.real("loop_wide_radius", &O::loop_wide_radius, R::openLow(0.0, 1e6), "m",
         "candidate radius of the wide search");
  s.real("loop_wide_resolution", &O::loop_wide_resolution, R::openLow(0.0, 10.0), "m",
         "cell of the wide search (its kernel σ is at least this)");
  s.integer("loop_wide_every", &O::loop_wide_every, 1, 1000000,
            "one wide search per this many keyframes without a loop");
  s.integer("loop_wide_submap_keyframes", &O::loop_wide_submap_keyframes, 0, 1000000,
            "candidate ± this many keyframes form the wide search's submap");
  s.real("loop_min_score_wide", &O::loop_min_score_wide, R::closed(0.0, 1.0), "",
         "minimum correlative score of a wide-search loop");
  s.real("loop_wide_consistency_xy", &O::loop_wide_consistency_xy, R::openLow(0.0, 100.0), "m",
         "a wide loop needs a second one that agrees within this");
  s.angleDeg("loop_wide_consistency_theta_deg", &O::loop_wide_consistency_theta,
             R::openLow(0.0, 180.0), "… and within this angle");
  s.custom("loop_wide_kernel", detail::robustKernelParam(&O::loop_wide_kernel),
           "robust kernel of the confirmed wide loops");
  s.real("loop_min_score", &O::loop_min_score, R::closed(0.0, 1.0), "",
         "minimum correlative score of a loop");
  s.real("loop_min_inlier_fraction", &O::loop_min_inlier_fraction, R::closed(0.0, 1.0), "",
         "minimum ICP inlier fraction of a loop");
  s.real("loop_max_sigma_xy", &O::loop_max_sigma_xy, R::openLow(0.0, 1e6), "m",
         "largest accepted translation σ of a loop (ICP covariance)");
  s.real("loop_min_sigma_xy", &O::loop_min_sigma_xy, R::closed(0.0, 100.0), "m",
         "σ added in quadrature to x and y of loop factors, on top of `min_sigma_xy`");
  s.angleDeg("loop_min_sigma_theta_deg", &O::loop_min_sigma_theta, R::closed(0.0, 180.0),
             "σ added in quadrature to θ of loop factors, on top of `min_sigma_theta_deg`");
  s.custom("loop_kernel", detail::robustKernelParam(&O::loop_kernel),
           "robust kernel of loop factors");
}

}  // namespace

const core::ParamSchema<ScanMatcher2dOptions>& ScanMatcher2dPlugin::schema() {
  return detail::schemaOnce<ScanMatcher2dOptions>(
      "scan_matcher_2d", [](core::ParamSchema<ScanMatcher2dOptions>& s) {
        declareTrackingParams(s);
        declareIcpParams(s);
        declareLoopParams(s);
      });
}

namespace {

// The rules that involve two keys, named by the key a user would change.
Status checkKeyPairs(const ScanMatcher2dOptions& o, const core::ParameterMap& p) {
  if (!(o.max_range > o.min_range)) {
    return Status::Error(p.describeKey("max_range") + ": must exceed min_range (" +
                         core::formatNumber(o.min_range) + " m)");
  }
  if (o.icp.max_correspondence_distance < o.icp.min_correspondence_distance) {
    return Status::Error(p.describeKey("icp_max_correspondence_distance") +
                         ": must be at least icp_min_correspondence_distance");
  }
  if (o.icp.max_correspondence_distance > 2.0 * std::max(o.normal_radius, 0.05)) {
    return Status::Error(p.describeKey("icp_max_correspondence_distance") +
                         ": at most 2 x normal_radius (" + core::formatNumber(o.normal_radius) +
                         " m), the reach of the neighbour search");
  }
  return Status::Ok();
}

}  // namespace

Result<ScanMatcher2dOptions> ScanMatcher2dPlugin::optionsFrom(const core::ParameterMap& p) {
  return detail::readOptions(schema(), p, &checkKeyPairs);
}

Status registerScanMatcher2dPlugin(core::PluginRegistry& registry) {
  return registry.registerMeasurementPlugin(
      "scan_matcher_2d", detail::factoryOf<core::MeasurementPlugin, ScanMatcher2dPlugin>(),
      ScanMatcher2dPlugin::schema().table());
}

}  // namespace omnimapper::plugins
