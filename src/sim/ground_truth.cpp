// The ground-truth motion: pure pursuit (Coulter 1992) on the waypoint loop,
// driving a unicycle with piecewise-constant accelerations.
//
// Within one control interval starting at (x, y, theta, v, w) with constant
// (a, alpha):  v(tau) = v + a tau,  theta(tau) = theta + w tau + alpha tau^2 / 2,
//   x(tau) = x + int_0^tau v(s) cos(theta(s)) ds,  y likewise with sin.
// The integrand is smooth (entire), so Gauss-Legendre quadrature with 8 nodes
// is exact to rounding on intervals of a few milliseconds.
#include "omnimapper/sim/ground_truth.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace omnimapper::sim {

namespace {

// 8-point Gauss-Legendre nodes and weights on [-1, 1] (Abramowitz & Stegun 25.4.30).
constexpr double kGlX[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                            -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                            0.7966664774136267,  0.9602898564975363};
constexpr double kGlW[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                            0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                            0.2223810344533745, 0.1012285362903763};

struct Integrated {
  double x, y, theta, v, w, s;
};

Integrated integrate(double x, double y, double theta, double v, double w, double a, double alpha,
                     double tau) {
  double dx = 0.0, dy = 0.0;
  for (int i = 0; i < 8; ++i) {
    const double s = 0.5 * tau * (kGlX[i] + 1.0);
    const double vs = v + a * s;
    const double th = theta + w * s + 0.5 * alpha * s * s;
    dx += kGlW[i] * vs * std::cos(th);
    dy += kGlW[i] * vs * std::sin(th);
  }
  dx *= 0.5 * tau;
  dy *= 0.5 * tau;
  return {x + dx,      y + dy,          theta + w * tau + 0.5 * alpha * tau * tau,
          v + a * tau, w + alpha * tau, v * tau + 0.5 * a * tau * tau};
}

double clamp(double v, double lo, double hi) { return std::min(hi, std::max(lo, v)); }

// A polyline with progress tracking for pure pursuit.
struct Path {
  std::vector<Eigen::Vector2d> p;

