// KITTI odometry drift, as the KITTI odometry devkit's evaluate_odometry.cpp
// (Geiger et al., CVPR 2012) computes it.
//
// From every step_frames-th pose (10 by default, "every second" at 10 Hz) and
// for every segment length L (100, 200, ..., 800 m of ground-truth path), the
// segment ends at the first pose whose ground-truth path length from the start
// exceeds L. Its error is E = (P_a^-1 P_b)^-1 (Q_a^-1 Q_b); the translation error
// is |t(E)| / L and the rotation error angle(R(E)) / L. The results are the
// averages over all segments, as percent and as degrees per 100 m. The devkit
// computes in float; this computes in double.
#pragma once

#include <cstddef>
#include <vector>

#include "omnimapper/eval/association.h"

namespace omnimapper::eval {

struct KittiDriftOptions {
  std::vector<double> lengths = {100, 200, 300, 400, 500, 600, 700, 800};  ///< metres
  std::size_t step_frames = 10;                                            ///< > 0
};

struct KittiSegmentError {
  std::size_t first_frame = 0;
  double length = 0.0;             ///< metres
  double translation_ratio = 0.0;  ///< |t(E)| / length
  double rotation_rad_per_m = 0.0;
};

struct KittiDriftResult {
  double translation_percent = 0.0;         ///< mean translation ratio * 100
  double rotation_deg_per_100m = 0.0;       ///< mean rotation per metre, in deg per 100 m
  std::vector<KittiSegmentError> segments;  ///< empty: the path is shorter than every length
};

KittiDriftResult computeKittiDrift(const MatchedPoses& poses,
                                   const KittiDriftOptions& options = KittiDriftOptions());

}  // namespace omnimapper::eval
