#include "omnimapper/plugins/rgbd_loop_closure.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "omnimapper/plugins/rgbd_odometry.h"

namespace omnimapper::plugins {

std::size_t PlaceFeatures::withDepth() const {
  std::size_t n = 0;
  for (const Eigen::Vector3f& p : points) n += p.allFinite() ? 1 : 0;
  return n;
}

PlaceFeatures extractPlaceFeatures(const core::RgbdFrame& frame, int orb_features, double min_depth,
                                   double max_depth) {
  PlaceFeatures out;
  const core::Image& c = frame.color;
  const core::Image& d = frame.depth;
  if (c.format != core::Image::Format::kRgb8 || c.width == 0 || c.width != d.width ||
      c.height != d.height || d.depth.size() != static_cast<std::size_t>(d.width) * d.height ||
      c.bytes.size() != static_cast<std::size_t>(c.width) * c.height * 3) {
    return out;
  }
  const int w = static_cast<int>(c.width), h = static_cast<int>(c.height);
  cv::Mat grey(h, w, CV_8UC1);
  for (int v = 0; v < h; ++v) {
    const std::uint8_t* src = &c.bytes[static_cast<std::size_t>(v) * w * 3];
    std::uint8_t* dst = grey.ptr<std::uint8_t>(v);
    for (int u = 0; u < w; ++u) {
      dst[u] = static_cast<std::uint8_t>(
          std::lround(0.299 * src[3 * u] + 0.587 * src[3 * u + 1] + 0.114 * src[3 * u + 2]));
    }
  }
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  try {
    cv::Ptr<cv::ORB> orb = cv::ORB::create(orb_features);
    orb->detectAndCompute(grey, cv::noArray(), keypoints, descriptors);
  } catch (const cv::Exception&) {
    return out;  // an image OpenCV cannot handle: no features, no loop
  }
  if (descriptors.empty() || descriptors.cols != 32 || descriptors.type() != CV_8UC1) return out;
  const auto& k = frame.intrinsics;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    const float u = keypoints[i].pt.x, v = keypoints[i].pt.y;
    const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
    Eigen::Vector3f p(nan, nan, nan);
    if (iu >= 0 && iv >= 0 && iu < w && iv < h) {
      const float z = d.depth[static_cast<std::size_t>(iv) * w + iu];
      if (std::isfinite(z) && z >= min_depth && z <= max_depth) {
        p = Eigen::Vector3f(static_cast<float>((u - k.cx) * z / k.fx),
                            static_cast<float>((v - k.cy) * z / k.fy), z);
      }
    }
    std::array<std::uint8_t, 32> desc;
    std::memcpy(desc.data(), descriptors.ptr<std::uint8_t>(static_cast<int>(i)), 32);
    out.pixels.emplace_back(u, v);
    out.points.push_back(p);
    out.descriptors.push_back(desc);
  }
  return out;
}

namespace {

int hamming(const std::array<std::uint8_t, 32>& a, const std::array<std::uint8_t, 32>& b) {
  int d = 0;
  for (int i = 0; i < 32; i += 8) {
    std::uint64_t x = 0, y = 0;
    std::memcpy(&x, a.data() + i, 8);
    std::memcpy(&y, b.data() + i, 8);
    d += __builtin_popcountll(x ^ y);
  }
  return d;
}

double rotationAngle(const core::Pose3& T) {
  return 2.0 * std::acos(std::min(1.0, std::abs(T.rotation().w())));
}

}  // namespace

std::vector<FeatureMatch> matchFeatures(const PlaceFeatures& ref, const PlaceFeatures& query,
                                        double ratio) {
  std::vector<FeatureMatch> out;
  const int nr = static_cast<int>(ref.descriptors.size());
  const int nq = static_cast<int>(query.descriptors.size());
  if (nr < 2 || nq == 0) return out;
  // Best and second best ref for each query; best query for each ref (for
  // the mutual check that removes most many-to-one matches on repeated texture).
  std::vector<int> best_q_of_ref(nr, -1), best_d_of_ref(nr, std::numeric_limits<int>::max());
  std::vector<int> best_r(nq, -1), d1(nq, std::numeric_limits<int>::max()),
      d2(nq, std::numeric_limits<int>::max());
  for (int r = 0; r < nr; ++r) {
    if (!ref.points[r].allFinite()) continue;
    for (int q = 0; q < nq; ++q) {
      const int d = hamming(ref.descriptors[r], query.descriptors[q]);
      if (d < d1[q]) {
        d2[q] = d1[q];
        d1[q] = d;
        best_r[q] = r;
      } else if (d < d2[q]) {
        d2[q] = d;
      }
      if (d < best_d_of_ref[r]) {
        best_d_of_ref[r] = d;
        best_q_of_ref[r] = q;
      }
    }
  }
  for (int q = 0; q < nq; ++q) {
    const int r = best_r[q];
    if (r < 0 || best_q_of_ref[r] != q) continue;
    // ORB descriptors farther than ~1/4 of their bits are rarely the same point.
    if (d1[q] > 64) continue;
    if (d2[q] != std::numeric_limits<int>::max() && d1[q] > ratio * d2[q]) continue;
    out.push_back({r, q});
  }
  return out;
}