  double segLength(std::size_t i) const { return (p[i + 1] - p[i]).norm(); }
  double project(std::size_t i, const Eigen::Vector2d& q) const {
    const Eigen::Vector2d d = p[i + 1] - p[i];
    return (q - p[i]).dot(d) / d.squaredNorm();
  }
  double distToSeg(std::size_t i, const Eigen::Vector2d& q) const {
    const double s = clamp(project(i, q), 0.0, 1.0);
    return (q - (p[i] + s * (p[i + 1] - p[i]))).norm();
  }
  // The point `ahead` metres along the path from parameter s on segment i.
  Eigen::Vector2d lookahead(std::size_t i, double s, double ahead) const {
    double remaining = ahead;
    double from = clamp(s, 0.0, 1.0);
    for (std::size_t j = i; j + 1 < p.size(); ++j) {
      const double len = segLength(j);
      const double left = (1.0 - from) * len;
      if (remaining <= left) {
        return p[j] + (from + remaining / len) * (p[j + 1] - p[j]);
      }
      remaining -= left;
      from = 0.0;
    }
    // Past the end: extend the last segment, so the follower drives through the end point.
    const Eigen::Vector2d d = (p.back() - p[p.size() - 2]).normalized();
    return p.back() + remaining * d;
  }
};

core::Status checkTrajectoryOptions(const Scenario& sc, const TrajectoryOptions& o) {
  if (!(o.control_rate_hz >= 10.0 && o.control_rate_hz <= 10000.0)) {
    return core::Status::Error("trajectory.control_rate_hz must be in [10, 10000]");
  }
  if (o.laps < 1) {
    return core::Status::Error("trajectory.laps must be >= 1");
  }
  if (o.duration_s < 0.0) {
    return core::Status::Error("trajectory.duration_s must be >= 0");
  }
  if (sc.waypoints.size() < 3) {
    return core::Status::Error("a scenario needs at least 3 waypoints");
  }
  return core::Status::Ok();
}

// The waypoint loop repeated `laps` times (enough laps to fill duration_s
// when it is set), closed at the first waypoint.
Path loopedPath(const Scenario& sc, const TrajectoryOptions& o, double perimeter, int* laps) {
  *laps = o.laps;
  if (o.duration_s > 0.0) {
    *laps = static_cast<int>(std::ceil(o.duration_s * sc.limits.max_speed / perimeter)) + 1;
  }
  Path path;
  for (int l = 0; l < *laps; ++l) {
    path.p.insert(path.p.end(), sc.waypoints.begin(), sc.waypoints.end());
  }
  path.p.push_back(sc.waypoints.front());
  return path;
}

// Pure pursuit: the curvature of the arc through the look-ahead point,
// kappa = 2 y_l / (x_l^2 + y_l^2) in the robot frame.
double pursuitCurvature(const Path& path, std::size_t seg, double s_on, double x, double y,
                        double theta, double lookahead) {
  const Eigen::Vector2d target = path.lookahead(seg, s_on, lookahead);
  const double c = std::cos(theta), s = std::sin(theta);
  const Eigen::Vector2d rel = target - Eigen::Vector2d(x, y);
  const double lx = c * rel.x() + s * rel.y(), ly = -s * rel.x() + c * rel.y();
  return 2.0 * ly / std::max(1e-9, lx * lx + ly * ly);
}

// Speed: the cap, the lateral-acceleration limit of the current arc, and
// braking (v^2 = v_c^2 + 2 a d) for each corner within the braking horizon.
double desiredSpeed(const Path& path, std::size_t seg, double s_on, double kappa,
                    const MotionLimits& lim) {
  const double brake_horizon =
      lim.max_speed * lim.max_speed / (2.0 * lim.max_accel) + lim.lookahead;
  double v_des = lim.max_speed;
  v_des = std::min(v_des, lim.max_yaw_rate / std::max(std::abs(kappa), 1e-9));
  double dist = (1.0 - clamp(s_on, 0.0, 1.0)) * path.segLength(seg);
  for (std::size_t j = seg + 1; j + 1 < path.p.size() && dist < brake_horizon; ++j) {
    const Eigen::Vector2d din = path.p[j] - path.p[j - 1], dout = path.p[j + 1] - path.p[j];
    const double turn =
        std::abs(std::atan2(din.x() * dout.y() - din.y() * dout.x(), din.dot(dout)));
    if (turn > 1e-3) {
      const double v_c = std::min(lim.max_speed, lim.corner_speed * (M_PI / 2) / turn);
      v_des = std::min(
          v_des, std::sqrt(v_c * v_c + 2.0 * lim.max_accel * std::max(0.0, dist - lim.lookahead)));
    }
    dist += path.segLength(j);
  }
  return v_des;
}

}  // namespace

