#include "omnimapper/eval/kitti_drift.h"

#include <algorithm>
#include <cmath>

namespace omnimapper::eval {

namespace {
constexpr double kRadToDeg = 57.295779513082320876798;  // 180 / pi
}  // namespace

KittiDriftResult computeKittiDrift(const MatchedPoses& poses, const KittiDriftOptions& options) {
  KittiDriftResult r;
  const std::size_t n = poses.size();
  if (n < 2 || options.step_frames == 0) {
    return r;
  }
  // Ground-truth path length at each frame (devkit: trajectoryDistances).
  std::vector<double> dist(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    dist[i] = dist[i - 1] + (poses.gt[i].translation() - poses.gt[i - 1].translation()).norm();
  }
  for (std::size_t first = 0; first < n; first += options.step_frames) {
    for (double len : options.lengths) {
      // devkit lastFrameFromSegmentLength: the first frame with dist > dist[first] + len
      // (strictly greater); dist is non-decreasing, so upper_bound finds it.
      const auto it = std::upper_bound(dist.begin() + static_cast<std::ptrdiff_t>(first),
                                       dist.end(), dist[first] + len);
      if (it == dist.end()) {
        continue;
      }
      const auto last = static_cast<std::size_t>(it - dist.begin());
      const core::Pose3 delta_gt = poses.gt[first].between(poses.gt[last]);
      const core::Pose3 delta_est = poses.est[first].between(poses.est[last]);
      const core::Pose3 error = delta_est.between(delta_gt);
      // devkit rotationError: acos of (trace(R) - 1) / 2, clamped.
      const double c = 0.5 * (error.rotationMatrix().trace() - 1.0);
      const double r_err = std::acos(std::max(-1.0, std::min(1.0, c)));
      const double t_err = error.translation().norm();
      r.segments.push_back({first, len, t_err / len, r_err / len});
    }
  }
  if (r.segments.empty()) {
    return r;
  }
  double t_sum = 0.0, r_sum = 0.0;
  for (const KittiSegmentError& s : r.segments) {
    t_sum += s.translation_ratio;
    r_sum += s.rotation_rad_per_m;
  }
  const double count = static_cast<double>(r.segments.size());
  r.translation_percent = 100.0 * t_sum / count;
  r.rotation_deg_per_100m = 100.0 * kRadToDeg * r_sum / count;
  return r;
}

}  // namespace omnimapper::eval