namespace {

// RANSAC EPnP, then Levenberg-Marquardt on the reprojection error of the
// inliers: the ref keyframe's 3D points (its camera frame) seen at the
// query's pixels give T_query_ref (OpenCV's rvec, tvec map object to camera).
struct PnpPose {
  bool solved = false;
  std::vector<int> inliers;
  core::Pose3 T_ref_query;
  std::string error;  ///< an OpenCV exception's message
};

PnpPose solvePnp(const PlaceFeatures& ref, const PlaceFeatures& query,
                 const std::vector<FeatureMatch>& matches, const core::CameraIntrinsics& k,
                 const RgbdLoopOptions& loop) {
  PnpPose out;
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  for (const FeatureMatch& m : matches) {
    const Eigen::Vector3f& p = ref.points[m.ref];
    object.emplace_back(p.x(), p.y(), p.z());
    image.emplace_back(query.pixels[m.query].x(), query.pixels[m.query].y());
  }
  const cv::Matx33d K(k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0);
  cv::Mat rvec, tvec;
  try {
    out.solved = cv::solvePnPRansac(object, image, K, cv::noArray(), rvec, tvec, false, 200,
                                    static_cast<float>(loop.ransac_reprojection), 0.999,
                                    out.inliers, cv::SOLVEPNP_EPNP);
    if (out.solved && static_cast<int>(out.inliers.size()) >= 6) {
      std::vector<cv::Point3f> oi;
      std::vector<cv::Point2f> ii;
      for (int i : out.inliers) {
        oi.push_back(object[i]);
        ii.push_back(image[i]);
      }
      cv::solvePnPRefineLM(oi, ii, K, cv::noArray(), rvec, tvec);
    }
  } catch (const cv::Exception& e) {
    out.error = std::string("PnP failed: ") + e.what();
    return out;
  }
  if (!out.solved) return out;
  cv::Matx33d Rcv;
  cv::Rodrigues(rvec, Rcv);
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = Rcv(r, c);
  }
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  out.T_ref_query = core::Pose3(R, t).inverse();
  return out;
}

// Why the dense alignment `a` (started at the PnP pose) does not confirm the
// loop, or "" when it does: too little overlap, too large an RMS, degenerate,
// or too far from the PnP pose.
std::string denseRejection(const DepthAlignment& a, const core::Pose3& T_ref_query_pnp,
                           const RgbdLoopOptions& loop) {
  if (!a.ok) return "dense refinement failed: " + a.failure;
  if (a.overlap < loop.min_overlap) {
    return "dense overlap " + std::to_string(a.overlap) + " < min_overlap";
  }
  if (a.rms > loop.max_rms) return "dense RMS " + std::to_string(a.rms) + " m > max_rms";
  if (a.degenerate) return "dense alignment is degenerate";
  const core::Pose3 diff = T_ref_query_pnp.between(a.T_ref_src);
  if (diff.translation().norm() > loop.max_pnp_disagreement_translation ||
      rotationAngle(diff) > loop.max_pnp_disagreement_rotation) {
    return "dense and PnP poses disagree by " + std::to_string(diff.translation().norm()) +
           " m / " + std::to_string(rotationAngle(diff) * 180.0 / M_PI) + " deg";
  }
  return "";
}

}  // namespace

LoopVerification verifyLoop(const PlaceFeatures& ref, const DepthKeyframe& ref_depth,
                            const PlaceFeatures& query, const DepthKeyframe& query_depth,
                            const core::CameraIntrinsics& k, const RgbdLoopOptions& loop,
                            const RgbdOdometryOptions& odo) {
  LoopVerification out;
  const std::vector<FeatureMatch> matches = matchFeatures(ref, query, loop.ratio);
  out.matches = static_cast<int>(matches.size());
  if (out.matches < loop.min_matches) {
    out.failure = std::to_string(out.matches) + " ORB matches (< min_matches " +
                  std::to_string(loop.min_matches) + ")";
    return out;
  }
  const PnpPose pnp = solvePnp(ref, query, matches, k, loop);
  if (!pnp.error.empty()) {
    out.failure = pnp.error;
    return out;
  }
  out.inliers = static_cast<int>(pnp.inliers.size());
  if (!pnp.solved || out.inliers < loop.min_inliers) {
    out.failure = std::to_string(out.inliers) + " PnP inliers (< min_inliers " +
                  std::to_string(loop.min_inliers) + ")";
    return out;
  }
  out.T_ref_query_pnp = pnp.T_ref_query;
  // Dense refinement (the odometry's point-to-plane alignment) from the PnP
  // pose: PnP uses a few hundred keypoints with noisy Kinect depth at
  // corners, the dense term every valid pixel of the overlap.
  const DepthAlignment a = ref_depth.align(query_depth, out.T_ref_query_pnp, odo);
  if (a.ok) {
    out.overlap = a.overlap;
    out.rms = a.rms;
  }
  out.failure = denseRejection(a, out.T_ref_query_pnp, loop);
  if (!out.failure.empty()) return out;
  out.T_ref_query = a.T_ref_src;
  out.covariance = a.covariance;
  out.ok = true;
  return out;
}

}  // namespace omnimapper::plugins
