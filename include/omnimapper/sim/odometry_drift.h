// OdometryDrift: a wheel-odometry drift model applied to a reference
// trajectory, and perturbCarmenLog, which rewrites a CARMEN log so that its
// odometry drifts while the scans stay as they are (`omnimapper
// perturb-odometry`). The Radish "corrected" logs store the corrected poses in
// the odometry fields, so a laser pipeline fed with them as odometry has
// nothing to do; with perturbed odometry it has to earn its accuracy, and the
// original log stays the reference.
//
// Drift model, per step k between consecutive reference poses P_{k-1}, P_k
// (SE(2)), with the reference step (dx, dy, dtheta) = P_{k-1}^-1 P_k and
// d = |(dx, dy)| metres:
//   translation  (dx, dy) * (1 + scale_error) + N(0, sigma_translation^2 d) per axis
//   rotation     dtheta * (1 + rotation_scale_error) + heading_drift * d
//                + N(0, sigma_rotation^2 d)
// and the perturbed poses are Q_k = Q_{k-1} * step_k from Q_0 = P_0.
// The random numbers come from one std::mt19937_64 seeded with `seed`, so a
// seed always gives the same poses (with the same standard library).
//
// Threads: an OdometryDrift is not shared; perturbCarmenLog is a pure function.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <random>
#include <string>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/math/pose2.h"

namespace omnimapper::sim {

struct OdometryDriftOptions {
  std::uint64_t seed = 1;
  double scale_error = 0.02;             ///< translation scale error (fraction)
  double rotation_scale_error = 0.01;    ///< rotation scale error (fraction)
  double heading_drift_deg_per_m = 0.2;  ///< degrees per metre travelled
  double sigma_translation = 0.01;       ///< white noise, m per sqrt(m), >= 0
  double sigma_rotation_deg = 0.2;       ///< white noise, degrees per sqrt(m), >= 0
  /// The plausible ranges validate() enforces: beyond them the drifted log is
  /// meaningless (a 1e308 scale error makes every pose inf, then nan).
  struct Limits {
    static constexpr double kMaxScaleError = 1.0;             ///< |scale errors| <= 1 (100 %)
    static constexpr double kMaxHeadingDriftDegPerM = 360.0;  ///< |heading drift|
    static constexpr double kMaxSigmaTranslation = 10.0;      ///< m per sqrt(m)
    static constexpr double kMaxSigmaRotationDeg = 360.0;     ///< degrees per sqrt(m)
  };
  /// OK, or which option is not finite or outside Limits.
  core::Status validate() const;
};

class OdometryDrift {
 public:
  explicit OdometryDrift(const OdometryDriftOptions& options);

  /// Q_k for the next reference pose P_k (the first call returns P_0).
  core::Pose2 next(const core::Pose2& reference);

  std::size_t steps() const { return steps_; }  ///< poses passed to next()
  double pathLength() const { return path_m_; }  ///< reference distance, metres
  /// P_last^-1 Q_last: how far the drifted end is off; identity before next().
  core::Pose2 endError() const;

 private:
  OdometryDriftOptions options_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  std::optional<core::Pose2> last_reference_;
  core::Pose2 last_perturbed_;
  std::size_t steps_ = 0;
  double path_m_ = 0.0;
};

struct PerturbedLog {
  std::string text;                 ///< the rewritten log
  std::size_t lasers = 0;           ///< laser messages; 0: the log has none, nothing was done
  std::size_t replaced_odom = 0;    ///< original ODOM lines dropped
  double path_m = 0.0;              ///< distance along the laser poses
  core::Pose2 end_error;            ///< OdometryDrift::endError() of the last laser pose
};

/// Rewrites the CARMEN log `text` (named `name` in the header comment and in
/// errors) with the drift model applied to the laser poses in file order:
/// each laser line gets Q_k as its laser pose and its odometry pose; the log's
/// ODOM lines (in another, raw odometry frame) are replaced by one ODOM line
/// with Q_k just before each laser line (tv = rv = accel = 0). Every other
/// line is copied verbatim, after one header comment with the options.
/// Errors: a malformed line ("<name>:<line>: ..."), invalid options.
core::Result<PerturbedLog> perturbCarmenLog(const std::string& text, const std::string& name,
                                            const OdometryDriftOptions& options);

}  // namespace omnimapper::sim
