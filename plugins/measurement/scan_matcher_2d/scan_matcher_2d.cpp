#include "omnimapper/plugins/scan_matcher_2d.h"

#include <Eigen/Eigenvalues>
#include <chrono>
#include <limits>
#include <cmath>

#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/mapper/mapper.h"
#include "plugin_params.h"

namespace omnimapper::plugins {

using core::Pose2;
using core::Result;
using core::Status;

namespace {

constexpr double kDeg = M_PI / 180.0;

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
  if (!(min_range >= 0.0) || !(max_range > min_range)) {
    return Status::Error("scan_matcher_2d: need 0 <= min_range < max_range");
  }
  if (!(voxel >= 0.0) || !(normal_radius > 0.0)) {
    return Status::Error("scan_matcher_2d: voxel must be >= 0 and normal_radius > 0");
  }
  if (!(keyframe_distance >= 0.0) || !(keyframe_angle >= 0.0)) {
    return Status::Error("scan_matcher_2d: keyframe_distance and keyframe_angle must be >= 0");
  }
  if (submap_keyframes < 1 || loop_submap_keyframes < 0 || loop_max_candidates < 1) {
    return Status::Error(
        "scan_matcher_2d: submap_keyframes >= 1, loop_submap_keyframes >= 0 and "
        "loop_max_candidates >= 1 required");
  }
  for (const auto* s : {&tracking_search, &loop_search}) {
    if (!(s->linear_window >= 0.0) || !(s->angular_window >= 0.0) || !(s->resolution > 0.0) ||
        !(s->sigma > 0.0) || s->coarse_factor < 1) {
      return Status::Error(
          "scan_matcher_2d: search windows must be >= 0, resolution and sigma > 0");
    }
  }
  if (!(icp.trim_fraction > 0.0 && icp.trim_fraction <= 1.0) || icp.max_iterations < 1 ||
      !(icp.min_correspondence_distance > 0.0) ||
      icp.max_correspondence_distance < icp.min_correspondence_distance) {
    return Status::Error(
        "scan_matcher_2d: icp needs trim_fraction in (0, 1], max_iterations >= 1 and "
        "0 < min_correspondence_distance <= max_correspondence_distance");
  }
  if (icp.max_correspondence_distance > 2.0 * std::max(normal_radius, 0.05)) {
    return Status::Error(
        "scan_matcher_2d: icp_max_correspondence_distance may be at most 2 x normal_radius");
  }
  if (correlative_always && !correlative) {
    return Status::Error(
        "scan_matcher_2d: correlative_always needs correlative: true (else no scan is matched)");
  }
  if (!(correlative_inlier_fraction >= 0.0 && correlative_inlier_fraction <= 1.0)) {
    return Status::Error("scan_matcher_2d: correlative_inlier_fraction must be in [0, 1]");
  }
  if (!(covariance_scale > 0.0) || !(min_sigma_xy > 0.0) || !(min_sigma_theta > 0.0)) {
    return Status::Error(
        "scan_matcher_2d: covariance_scale, min_sigma_xy and min_sigma_theta must be > 0");
  }
  if (!(loop_search_radius > 0.0) || !(loop_min_path_gap >= 0.0) || !(loop_min_time_gap >= 0.0) ||
      !(loop_min_score >= 0.0 && loop_min_score <= 1.0) ||
      !(loop_min_inlier_fraction >= 0.0 && loop_min_inlier_fraction <= 1.0) ||
      !(loop_max_sigma_xy > 0.0)) {
    return Status::Error("scan_matcher_2d: a loop-closure threshold is out of range");
  }
  return Status::Ok();
}

Result<std::unique_ptr<ScanMatcher2dPlugin>> ScanMatcher2dPlugin::create(
    std::string name, const ScanMatcher2dOptions& options) {
  if (Status s = options.validate(); !s) return s;
  return std::unique_ptr<ScanMatcher2dPlugin>(new ScanMatcher2dPlugin(std::move(name), options));
}

ScanMatcher2dPlugin::~ScanMatcher2dPlugin() { stop(); }

Status ScanMatcher2dPlugin::start(core::Mapper& mapper) {
  if (mapper.options().dimension != 2) {
    return Status::Error("scan_matcher_2d '" + name_ + "': needs a 2D map (mapper.dimension: 2)");
  }
  mapper_ = &mapper;
  if (options_.loop_closure && options_.loop_thread && !worker_.joinable()) {
    worker_ = std::thread([this] { loopWorker(); });
  }
  return Status::Ok();
}

Status ScanMatcher2dPlugin::process(const core::Element& e) {
  if (mapper_ == nullptr) return Status::Error("scan_matcher_2d: process() before start()");
  const auto scan = e.rawAs<core::LaserScan>();
  if (!scan) {
    return Status::Error("scan_matcher_2d '" + name_ + "': element " +
                         detail::locationOf(e) + " of sensor '" + e.sensor +
                         "' is not a laser scan");
  }
  const auto t0 = std::chrono::steady_clock::now();
  Pose2 T_bl;
  if (mapper_->sensorFrames().contains(e.sensor)) {
    auto T = mapper_->sensorFrames().T_base_sensor2(e.sensor, e.stamp);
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
      return Status::Ok();  // wait for a scan that can anchor the submap
    }
    last_odometry_ = odometry;
    T_kf_last_ = Pose2();
    const Status s = addKeyframe(e, *scan, std::move(points), Pose2(), scan2d::MatchResult{});
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.tracking_time_s += seconds(t0);
    return s;
  }

