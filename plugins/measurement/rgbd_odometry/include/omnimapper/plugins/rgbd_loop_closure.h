// RGB-D loop closure: the stage of rgbd_odometry (docs/plugins/rgbd_odometry.md,
// "Loop closure") that links a new keyframe to a keyframe seen long before.
//
//   features      ORB (Rublee et al., ICCV 2011) on the grey image, each
//                 keypoint with the camera-frame 3D point of its depth pixel
//                 (NaN without depth) -- extractPlaceFeatures();
//   recognition   every stored keyframe older than min_time_gap is scored by
//                 its number of mutual ORB matches that pass Lowe's ratio test
//                 (matchFeatures); the best max_candidates with >= min_matches
//                 are verified. This exhaustive score is what a bag of words
//                 approximates (Galvez-Lopez & Tardos, T-RO 2012); with the
//                 keyframe counts of a room-scale run (tens to hundreds) it is
//                 affordable (docs/benchmarks.md) and has no vocabulary to train;
//   verification  cv::solvePnPRansac of the old keyframe's 3D points against the
//                 new keyframe's pixels (>= min_inliers), then the dense
//                 depth alignment of rgbd_odometry (DepthKeyframe::align, point
//                 to plane) from that guess; accepted when it converges with
//                 enough overlap, a small residual, no degenerate direction and
//                 agrees with the PnP pose (max_pnp_disagreement_*) --
//                 verifyLoop().
//
// Everything here is on the caller's thread; OpenCV stays in the .cpp.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/graph/robust_kernel.h"
#include "omnimapper/core/math/pose3.h"

namespace omnimapper::plugins {

class DepthKeyframe;
struct RgbdOdometryOptions;

struct RgbdLoopOptions {
  bool enabled = false;
  double min_time_gap = 5.0;         ///< s, a loop joins keyframes at least this far apart in time
  int orb_features = 1000;           ///< ORB keypoints per keyframe
  double ratio = 0.8;                ///< Lowe ratio: best / second-best Hamming distance
  int min_matches = 40;              ///< ratio-test matches (with depth) to verify a candidate
  int max_candidates = 3;            ///< best-scored keyframes verified per new keyframe
  double ransac_reprojection = 3.0;  ///< px, PnP RANSAC inlier threshold
  int min_inliers = 30;              ///< PnP RANSAC inliers
  double min_overlap = 0.3;          ///< dense alignment: fraction of points with a match
  double max_rms = 0.02;             ///< m, dense point-to-plane RMS
  double max_pnp_disagreement_translation = 0.1;  ///< m, dense vs PnP pose
  double max_pnp_disagreement_rotation = 0.1;     ///< rad
  double min_sigma_translation = 0.01;            ///< m, added in quadrature
  double min_sigma_rotation = 0.005;              ///< rad, added in quadrature
  core::RobustKernel robust = *core::RobustKernel::create(core::RobustKernel::Type::kCauchy, 1.0);
};

/// ORB keypoints of one frame with their depth-backprojected 3D points.
struct PlaceFeatures {
  std::vector<Eigen::Vector2f> pixels;  ///< keypoint positions, px
  std::vector<Eigen::Vector3f> points;  ///< camera frame, m; NaN where the depth is missing
  std::vector<std::array<std::uint8_t, 32>> descriptors;  ///< 256-bit ORB
  std::size_t withDepth() const;
};

/// ORB on `frame`'s colour image (grey-converted), keeping keypoints whose
/// depth pixel lies in [min_depth, max_depth] (m) for `points`. Empty
/// features for a frame without colour or when the colour and depth sizes
/// differ (never throws; OpenCV errors become an empty result).
PlaceFeatures extractPlaceFeatures(const core::RgbdFrame& frame, int orb_features, double min_depth,
                                   double max_depth);

/// A match: index into `ref` and into `query`.
struct FeatureMatch {
  int ref = 0;
  int query = 0;
};
/// Mutual best matches by Hamming distance that pass the ratio test in the
/// query -> ref direction; only ref features with depth are matched.
std::vector<FeatureMatch> matchFeatures(const PlaceFeatures& ref, const PlaceFeatures& query,
                                        double ratio);

/// The outcome of one candidate's verification (data, never an error).
struct LoopVerification {
  bool ok = false;
  std::string failure;  ///< why it was rejected
  int matches = 0;      ///< ratio-test matches
  int inliers = 0;      ///< PnP RANSAC inliers
  core::Pose3 T_ref_query_pnp;
  core::Pose3 T_ref_query;  ///< after dense refinement (camera frames)
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  double overlap = 0.0;
  double rms = 0.0;  ///< m
};

/// Verifies that `query` sees the place of `ref`: PnP RANSAC on the matches,
/// then `ref_depth.align(query_depth)` (odometry options `odo`) from the PnP
/// pose. `k`: the query camera's intrinsics.
LoopVerification verifyLoop(const PlaceFeatures& ref, const DepthKeyframe& ref_depth,
                            const PlaceFeatures& query, const DepthKeyframe& query_depth,
                            const core::CameraIntrinsics& k, const RgbdLoopOptions& loop,
                            const RgbdOdometryOptions& odo);

}  // namespace omnimapper::plugins
