#include "omnimapper/plugins/rgbd_odometry.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/mapper/mapper_context.h"
#include "omnimapper/core/math/so3.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "plugin_registration.h"
#include "stage_clock.h"

namespace omnimapper::plugins {

using core::Pose3;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

namespace {

bool depthAt(const core::Image& d, int u, int v, double* z) {
  const float value = d.depth[static_cast<std::size_t>(v) * d.width + static_cast<std::size_t>(u)];
  if (!std::isfinite(value) || value <= 0.0f) return false;
  *z = value;
  return true;
}

Eigen::Matrix3d hat(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

}  // namespace

Status RgbdOdometryOptions::validate() const {
  if (sensors.empty()) return Status::Error("rgbd_odometry: no RGB-D sensor given (sensors)");
  if (Status s = RgbdOdometryPlugin::schema().check(*this); !s) return s;
  if (!(max_depth > min_depth))
    return Status::Error("rgbd_odometry: need 0 < min_depth < max_depth");
  return Status::Ok();
}

// ---- keyframe and alignment ---------------------------------------------------

bool DepthKeyframe::sample(double u, double v, double* value, double* gu, double* gv) const {
  if (!(u >= 1.0 && v >= 1.0 && u < width_ - 2 && v < height_ - 2)) return false;
  const int u0 = static_cast<int>(u), v0 = static_cast<int>(v);
  const double a = u - u0, b = v - v0;
  const std::size_t i = static_cast<std::size_t>(v0) * width_ + u0;
  const std::size_t w = static_cast<std::size_t>(width_);
  const auto bil = [&](const std::vector<float>& img) {
    return (1 - a) * (1 - b) * img[i] + a * (1 - b) * img[i + 1] + (1 - a) * b * img[i + w] +
           a * b * img[i + w + 1];
  };
  *value = bil(grey_);
  *gu = bil(grad_u_);
  *gv = bil(grad_v_);
  return true;
}

std::size_t DepthKeyframe::numValid() const {
  std::size_t n = 0;
  for (unsigned char v : valid_) n += v;
  return n;
}

DepthKeyframe::DepthKeyframe(const core::Image& depth, const core::Image& color,
                             const core::CameraIntrinsics& k, const RgbdOdometryOptions& o)
    : k_(k), stride_(o.stride) {
  const int w = static_cast<int>(depth.width), h = static_cast<int>(depth.height);
  gw_ = (w + stride_ - 1) / stride_;
  gh_ = (h + stride_ - 1) / stride_;
  const std::size_t n = static_cast<std::size_t>(gw_) * gh_;
  vertices_.assign(n, Eigen::Vector3d::Zero());
  normals_.assign(n, Eigen::Vector3d::Zero());
  valid_.assign(n, 0);
  std::vector<unsigned char>& has_vertex = has_vertex_;
  has_vertex.assign(n, 0);
  for (int gv = 0; gv < gh_; ++gv) {
    for (int gu = 0; gu < gw_; ++gu) {
      const int u = gu * stride_, v = gv * stride_;
      double z = 0.0;
      if (!depthAt(depth, u, v, &z) || z < o.min_depth || z > o.max_depth) continue;
      const std::size_t i = static_cast<std::size_t>(gv) * gw_ + gu;
      vertices_[i] = Eigen::Vector3d((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z);
      has_vertex[i] = 1;
    }
  }
  // Grey image (Rec. 601 luma, 0..1) and central-difference gradients.
  if (o.photometric_sigma > 0.0 && color.format == core::Image::Format::kRgb8 &&
      color.width == depth.width && color.height == depth.height && color.width > 2) {
    width_ = w;
    height_ = h;
    grey_.resize(static_cast<std::size_t>(w) * h);
    for (std::size_t i = 0; i < grey_.size(); ++i) {
      const std::uint8_t* c = &color.bytes[3 * i];
      grey_[i] = (0.299f * c[0] + 0.587f * c[1] + 0.114f * c[2]) / 255.0f;
    }
    grad_u_.assign(grey_.size(), 0.0f);
    grad_v_.assign(grey_.size(), 0.0f);
    for (int v = 1; v + 1 < h; ++v) {
      for (int u = 1; u + 1 < w; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        grad_u_[i] = 0.5f * (grey_[i + 1] - grey_[i - 1]);
        grad_v_[i] = 0.5f * (grey_[i + static_cast<std::size_t>(w)] -
                             grey_[i - static_cast<std::size_t>(w)]);
      }
    }
    vertex_grey_.assign(n, 0.0f);
    for (int gv = 0; gv < gh_; ++gv) {
      for (int gu = 0; gu < gw_; ++gu) {
        const std::size_t i = static_cast<std::size_t>(gv) * gw_ + gu;
        vertex_grey_[i] = grey_[static_cast<std::size_t>(gv * stride_) * w + gu * stride_];
      }
    }
  }
  // Normals from the right and lower grid neighbours (KinectFusion eq. 2),
  // skipped across depth discontinuities, oriented towards the camera.
  for (int gv = 0; gv + 1 < gh_; ++gv) {
    for (int gu = 0; gu + 1 < gw_; ++gu) {
      const std::size_t i = static_cast<std::size_t>(gv) * gw_ + gu;
      const std::size_t r = i + 1, d = i + static_cast<std::size_t>(gw_);
      if (!has_vertex[i] || !has_vertex[r] || !has_vertex[d]) continue;
      const Eigen::Vector3d& p = vertices_[i];
      const double jump = 0.05 * p.z();
      if (std::abs(vertices_[r].z() - p.z()) > jump || std::abs(vertices_[d].z() - p.z()) > jump) {
        continue;
      }
      Eigen::Vector3d nrm = (vertices_[r] - p).cross(vertices_[d] - p);
      if (!(nrm.norm() > 0.0)) continue;
      nrm.normalize();
      if (nrm.dot(p) > 0.0) nrm = -nrm;
      normals_[i] = nrm;
      valid_[i] = 1;
    }
  }
}

namespace {

// The Gauss-Newton step with the directions the data barely constrain
// (eigenvalue below degeneracy_ratio of the largest; a corridor of two walls
// leaves one, a single wall three) held at the current estimate instead of
// drifting on noise.
Vector6d truncatedStep(const Matrix6d& H, const Vector6d& g, double degeneracy_ratio) {
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(H);
  const double keep = degeneracy_ratio * es.eigenvalues()(5);
  Vector6d xi = Vector6d::Zero();
  for (int k = 0; k < 6; ++k) {
    const double l = es.eigenvalues()(k);
    if (l > keep) xi -= (es.eigenvectors().col(k).dot(g) / l) * es.eigenvectors().col(k);
  }
  return xi;
}

// sigma2 H^-1, with degenerate directions (eigenvalue at or below
// degeneracy_ratio of the largest) given a tiny floored eigenvalue, i.e. a
// huge variance, rather than a confident value.
Matrix6d truncatedCovariance(const Matrix6d& H, double sigma2, double degeneracy_ratio,
                             bool* degenerate) {
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(H);
  const Vector6d ev = es.eigenvalues();
  const double threshold = degeneracy_ratio * ev(5);
  const double floor = std::max(ev(5) * 1e-12, 1e-12);
  *degenerate = !(ev(0) > threshold);
  Vector6d inv;
  for (int k = 0; k < 6; ++k) inv(k) = 1.0 / (ev(k) > threshold ? ev(k) : floor);
  Matrix6d cov = sigma2 * es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
  return 0.5 * (cov + cov.transpose());
}

}  // namespace

void DepthKeyframe::addGeometricTerms(const DepthKeyframe& source, const Pose3& X,
                                      const RgbdOdometryOptions& o, NormalEquations* ne) const {
  const double cos_max = std::cos(o.max_normal_angle);
  const Eigen::Matrix3d R = X.rotationMatrix();
  for (std::size_t k = 0; k < source.vertices_.size(); ++k) {
    if (!source.valid_[k]) continue;
    const Eigen::Vector3d& ps = source.vertices_[k];
    const Eigen::Vector3d p = X * ps;
    if (p.z() <= 0.0) continue;
    // Projective association (KinectFusion): the keyframe vertex at the
    // pixel the source point projects to, no search.
    const int gu = static_cast<int>(std::lround((k_.fx * p.x() / p.z() + k_.cx) / stride_));
    const int gv = static_cast<int>(std::lround((k_.fy * p.y() / p.z() + k_.cy) / stride_));
    if (gu < 0 || gv < 0 || gu >= gw_ || gv >= gh_) continue;
    const std::size_t i = static_cast<std::size_t>(gv) * gw_ + gu;
    if (!valid_[i]) continue;
    const Eigen::Vector3d& q = vertices_[i];
    const Eigen::Vector3d& n = normals_[i];
    if ((p - q).norm() > o.max_correspondence_distance) continue;
    // KinectFusion's compatibility test: the two surfaces' normals agree.
    if (n.dot(R * source.normals_[k]) < cos_max) continue;
    const double r = n.dot(p - q);
    // Right perturbation X Exp(xi), xi = (rho, phi):
    // dp/drho = R, dp/dphi = -R [ps]x.
    Vector6d J;
    J.head<3>() = R.transpose() * n;
    J.tail<3>() = (-R * hat(ps)).transpose() * n;
    const double a = std::abs(r);
    const double w = a <= o.huber ? 1.0 : o.huber / a;  // Huber IRLS weight
    const double wg = w / (o.geometric_sigma * o.geometric_sigma);
    ne->H += wg * J * J.transpose();
    ne->g += wg * r * J;
    ne->sse += r * r;
    ++ne->used;
  }
}

void DepthKeyframe::addPhotometricTerms(const DepthKeyframe& source, const Pose3& X,
                                        const RgbdOdometryOptions& o, NormalEquations* ne) const {
  // Photometric residuals I_ref(pi(X ps)) - I_src(ps) (Kerl et al. 2013,
  // eq. 4), for every source vertex with depth, in reference pixels.
  if (grey_.empty() || source.vertex_grey_.empty()) return;
  const Eigen::Matrix3d R = X.rotationMatrix();
  const double wp0 = 1.0 / (o.photometric_sigma * o.photometric_sigma);
  const double huber_p = 2.0 * o.photometric_sigma;
  for (std::size_t k = 0; k < source.vertices_.size(); ++k) {
    if (!source.has_vertex_[k]) continue;
    const Eigen::Vector3d& ps = source.vertices_[k];
    const Eigen::Vector3d p = X * ps;
    if (p.z() <= o.min_depth) continue;
    const double iz = 1.0 / p.z();
    const double u = k_.fx * p.x() * iz + k_.cx, v = k_.fy * p.y() * iz + k_.cy;
    double value = 0.0, gu = 0.0, gv = 0.0;
    if (!sample(u, v, &value, &gu, &gv)) continue;
    const double e = value - source.vertex_grey_[k];
    Eigen::Matrix<double, 1, 3> dpi;  // d(intensity)/dp = grad * d(pixel)/dp
    dpi << gu * k_.fx * iz, gv * k_.fy * iz, -(gu * k_.fx * p.x() + gv * k_.fy * p.y()) * iz * iz;
    Vector6d J;
    J.head<3>() = (dpi * R).transpose();
    J.tail<3>() = (dpi * (-R * hat(ps))).transpose();
    const double a = std::abs(e);
    const double w = (a <= huber_p ? 1.0 : huber_p / a) * wp0;
    ne->H += w * J * J.transpose();
    ne->g += w * e * J;
  }
}

DepthKeyframe::NormalEquations DepthKeyframe::linearise(const DepthKeyframe& source, const Pose3& X,
                                                        const RgbdOdometryOptions& o) const {
  NormalEquations ne;
  addGeometricTerms(source, X, o, &ne);
  addPhotometricTerms(source, X, o, &ne);
  return ne;
}

DepthAlignment DepthKeyframe::align(const DepthKeyframe& source, const Pose3& guess,
                                    const RgbdOdometryOptions& o) const {
  DepthAlignment out;
  out.T_ref_src = guess;
  const std::size_t n_source = source.numValid();
  if (n_source < 50) {
    out.failure = "only " + std::to_string(n_source) + " valid depth points with a normal";
    return out;
  }
  Pose3 T = guess;
  for (int it = 0; it < o.max_iterations; ++it) {
    const NormalEquations ne = linearise(source, T, o);
    out.iterations = it + 1;
    if (ne.used < 50) {
      out.failure = "only " + std::to_string(ne.used) + " correspondences";
      return out;
    }
    const Vector6d xi = truncatedStep(ne.H, ne.g, o.degeneracy_ratio);
    T = T * Pose3::Exp(xi);
    if (xi.head<3>().norm() < 1e-6 && xi.tail<3>().norm() < 1e-6) break;
  }
  const NormalEquations ne = linearise(source, T, o);
  out.overlap = static_cast<double>(ne.used) / static_cast<double>(n_source);
  if (ne.used < 50) {
    out.failure = "only " + std::to_string(ne.used) + " correspondences at the solution";
    return out;
  }
  out.rms = std::sqrt(ne.sse / static_cast<double>(ne.used));
  // H is weighted by 1 / geometric_sigma^2 (and the photometric weights), so
  // its inverse is already a covariance at that noise level; rescale to the
  // measured point-to-plane residual (floored).
  const double sigma2 = std::max(ne.sse / std::max<double>(1.0, static_cast<double>(ne.used) - 6.0),
                                 o.residual_sigma_floor * o.residual_sigma_floor) /
                        (o.geometric_sigma * o.geometric_sigma);
  out.covariance = truncatedCovariance(ne.H, sigma2, o.degeneracy_ratio, &out.degenerate);
  out.T_ref_src = T;
  out.ok = true;
  return out;
}

// ---- plugin ---------------------------------------------------------------------

Result<std::unique_ptr<RgbdOdometryPlugin>> RgbdOdometryPlugin::create(
    std::string name, const RgbdOdometryOptions& options) {
  if (Status s = options.validate(); !s) return s;
  return std::unique_ptr<RgbdOdometryPlugin>(new RgbdOdometryPlugin(std::move(name), options));
}

Status RgbdOdometryPlugin::start(core::MapperContext& context) {
  return startIn(3, "rgbd_odometry", context);
}

Result<core::NoiseModel> RgbdOdometryPlugin::betweenNoise(Matrix6d cov, const Pose3& T_bc,
                                                          double min_sigma_t,
                                                          double min_sigma_r) const {
  // Right-perturbation covariance -> the BetweenPose3 error (t, vec(q)):
  // vec(q) is half the rotation vector, so its block is a quarter.
  cov.diagonal().head<3>().array() += min_sigma_t * min_sigma_t;
  cov.diagonal().tail<3>().array() += min_sigma_r * min_sigma_r;
  Matrix6d S = Matrix6d::Identity();
  S.bottomRightCorner<3, 3>() *= 0.5;
  // Camera to base: z_base = T_bc z T_bc^-1, and a right perturbation of z
  // becomes Ad(T_bc) of it.
  const Matrix6d Ad = T_bc.Adjoint();
  cov = S * (Ad * cov * Ad.transpose()) * S;
  cov = 0.5 * (cov + cov.transpose());
  auto noise = core::NoiseModel::fromCovariance(cov);
  if (!noise.ok()) return Status::Error("rgbd_odometry '" + name_ + "': " + noise.error());
  return noise;
}

Result<std::shared_ptr<const core::RgbdFrame>> RgbdOdometryPlugin::checkedFrame(
    const core::Element& e) const {
  auto frame = e.rawAs<core::RgbdFrame>();
  if (!frame || frame->depth.format != core::Image::Format::kDepth32f || frame->depth.width == 0 ||
      frame->depth.depth.size() !=
          static_cast<std::size_t>(frame->depth.width) * frame->depth.height) {
    return Status::Error("rgbd_odometry '" + name_ + "': element " + detail::locationOf(e) +
                         " of sensor '" + e.sensor + "' is not an RGB-D frame with depth");
  }
  if (frame->intrinsics.fx <= 0.0 || frame->intrinsics.fy <= 0.0) {
    return Status::Error("rgbd_odometry '" + name_ + "': element " + detail::locationOf(e) +
                         " has no camera intrinsics (fx, fy <= 0)");
  }
  return frame;
}

Result<Pose3> RgbdOdometryPlugin::baseFromCamera(const core::Element& e) const {
  if (!context_->sensorFrames().contains(e.sensor)) return Pose3();
  auto T = context_->sensorFrames().T_base_sensor3(e.sensor, e.stamp);
  if (!T.ok()) return Status::Error("rgbd_odometry '" + name_ + "': " + T.error());
  return *T;
}

void RgbdOdometryPlugin::startKeyframe(std::shared_ptr<const DepthKeyframe> keyframe, core::Key key,
                                       const core::Element& e) {
  keyframe_ = std::move(keyframe);
  keyframe_key_ = key;
  keyframe_stamp_ = e.stamp;
  keyframe_element_ = e.id;
  T_kf_last_ = Pose3();
  ++keyframes_;
}

// The alignment is T_kf_cur in the camera frame; the factor relates base
// frames: z = T_bc T_kf_cur T_bc^-1, with the covariance moved alike.
Status RgbdOdometryPlugin::addOdometryFactor(const DepthAlignment& a, const Pose3& T_bc,
                                             core::Key key, const core::Element& e) {
  auto noise =
      betweenNoise(a.covariance, T_bc, options_.min_sigma_translation, options_.min_sigma_rotation);
  if (!noise.ok()) return noise.status();
  core::FactorMetadata meta;
  meta.plugin = name_;
  meta.time = core::TimeRange::between(keyframe_stamp_, e.stamp);
  meta.source_elements = {keyframe_element_, e.id};
  const Pose3 z = T_bc * a.T_ref_src * T_bc.inverse();
  return context_->addFactor(
      std::make_shared<core::BetweenPose3Factor>(*keyframe_key_, key, z, *noise), meta);
}

Status RgbdOdometryPlugin::process(const core::Element& e) {
  if (context_ == nullptr) return Status::Error("rgbd_odometry: process() before start()");
  auto checked = checkedFrame(e);
  if (!checked.ok()) return checked.status();
  const core::RgbdFrame& frame = **checked;
  auto T_base_camera = baseFromCamera(e);
  if (!T_base_camera.ok()) return T_base_camera.status();
  const Pose3 T_bc = *T_base_camera;
  detail::StageClock clock;
  ++frames_;
  auto current =
      std::make_shared<const DepthKeyframe>(frame.depth, frame.color, frame.intrinsics, options_);
  const double gap_s = keyframe_ ? core::secondsBetween(last_stamp_, e.stamp) : 0.0;
  const bool gap = gap_s > options_.max_frame_gap;
  last_stamp_ = e.stamp;
  if (!keyframe_) {
    const core::Key key = context_->getSymbolAtTime(e.stamp);
    startKeyframe(std::move(current), key, e);
    odometry_s_ += clock.lap();
    return closeLoops(e, frame, key, T_bc);
  }
  const Pose3 guess = T_kf_last_ * last_step_;
  DepthAlignment a;
  if (gap) {
    a.failure = "frame gap of " + core::formatNumber(gap_s) + " s > max_frame_gap";
  } else {
    a = keyframe_->align(*current, guess, options_);
    if (!a.ok) ++failures_;
  }
  const Pose3 T_kf_cur = a.ok ? a.T_ref_src : guess;
  // After a gap the last motion says nothing about the next one; after a
  // failed alignment the constant-velocity guess is kept.
  last_step_ = gap ? Pose3() : T_kf_last_.between(T_kf_cur);
  T_kf_last_ = T_kf_cur;
  const double angle = 2.0 * std::acos(std::min(1.0, std::abs(T_kf_cur.rotation().w())));
  const bool moved = T_kf_cur.translation().norm() >= options_.keyframe_distance ||
                     angle >= options_.keyframe_angle || !a.ok || a.overlap < options_.min_overlap;
  if (!moved) {
    odometry_s_ += clock.lap();
    return Status::Ok();
  }

  const core::Key key = context_->getSymbolAtTime(e.stamp);
  detail::logger("plugin." + name_)
      ->debug("{}: keyframe at {} s: {}, overlap {:.3f}, rms {:.4f} m, {} iterations", name_,
              e.stamp.toString(), a.ok ? "aligned" : a.failure, a.overlap, a.rms, a.iterations);
  if (a.ok) {
    if (Status s = addOdometryFactor(a, T_bc, key, e); !s) return s;
  } else {
    ++tracking_lost_;
    detail::logger("plugin." + name_)
        ->warn("{}: tracking lost at {} ({}); frame {} starts a keyframe without odometry", name_,
               detail::locationOf(e), a.failure, e.stamp.toString());
  }
  startKeyframe(std::move(current), key, e);
  odometry_s_ += clock.lap();
  return closeLoops(e, frame, key, T_bc);
}

Status RgbdOdometryPlugin::closeLoops(const core::Element& e, const core::RgbdFrame& frame,
                                      core::Key key, const Pose3& T_bc) {
  if (options_.attach_keyframes) {
    if (Status s = context_->attachSensorData(key, e.sensor, e.raw); !s) return s;
  }
  if (!options_.loop.enabled) return Status::Ok();
  detail::StageClock clock;
  // The loop data of this keyframe: ORB features and a depth-only keyframe
  // (7-Scenes' colour is not registered to depth, and across the viewpoint
  // change of a loop the photometric term helps less than it costs).
  RgbdOdometryOptions geometric = options_;
  geometric.photometric_sigma = 0.0;
  Place place{key, e.stamp, e.id,
              extractPlaceFeatures(frame, options_.loop.orb_features, options_.min_depth,
                                   options_.max_depth),
              std::make_shared<const DepthKeyframe>(frame.depth, core::Image(), frame.intrinsics,
                                                    geometric)};
  // Candidates: keyframes at least min_time_gap older, by ORB match count.
  std::vector<std::pair<int, std::size_t>> scored;
  for (std::size_t i = 0; i < places_.size(); ++i) {
    if (core::secondsBetween(places_[i].stamp, e.stamp) < options_.loop.min_time_gap) continue;
    const int n = static_cast<int>(
        matchFeatures(places_[i].features, place.features, options_.loop.ratio).size());
    if (n >= options_.loop.min_matches) scored.emplace_back(n, i);
  }
  std::sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  if (scored.size() > static_cast<std::size_t>(options_.loop.max_candidates)) {
    scored.resize(static_cast<std::size_t>(options_.loop.max_candidates));
  }
  auto log = detail::logger("plugin." + name_);
  Status status = Status::Ok();
  for (const auto& [n, i] : scored) {
    const Place& old = places_[i];
    ++loop_candidates_;
    const LoopVerification v = verifyLoop(old.features, *old.depth, place.features, *place.depth,
                                          frame.intrinsics, options_.loop, geometric);
    if (!v.ok) {
      log->debug("{}: loop {} -> {} rejected: {}", name_, old.stamp.toString(), e.stamp.toString(),
                 v.failure);
      continue;
    }
    auto noise = betweenNoise(v.covariance, T_bc, options_.loop.min_sigma_translation,
                              options_.loop.min_sigma_rotation);
    if (!noise.ok()) {
      status = noise.status();
      break;
    }
    core::FactorMetadata meta;
    meta.plugin = name_;
    meta.time = core::TimeRange::between(old.stamp, e.stamp);
    meta.source_elements = {old.element, e.id};
    meta.loop_closure = true;
    const Pose3 z = T_bc * v.T_ref_query * T_bc.inverse();
    status = context_->addFactor(
        std::make_shared<core::BetweenPose3Factor>(old.key, key, z, *noise, options_.loop.robust),
        meta);
    if (!status) break;
    ++loops_;
    log->info("{}: loop {} s -> {} s: {} matches, {} PnP inliers, overlap {:.2f}, rms {:.4f} m",
              name_, old.stamp.toString(), e.stamp.toString(), v.matches, v.inliers, v.overlap,
              v.rms);
    break;  // one verified loop per keyframe: the best-scored one
  }
  places_.push_back(std::move(place));
  loop_s_ += clock.lap();
  return status;
}

void RgbdOdometryPlugin::stop() {
  if (frames_ == 0) return;
  auto log = detail::logger("plugin." + name_);
  log->info(
      "{}: {} frames, {} keyframes, {} failed alignments, tracking lost {} times, {} loop "
      "candidates, {} loops; CPU ms per frame: odometry {:.2f}; per keyframe: loop search {:.2f}",
      name_, frames_, keyframes_, failures_, tracking_lost_, loop_candidates_, loops_,
      1e3 * odometry_s_ / static_cast<double>(frames_),
      keyframes_ ? 1e3 * loop_s_ / static_cast<double>(keyframes_) : 0.0);
}

namespace {

using OdoSchema = core::ParamSchema<RgbdOdometryOptions>;

// Frame-to-keyframe alignment, keyframe selection and the odometry noise.
void addOdometryParams(OdoSchema& s) {
  using O = RgbdOdometryOptions;
  using R = core::ParamRange;
  s.names("sensors", &O::sensors, "RGB-D sensor ids (reserved: set from `sensors`)");
  s.integer("stride", &O::stride, 1, 1000, "grid step of the points and normals, pixels");
  s.real("min_depth", &O::min_depth, R::above(0.0), "m", "nearest depth used");
  s.real("max_depth", &O::max_depth, R::above(0.0), "m", "farthest depth used; > `min_depth`");
  s.integer("max_iterations", &O::max_iterations, 1, 1000, "Gauss-Newton iterations per frame");
  s.real("max_correspondence_distance", &O::max_correspondence_distance, R::openLow(0.0, 10.0), "m",
         "point-to-plane gate");
  s.angleDeg("max_normal_angle_deg", &O::max_normal_angle, R::openLow(0.0, 90.0),
             "normal compatibility");
  s.real("huber", &O::huber, R::openLow(0.0, 10.0), "m",
         "Huber threshold of the point-to-plane residual");
  s.real("geometric_sigma", &O::geometric_sigma, R::openLow(0.0, 10.0), "m",
         "weight of the point-to-plane residuals");
  s.real("photometric_sigma", &O::photometric_sigma, R::closed(0.0, 1.0), "grey (0..1)",
         "weight of the photometric residuals; 0: depth only");
  s.real("degeneracy_ratio", &O::degeneracy_ratio, R::openLow(0.0, 1.0), "",
         "eigenvalue ratio below which a direction is unconstrained");
  s.real("keyframe_distance", &O::keyframe_distance, R::atLeast(0.0), "m",
         "new keyframe after this translation");
  s.angleDeg("keyframe_angle_deg", &O::keyframe_angle, R::closed(0.0, 360.0), "or this rotation");
  s.real("min_overlap", &O::min_overlap, R::closed(0.0, 1.0), "fraction",
         "or when fewer points overlap");
  s.real("residual_sigma_floor", &O::residual_sigma_floor, R::openLow(0.0, 10.0), "m",
         "smallest assumed point-to-plane sigma");
  s.real("min_sigma_translation", &O::min_sigma_translation, R::openLow(0.0, 100.0), "m",
         "added in quadrature to each translation sigma");
  s.angleDeg("min_sigma_rotation_deg", &O::min_sigma_rotation, R::openLow(0.0, 180.0),
             "added in quadrature to each rotation sigma");
  s.real("max_frame_gap", &O::max_frame_gap, R::openLow(0.0, 1e6), "s",
         "a frame this long after the previous one is not tracked (tracking lost)");
  s.flag("attach_keyframes", &O::attach_keyframes,
         "keep each keyframe's RGB-D frame for the map outputs (tsdf_mesh, pointcloud_map)");
}

// Loop closure between keyframes: candidates, PnP and dense verification, noise.
void addLoopParams(OdoSchema& s) {
  using O = RgbdOdometryOptions;
  using R = core::ParamRange;
  s.flag(
      "loop_closure", [](O& o) -> bool& { return o.loop.enabled; },
      "look for loops between keyframes (ORB + PnP RANSAC + dense alignment)");
  s.real(
      "loop_min_time_gap", [](O& o) -> double& { return o.loop.min_time_gap; }, R::atLeast(0.0),
      "s", "a loop joins keyframes at least this far apart in time");
  s.integer(
      "loop_orb_features", [](O& o) -> int& { return o.loop.orb_features; }, 50, 100000,
      "ORB keypoints per keyframe");
  s.real(
      "loop_ratio", [](O& o) -> double& { return o.loop.ratio; }, R::openLow(0.0, 1.0), "",
      "Lowe ratio test: best / second-best Hamming distance");
  s.integer(
      "loop_min_matches", [](O& o) -> int& { return o.loop.min_matches; }, 6, 100000,
      "ratio-test matches for a keyframe to be a candidate");
  s.integer(
      "loop_max_candidates", [](O& o) -> int& { return o.loop.max_candidates; }, 1, 1000,
      "best-scored candidates verified per keyframe");
  s.real(
      "loop_ransac_reprojection", [](O& o) -> double& { return o.loop.ransac_reprojection; },
      R::openLow(0.0, 100.0), "px", "PnP RANSAC inlier threshold");
  s.integer(
      "loop_min_inliers", [](O& o) -> int& { return o.loop.min_inliers; }, 6, 100000,
      "PnP RANSAC inliers to accept");
  s.real(
      "loop_min_overlap", [](O& o) -> double& { return o.loop.min_overlap; }, R::closed(0.0, 1.0),
      "fraction", "dense refinement: points with a correspondence");
  s.real(
      "loop_max_rms", [](O& o) -> double& { return o.loop.max_rms; }, R::openLow(0.0, 10.0), "m",
      "dense refinement: largest point-to-plane RMS");
  s.real(
      "loop_max_pnp_disagreement",
      [](O& o) -> double& { return o.loop.max_pnp_disagreement_translation; },
      R::openLow(0.0, 100.0), "m", "largest translation between the PnP and dense poses");
  s.angleDeg(
      "loop_max_pnp_disagreement_deg",
      [](O& o) -> double& { return o.loop.max_pnp_disagreement_rotation; }, R::openLow(0.0, 180.0),
      "largest rotation between the PnP and dense poses");
  s.real(
      "loop_min_sigma_translation", [](O& o) -> double& { return o.loop.min_sigma_translation; },
      R::openLow(0.0, 100.0), "m", "added in quadrature to each loop translation sigma");
  s.angleDeg(
      "loop_min_sigma_rotation_deg", [](O& o) -> double& { return o.loop.min_sigma_rotation; },
      R::openLow(0.0, 180.0), "added in quadrature to each loop rotation sigma");
  core::ParamSchema<O>::Custom robust;
  robust.type = "string";
  robust.range = "none, huber:a, cauchy:a, geman_mcclure:a (a in sigmas)";
  robust.default_of = [](const O& o) { return o.loop.robust.toString(); };
  robust.read = [](const core::ParameterMap& p, const std::string& key, O& o) {
    auto text = p.getString(key);
    if (!text.ok()) return text.status();
    auto kernel = core::RobustKernel::parse(*text);
    if (!kernel.ok()) return Status::Error(p.describeKey(key) + ": " + kernel.error());
    o.loop.robust = *kernel;
    return Status::Ok();
  };
  s.custom("loop_robust", robust, "robust kernel of the loop factors");
}

}  // namespace

const core::ParamSchema<RgbdOdometryOptions>& RgbdOdometryPlugin::schema() {
  return detail::schemaOnce<RgbdOdometryOptions>("rgbd_odometry", [](OdoSchema& s) {
    addOdometryParams(s);
    addLoopParams(s);
  });
}

Result<RgbdOdometryOptions> RgbdOdometryPlugin::optionsFrom(const core::ParameterMap& p) {
  return detail::readOptions(
      schema(), p, [](const RgbdOdometryOptions& o, const core::ParameterMap& p) {
        if (o.max_depth > o.min_depth) return Status::Ok();
        return Status::Error(p.describeKey("max_depth") + ": must exceed min_depth");
      });
}

Status registerRgbdOdometryPlugin(core::PluginRegistry& registry) {
  return detail::registerMeasurement<RgbdOdometryPlugin>(registry, "rgbd_odometry");
}

}  // namespace omnimapper::plugins