  // Guess: odometry when the scan has it, else the previous scan's motion.
  const Pose2 step =
      (odometry && last_odometry_) ? last_odometry_->between(*odometry) : last_step_;
  const Pose2 guess = T_kf_last_ * step;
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
          submap_->points(), options_.tracking_search, options_.tracking_search.linear_window);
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
  const Pose2 T_kf_scan = match.ok ? match.T_ref_src : guess;
  last_step_ = T_kf_last_.between(T_kf_scan);
  T_kf_last_ = T_kf_scan;
  last_odometry_ = odometry;
  Status s = Status::Ok();
  const bool moved = T_kf_scan.translation().norm() >= options_.keyframe_distance ||
                     std::abs(T_kf_scan.theta()) >= options_.keyframe_angle;
  if (moved) s = addKeyframe(e, *scan, std::move(points), T_kf_scan, match);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!match.ok) ++stats_.match_failures;
  stats_.tracking_time_s += seconds(t0);
  return s;
}

Status ScanMatcher2dPlugin::addKeyframe(const core::Element& e, const core::LaserScan& /*scan*/,
                                        scan2d::Points points, const Pose2& T_kf_scan,
                                        const scan2d::MatchResult& match) {
  auto kf = std::make_shared<Keyframe>();
  kf->key = mapper_->getSymbolAtTime(e.stamp);
  kf->stamp = e.stamp;
  kf->sensor = e.sensor;
  kf->element = e.id;
  kf->points = std::move(points);
  if (mapper_->sensorFrames().contains(e.sensor)) {
    auto T = mapper_->sensorFrames().T_base_sensor2(e.sensor, e.stamp);
    if (T.ok()) kf->T_base_laser = *T;
  }
  std::shared_ptr<const Keyframe> prev;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!keyframes_.empty()) prev = keyframes_.back();
  }
  if (prev) {
    kf->local = prev->local * T_kf_scan;
    kf->path = prev->path + T_kf_scan.translation().norm();
    if (match.ok) {
      if (match.degenerate) {
        std::lock_guard<std::mutex> lock(mutex_);
        ++stats_.degenerate;
      }
      if (Status s = addRelative(*prev, *kf, T_kf_scan, match.covariance, false,
                                 {prev->element, e.id});
          !s) {
        return s;
      }
    }
  }
  if (e.raw) {
    if (Status s = mapper_->attachSensorData(kf->key, e.sensor, e.raw); !s) return s;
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

void ScanMatcher2dPlugin::rebuildSubmap() {
  std::vector<std::shared_ptr<const Keyframe>> recent;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::size_t n = keyframes_.size();
    const std::size_t k = std::min<std::size_t>(n, static_cast<std::size_t>(options_.submap_keyframes));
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
                                        bool loop, std::vector<core::ElementId> elements) {
  // The ICP covariance is of (x, y, theta) of T_l0_l1 in the l0 frame; the
  // between factor's error is a right perturbation of the measurement, so
  // rotate the translation block into the measurement's frame first.
  Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
  J.topLeftCorner<2, 2>() = T_l0_l1.rotationMatrix().transpose();
  Eigen::Matrix3d cov = options_.covariance_scale * (J * covariance * J.transpose());
  cov(0, 0) += options_.min_sigma_xy * options_.min_sigma_xy;
  cov(1, 1) += options_.min_sigma_xy * options_.min_sigma_xy;
  cov(2, 2) += options_.min_sigma_theta * options_.min_sigma_theta;
  // z_base = A T B^-1 (A, B the extrinsics); A T Exp(d) B^-1 = z_base Exp(Ad_B d).
  const Pose2 z = from.T_base_laser * T_l0_l1 * to.T_base_laser.inverse();
  const Eigen::Matrix3d Ad = adjoint(to.T_base_laser);
  cov = Ad * cov * Ad.transpose();
  cov = 0.5 * (cov + cov.transpose());
  auto noise = core::NoiseModel::fromCovariance(cov);
  if (!noise.ok()) return Status::Error("scan_matcher_2d '" + name_ + "': " + noise.error());
  auto factor = std::make_shared<core::BetweenPose2Factor>(
      from.key, to.key, z, *noise, loop ? options_.loop_kernel : core::RobustKernel());
  core::FactorMetadata meta;
  meta.plugin = name_;
  meta.time = core::TimeRange::between(from.stamp, to.stamp);
  meta.source_elements = std::move(elements);
  meta.loop_closure = loop;
  return mapper_->addFactor(factor, meta);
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

void ScanMatcher2dPlugin::searchLoops(std::size_t index) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::shared_ptr<const Keyframe>> kfs;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    kfs.assign(keyframes_.begin(), keyframes_.begin() + static_cast<std::ptrdiff_t>(index + 1));
  }
  const Keyframe& cur = *kfs[index];
  const auto estimateOf = [&](const Keyframe& kf) -> std::optional<Pose2> {
    auto v = mapper_->estimate(kf.key);
    if (!v || v->type().kind != core::VariableKind::kPose2) return std::nullopt;
    return v->pose2() * kf.T_base_laser;  // T_world_laser
  };
  const std::optional<Pose2> cur_world = estimateOf(cur);
  if (!cur_world) return;

  // Candidates: far enough back along the path and in time, near in space.
  std::vector<std::pair<double, std::size_t>> near;
  for (std::size_t j = 0; j < index; ++j) {
    const Keyframe& kf = *kfs[j];
    if (cur.path - kf.path < options_.loop_min_path_gap) break;  // path grows with j
    if (core::secondsBetween(kf.stamp, cur.stamp) < options_.loop_min_time_gap) continue;
    const std::optional<Pose2> w = estimateOf(kf);
    if (!w) continue;
    const double d = (w->translation() - cur_world->translation()).norm();
    if (d <= options_.loop_search_radius) near.emplace_back(d, j);
  }
  std::sort(near.begin(), near.end());
  std::vector<std::size_t> chosen;
  for (const auto& [d, j] : near) {
    if (static_cast<int>(chosen.size()) >= options_.loop_max_candidates) break;
    bool close_to_chosen = false;
    for (std::size_t c : chosen) {
      close_to_chosen = close_to_chosen ||
                        (j > c ? j - c : c - j) <= static_cast<std::size_t>(options_.loop_submap_keyframes);
    }
    if (!close_to_chosen) chosen.push_back(j);
  }

  std::size_t accepted = 0, rejected = 0;
  for (std::size_t j : chosen) {
    const Keyframe& cand = *kfs[j];
    // Submap around the candidate, in its laser frame, from the front end's chain.
    const std::size_t k = static_cast<std::size_t>(options_.loop_submap_keyframes);
    const std::size_t lo = j >= k ? j - k : 0;
    const std::size_t hi = std::min(index - 1, j + k);
    const Pose2 inv = cand.local.inverse();
    scan2d::Points submap;
    for (std::size_t i = lo; i <= hi; ++i) {
      if (cur.path - kfs[i]->path < options_.loop_min_path_gap) continue;
      const Pose2 T = inv * kfs[i]->local;
      for (const Eigen::Vector2d& p : kfs[i]->points) submap.push_back(T * p);
    }
    submap = scan2d::voxelDownsample(submap, options_.voxel);
    const std::optional<Pose2> cand_world = estimateOf(cand);
    if (!cand_world) continue;
    const Pose2 guess = cand_world->between(*cur_world);
    // A local search first (cheap: the map is usually consistent near a
    // recent loop), the full loop window only for the closest candidate.
    const scan2d::CorrelativeGrid grid(submap, options_.loop_search,
                                       options_.loop_search.linear_window);
    const scan2d::CorrelativeOptions& full = options_.loop_search;
    scan2d::CorrelativeResult cr =
        scan2d::correlativeSearch(grid, cur.points, guess, options_.loop_local_linear_window,
                                  options_.loop_local_angular_window);
    if ((!cr.ok || cr.score < options_.loop_min_score) && j == chosen.front()) {
      cr = scan2d::correlativeSearch(grid, cur.points, guess, full.linear_window,
                                     full.angular_window);
    }
    if (!cr.ok || cr.score < options_.loop_min_score) {
      ++rejected;
      continue;
    }
    const scan2d::ReferenceCloud ref(std::move(submap), options_.normal_radius);
    const scan2d::MatchResult m = scan2d::icpPointToLine(ref, cur.points, cr.T_ref_src, options_.icp);
    if (!m.ok || m.degenerate || m.inlier_fraction < options_.loop_min_inlier_fraction) {
      ++rejected;
      continue;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(m.covariance.topLeftCorner<2, 2>());
    if (std::sqrt(std::max(0.0, es.eigenvalues()(1))) > options_.loop_max_sigma_xy) {
      ++rejected;
      continue;
    }
    if (addRelative(cand, cur, m.T_ref_src, m.covariance, true, {cand.element, cur.element})) {
      ++accepted;
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.loop_candidates += chosen.size();
  stats_.loops_accepted += accepted;
  stats_.loops_rejected += rejected;
  stats_.loop_time_s += seconds(t0);
}

void ScanMatcher2dPlugin::flush() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!worker_.joinable()) return;
  idle_.wait(lock, [this] { return jobs_.empty() && !busy_; });
}

void ScanMatcher2dPlugin::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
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
  return stats_;
}