core::Result<GroundTruth> GroundTruth::generate(const Scenario& sc, const TrajectoryOptions& o) {
  if (core::Status st = checkTrajectoryOptions(sc, o); !st) return st;
  const MotionLimits& lim = sc.limits;

  double perimeter = 0.0;
  const std::size_t n = sc.waypoints.size();
  for (std::size_t i = 0; i < n; ++i) {
    perimeter += (sc.waypoints[(i + 1) % n] - sc.waypoints[i]).norm();
  }
  int laps = 0;
  const Path path = loopedPath(sc, o, perimeter, &laps);

  GroundTruth gt;
  gt.dt_ = 1.0 / o.control_rate_hz;
  gt.T_world_plane_ = sc.T_world_plane;
  const Eigen::Vector2d d0 = path.p[1] - path.p[0];
  Knot k{path.p[0].x(), path.p[0].y(), std::atan2(d0.y(), d0.x()), 0.0, 0.0, 0.0, 0.0, 0.0};
  std::size_t seg = 0;
  const double max_time =
      o.duration_s > 0.0 ? o.duration_s : 20.0 * laps * perimeter / lim.corner_speed;
  for (std::size_t step = 0;; ++step) {
    const double t = static_cast<double>(step) * gt.dt_;
    const Eigen::Vector2d q(k.x, k.y);
    // Progress: move to the next segment when past the end of this one or
    // when the next one is nearer (corners are cut by about half the look-ahead).
    while (seg + 2 < path.p.size() &&
           (path.project(seg, q) >= 1.0 || path.distToSeg(seg + 1, q) < path.distToSeg(seg, q))) {
      ++seg;
    }
    const double s_on = path.project(seg, q);
    const bool finished_path = seg + 2 == path.p.size() && s_on >= 1.0;
    if ((o.duration_s > 0.0 && t >= o.duration_s) || (o.duration_s == 0.0 && finished_path) ||
        t > max_time) {
      if (o.duration_s == 0.0 && !finished_path) {
        return core::Status::Error("trajectory generation did not finish the loop (internal)");
      }
      if (o.duration_s > 0.0 && finished_path && t < o.duration_s) {
        return core::Status::Error("trajectory generation ran out of path (internal)");
      }
      gt.duration_ = t;
      k.a = k.alpha = 0.0;
      gt.knots_.push_back(k);
      break;
    }
    const double kappa = pursuitCurvature(path, seg, s_on, k.x, k.y, k.theta, lim.lookahead);
    const double v_des = desiredSpeed(path, seg, s_on, kappa, lim);
    k.a = clamp(3.0 * (v_des - k.v), -lim.max_accel, lim.max_accel);
    if (k.v + k.a * gt.dt_ < 0.0) {
      k.a = -k.v / gt.dt_;
    }
    const double w_des = clamp(k.v * kappa, -lim.max_yaw_rate, lim.max_yaw_rate);
    k.alpha = clamp(8.0 * (w_des - k.w), -lim.max_yaw_accel, lim.max_yaw_accel);
    gt.knots_.push_back(k);
    const Integrated next = integrate(k.x, k.y, k.theta, k.v, k.w, k.a, k.alpha, gt.dt_);
    k = Knot{next.x, next.y, next.theta, next.v, next.w, 0.0, 0.0, k.s + next.s};
  }
  return gt;
}

void GroundTruth::locate(double t, std::size_t* k, double* tau) const {
  const double tc = clamp(t, 0.0, duration_);
  std::size_t i = static_cast<std::size_t>(std::floor(tc / dt_));
  if (i >= knots_.size() - 1) {
    i = knots_.size() - 1;
  }
  *k = i;
  *tau = tc - static_cast<double>(i) * dt_;
  if (i == knots_.size() - 1) {
    *tau = 0.0;
  }
}

core::Pose2 GroundTruth::planePose(double t) const {
  std::size_t i;
  double tau;
  locate(t, &i, &tau);
  const Knot& k = knots_[i];
  const Integrated r = integrate(k.x, k.y, k.theta, k.v, k.w, k.a, k.alpha, tau);
  return core::Pose2(r.x, r.y, r.theta);
}

core::Pose3 GroundTruth::pose(double t) const {
  const core::Pose2 p = planePose(t);
  const core::Pose3 T_plane_base(
      Eigen::Quaterniond(Eigen::AngleAxisd(p.theta(), Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(p.x(), p.y(), 0.0));
  return T_world_plane_ * T_plane_base;
}

double GroundTruth::distance(double t) const {
  std::size_t i;
  double tau;
  locate(t, &i, &tau);
  const Knot& k = knots_[i];
  return k.s + k.v * tau + 0.5 * k.a * tau * tau;
}

Kinematics GroundTruth::kinematics(double t) const {
  std::size_t i;
  double tau;
  locate(t, &i, &tau);
  const Knot& k = knots_[i];
  Kinematics out;
  out.speed = k.v + k.a * tau;
  out.yaw_rate = k.w + k.alpha * tau;
  out.accel = k.a;
  out.yaw_accel = k.alpha;
  out.angular_velocity = Eigen::Vector3d(0.0, 0.0, out.yaw_rate);
  // In the base frame the acceleration of a unicycle is (dv/dt, v w, 0); the
  // accelerometer reads that minus gravity, R^T (a_world - g_world).
  const Eigen::Matrix3d R = pose(t).rotationMatrix();
  const Eigen::Vector3d g_world(0.0, 0.0, -kGravity);
  out.specific_force =
      Eigen::Vector3d(out.accel, out.speed * out.yaw_rate, 0.0) - R.transpose() * g_world;
  return out;
}

}  // namespace omnimapper::sim
