// Plane extraction with PCL (the only file of the plugin that includes PCL).
#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "omnimapper/plugins/plane_landmarks.h"
#include "omnimapper/plugins/vocabulary.h"

namespace omnimapper::plugins {

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

Cloud::Ptr toPcl(const core::PointCloud& in) {
  Cloud::Ptr c(new Cloud);
  c->width = in.width;
  c->height = in.height;
  c->is_dense = false;
  c->points.resize(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    c->points[i].x = in.points[i].x();
    c->points[i].y = in.points[i].y();
    c->points[i].z = in.points[i].z();
  }
  return c;
}

// The total-least-squares refit of one segment's inliers (the segmenters'
// own coefficients come from a running sum or a minimal sample), made robust
// by trimming. A connected-component segment leaks across small steps: PCL's
// distance threshold grows with depth (5 cm at 2.5 m), so a television 3 cm in
// front of a wall, or a cabinet's door panels, can join the wall's region and
// pull the least-squares plane towards them. So, as in least trimmed squares
// (Rousseeuw, "Least median of squares regression", JASA 1984), points
// farther than trim_sigmas robust standard deviations (1.4826 x the median
// absolute deviation of the residuals, the MAD estimate of a normal sigma)
// from the residuals' median are dropped and the rest refitted, until none is
// dropped (at most kMaxTrims rounds). The cut never goes below kTrimFloor:
// 1 mm, the quantisation of millimetre depth images, so a clean plane
// (rendered depth: RMS 0.3 mm) keeps its points. plane_landmarks_test
// (TrimmedRefitDropsALeakedStep) has the case: a picture 12 mm in front of a
// wall moves the plain refit 2 mm off the wall, the trimmed one < 0.3 mm.
constexpr int kMaxTrims = 5;
constexpr double kTrimFloor = 0.001;  // m

void addFit(const core::PointCloud& cloud, const std::vector<int>& indices,
            const PlaneExtractionOptions& o, std::vector<PlaneFit>* out) {
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(indices.size());
  for (int i : indices) {
    const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(i)];
    if (p.allFinite()) pts.push_back(p.cast<double>());
  }
  auto fit = fitPlane(pts);
  std::vector<double> r, spread;
  for (int round = 0; round < kMaxTrims && fit.ok() && o.trim_sigmas > 0.0; ++round) {
    // Robust location and scale of the signed residuals: the median, and the
    // median absolute deviation from it. Centring on the median matters: a
    // leaked 15 % of the points shifts the least-squares plane off the main
    // surface, whose points then all sit on one side of it.
    r.resize(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) r[i] = fit->distance(pts[i]);
    spread = r;
    const auto mid = spread.begin() + spread.size() / 2;
    std::nth_element(spread.begin(), mid, spread.end());
    const double median = *mid;
    for (std::size_t i = 0; i < r.size(); ++i) spread[i] = std::abs(r[i] - median);
    std::nth_element(spread.begin(), mid, spread.end());
    const double cut = std::max(kTrimFloor, o.trim_sigmas * 1.4826 * *mid);
    std::vector<Eigen::Vector3d> kept;
    kept.reserve(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (std::abs(r[i] - median) <= cut) kept.push_back(pts[i]);
    if (kept.size() == pts.size() || kept.size() < 3) break;
    pts.swap(kept);
    fit = fitPlane(pts);
  }
  if (fit.ok()) out->push_back(std::move(*fit));
}

// Organised clouds: normals from integral images (Holzer et al., "Adaptive
// neighborhood selection for real-time surface normal estimation from
// organized point cloud data using integral images", IROS 2012), then
// connected components of points with similar normals and plane offsets
// (Trevor et al. 2013, the segmentation of the ICRA 2012 planar SLAM).
std::vector<PlaneFit> organizedPlanes(const core::PointCloud& cloud,
                                      const PlaneExtractionOptions& o) {
  const Cloud::Ptr c = toPcl(cloud);
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
  ne.setMaxDepthChangeFactor(static_cast<float>(o.max_depth_change));
  ne.setNormalSmoothingSize(static_cast<float>(o.normal_smoothing));
  ne.setInputCloud(c);
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  ne.compute(*normals);

  pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
  mps.setMinInliers(static_cast<unsigned>(o.min_inliers));
  mps.setAngularThreshold(o.angular_threshold);
  mps.setDistanceThreshold(o.distance_threshold);
  mps.setMaximumCurvature(o.max_curvature);
  mps.setInputNormals(normals);
  mps.setInputCloud(c);
  std::vector<pcl::ModelCoefficients> coefficients;
  std::vector<pcl::PointIndices> inliers;
  mps.segment(coefficients, inliers);
  std::vector<PlaneFit> out;
  for (const pcl::PointIndices& idx : inliers) addFit(cloud, idx.indices, o, &out);
  return out;
}

// Unorganised clouds: the largest plane by RANSAC, its inliers removed, again
// until the rest holds no plane of min_inliers points.
std::vector<PlaneFit> ransacPlanes(const core::PointCloud& cloud, const PlaneExtractionOptions& o) {
  std::vector<int> remaining;
  remaining.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.points[i].allFinite()) remaining.push_back(static_cast<int>(i));
  }
  const Cloud::Ptr c = toPcl(cloud);
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(false);  // refitted by fitPlane below
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(o.ransac_distance);
  seg.setMaxIterations(o.ransac_iterations);
  seg.setInputCloud(c);
  std::vector<PlaneFit> out;
  while (static_cast<int>(out.size()) < o.max_planes &&
         static_cast<int>(remaining.size()) >= o.min_inliers) {
    pcl::IndicesPtr subset(new pcl::Indices(remaining.begin(), remaining.end()));
    seg.setIndices(subset);
    pcl::ModelCoefficients model;
    pcl::PointIndices inliers;
    seg.segment(inliers, model);
    if (static_cast<int>(inliers.indices.size()) < o.min_inliers) break;
    addFit(cloud, inliers.indices, o, &out);
    std::vector<int> sorted(inliers.indices.begin(), inliers.indices.end());
    std::sort(sorted.begin(), sorted.end());
    std::vector<int> rest;
    rest.reserve(remaining.size() - sorted.size());
    std::set_difference(remaining.begin(), remaining.end(), sorted.begin(), sorted.end(),
                        std::back_inserter(rest));
    remaining.swap(rest);
  }
  return out;
}

}  // namespace

