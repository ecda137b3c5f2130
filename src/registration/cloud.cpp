#include "omnimapper/registration/cloud.h"

namespace omnimapper::registration {

Points finitePoints(const Points& points, std::size_t* dropped) {
  Points out;
  out.reserve(points.size());
  for (const auto& p : points) {
    if (p.allFinite()) out.push_back(p);
  }
  if (dropped) *dropped = points.size() - out.size();
  return out;
}

Points toPoints(const core::PointCloud& cloud, std::size_t* dropped) {
  Points out;
  out.reserve(cloud.points.size());
  for (const auto& p : cloud.points) {
    if (p.allFinite()) out.push_back(p.cast<double>());
  }
  if (dropped) *dropped = cloud.points.size() - out.size();
  return out;
}

core::Status checkCloud(const Points& points, std::size_t min_points, const std::string& what,
                        std::size_t dropped_nan) {
  if (points.size() >= min_points && !points.empty()) return core::Status::Ok();
  if (points.empty() && dropped_nan > 0) {
    return core::Status::Error(what + ": all " + std::to_string(dropped_nan) +
                               " points are NaN or infinite");
  }
  if (points.empty()) return core::Status::Error(what + ": the cloud is empty");
  return core::Status::Error(what + ": only " + std::to_string(points.size()) +
                             " finite points" +
                             (dropped_nan > 0 ? " (" + std::to_string(dropped_nan) + " NaN/inf dropped)"
                                              : std::string()) +
                             "; at least " + std::to_string(min_points) + " are needed");
}

Points transformPoints(const Eigen::Isometry3d& T, const Points& points) {
  Points out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(T * p);
  return out;
}

}  // namespace omnimapper::registration