Result<ScanMatcher2dOptions> ScanMatcher2dPlugin::optionsFrom(const core::ParameterMap& p) {
  ScanMatcher2dOptions o;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Each number with its range in the parameter's unit: lo < v (lo <= v when
  // closed) and v <= hi; errors name the key and its line.
  struct Number {
    const char* key;
    double* target;
    double scale;  // parameter unit -> option unit
    double lo, hi;
    bool closed;
  };
  const Number numbers[] = {
      {"min_range", &o.min_range, 1.0, 0.0, kInf, true},
      {"max_range", &o.max_range, 1.0, 0.0, kInf, false},
      {"voxel", &o.voxel, 1.0, 0.0, 10.0, true},
      {"normal_radius", &o.normal_radius, 1.0, 0.0, 10.0, false},
      {"keyframe_distance", &o.keyframe_distance, 1.0, 0.0, kInf, true},
      {"keyframe_angle_deg", &o.keyframe_angle, kDeg, 0.0, 360.0, true},
      {"search_linear_window", &o.tracking_search.linear_window, 1.0, 0.0, 100.0, true},
      {"search_angular_window_deg", &o.tracking_search.angular_window, kDeg, 0.0, 180.0, true},
      {"search_resolution", &o.tracking_search.resolution, 1.0, 0.0, 10.0, false},
      {"search_sigma", &o.tracking_search.sigma, 1.0, 0.0, 10.0, false},
      {"correlative_inlier_fraction", &o.correlative_inlier_fraction, 1.0, 0.0, 1.0, true},
      {"icp_max_correspondence_distance", &o.icp.max_correspondence_distance, 1.0, 0.0, 20.0, false},
      {"icp_min_correspondence_distance", &o.icp.min_correspondence_distance, 1.0, 0.0, 20.0, false},
      {"icp_trim_fraction", &o.icp.trim_fraction, 1.0, 0.0, 1.0, false},
      {"icp_residual_sigma_floor", &o.icp.residual_sigma_floor, 1.0, 0.0, 10.0, false},
      {"covariance_scale", &o.covariance_scale, 1.0, 0.0, 1e6, false},
      {"min_sigma_xy", &o.min_sigma_xy, 1.0, 0.0, 100.0, false},
      {"min_sigma_theta_deg", &o.min_sigma_theta, kDeg, 0.0, 180.0, false},
      {"loop_search_radius", &o.loop_search_radius, 1.0, 0.0, 1e6, false},
      {"loop_min_path_gap", &o.loop_min_path_gap, 1.0, 0.0, kInf, true},
      {"loop_min_time_gap", &o.loop_min_time_gap, 1.0, 0.0, kInf, true},
      {"loop_linear_window", &o.loop_search.linear_window, 1.0, 0.0, 100.0, true},
      {"loop_angular_window_deg", &o.loop_search.angular_window, kDeg, 0.0, 180.0, true},
      {"loop_resolution", &o.loop_search.resolution, 1.0, 0.0, 10.0, false},
      {"loop_local_linear_window", &o.loop_local_linear_window, 1.0, 0.0, 100.0, true},
      {"loop_local_angular_window_deg", &o.loop_local_angular_window, kDeg, 0.0, 180.0, true},
      {"loop_min_score", &o.loop_min_score, 1.0, 0.0, 1.0, true},
      {"loop_min_inlier_fraction", &o.loop_min_inlier_fraction, 1.0, 0.0, 1.0, true},
      {"loop_max_sigma_xy", &o.loop_max_sigma_xy, 1.0, 0.0, 1e6, false},
  };
  struct Integer {
    const char* key;
    int* target;
    int min;
  };
  const Integer integers[] = {{"submap_keyframes", &o.submap_keyframes, 1},
                              {"icp_max_iterations", &o.icp.max_iterations, 1},
                              {"loop_max_candidates", &o.loop_max_candidates, 1},
                              {"loop_submap_keyframes", &o.loop_submap_keyframes, 0},
                              {"loop_max_queue", &o.loop_max_queue, 0}};
  struct Flag {
    const char* key;
    bool* target;
  };
  const Flag flags[] = {{"correlative", &o.correlative},
                        {"correlative_always", &o.correlative_always},
                        {"loop_closure", &o.loop_closure},
                        {"loop_thread", &o.loop_thread}};
  std::vector<std::string> known{"sensors", "loop_kernel"};
  for (const Number& n : numbers) known.emplace_back(n.key);
  for (const Integer& n : integers) known.emplace_back(n.key);
  for (const Flag& n : flags) known.emplace_back(n.key);
  if (Status s = p.checkKnownKeys(known); !s) return s;

  auto sensors = p.getString("sensors", "");
  if (!sensors.ok()) return sensors.status();
  o.sensors = detail::splitList(*sensors);
  for (const Number& n : numbers) {
    auto v = detail::getDoubleInRange(p, n.key, *n.target / n.scale, n.lo, n.hi, n.closed);
    if (!v.ok()) return v.status();
    *n.target = *v * n.scale;
  }
  for (const Integer& n : integers) {
    auto v = p.getInt(n.key, *n.target);
    if (!v.ok()) return v.status();
    if (*v < n.min || *v > 1000000) {
      return Status::Error(p.describeKey(n.key) + ": " + std::to_string(*v) +
                           " is out of range [" + std::to_string(n.min) + ", 1000000]");
    }
    *n.target = static_cast<int>(*v);
  }
  for (const Flag& n : flags) {
    auto v = p.getBool(n.key, *n.target);
    if (!v.ok()) return v.status();
    *n.target = *v;
  }
  // The checks that involve two keys.
  if (!(o.max_range > o.min_range)) {
    return Status::Error(p.describeKey("max_range") + ": must exceed min_range (" +
                         std::to_string(o.min_range) + " m)");
  }
  if (o.icp.max_correspondence_distance < o.icp.min_correspondence_distance) {
    return Status::Error(p.describeKey("icp_max_correspondence_distance") +
                         ": must be at least icp_min_correspondence_distance");
  }
  if (o.icp.max_correspondence_distance > 2.0 * std::max(o.normal_radius, 0.05)) {
    return Status::Error(p.describeKey("icp_max_correspondence_distance") +
                         ": at most 2 x normal_radius (" + std::to_string(o.normal_radius) +
                         " m), the reach of the neighbour search");
  }
  auto kernel = p.getString("loop_kernel", "cauchy:1");
  if (!kernel.ok()) return kernel.status();
  auto k = core::RobustKernel::parse(*kernel);
  if (!k.ok()) return Status::Error(p.describeKey("loop_kernel") + ": " + k.error());
  o.loop_kernel = *k;
  if (Status s = o.validate(); !s) return s;
  return o;
}

Status registerScanMatcher2dPlugin(core::PluginRegistry& registry) {
  return registry.registerMeasurementPlugin("scan_matcher_2d", detail::factoryOf<core::MeasurementPlugin, ScanMatcher2dPlugin>());
}

}  // namespace omnimapper::plugins