Result<std::vector<PlaneFit>> extractPlanes(const core::PointCloud& cloud,
                                            const PlaneExtractionOptions& o) {
  if (cloud.size() != static_cast<std::size_t>(cloud.width) * cloud.height) {
    return Status::Error("extractPlanes: " + std::to_string(cloud.size()) + " points but " +
                         std::to_string(cloud.width) + " x " + std::to_string(cloud.height));
  }
  std::vector<PlaneFit> planes =
      cloud.organized() ? organizedPlanes(cloud, o) : ransacPlanes(cloud, o);
  planes.erase(std::remove_if(planes.begin(), planes.end(),
                              [&](const PlaneFit& f) {
                                return static_cast<int>(f.count) < o.min_inliers ||
                                       f.rms > o.max_rms;
                              }),
               planes.end());
  std::stable_sort(planes.begin(), planes.end(),
                   [](const PlaneFit& a, const PlaneFit& b) { return a.count > b.count; });
  if (static_cast<int>(planes.size()) > o.max_planes) planes.resize(o.max_planes);
  return planes;
}

Result<core::PointCloud> backProjectDepth(const core::Image& depth, const core::CameraIntrinsics& k,
                                          int stride, double min_depth, double max_depth) {
  if (depth.format != core::Image::Format::kDepth32f ||
      depth.depth.size() != static_cast<std::size_t>(depth.width) * depth.height) {
    return Status::Error("backProjectDepth: not a depth image (kDepth32f, width x height values)");
  }
  if (!(k.fx > 0.0 && k.fy > 0.0)) {
    return Status::Error("backProjectDepth: intrinsics without focal lengths (fx, fy > 0)");
  }
  if (stride < 1) return Status::Error("backProjectDepth: stride must be >= 1");
  core::PointCloud cloud;
  cloud.width = (depth.width + static_cast<std::uint32_t>(stride) - 1) / stride;
  cloud.height = (depth.height + static_cast<std::uint32_t>(stride) - 1) / stride;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.points.assign(static_cast<std::size_t>(cloud.width) * cloud.height,
                      Eigen::Vector3f(nan, nan, nan));
  for (std::uint32_t gv = 0; gv < cloud.height; ++gv) {
    for (std::uint32_t gu = 0; gu < cloud.width; ++gu) {
      const std::uint32_t u = gu * stride, v = gv * stride;
      const float z = depth.depth[static_cast<std::size_t>(v) * depth.width + u];
      if (!std::isfinite(z) || z < min_depth || z > max_depth) continue;
      cloud.points[static_cast<std::size_t>(gv) * cloud.width + gu] = Eigen::Vector3f(
          static_cast<float>((u - k.cx) * z / k.fx), static_cast<float>((v - k.cy) * z / k.fy), z);
    }
  }
  return cloud;
}

}  // namespace omnimapper::plugins
