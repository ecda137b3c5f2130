// The top view of a point cloud as a palette image (private to the report).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "omnimapper/report/html_page.h"

namespace omnimapper::report::detail {

struct TopView {
  IndexedImage image;   ///< index 0: no point; 1..N: height from z_min to z_max
  double cell_m = 0.0;  ///< pixel size, metres
  double z_min = 0.0;
  double z_max = 0.0;
};

/// The xy bounding box of `points` divided into square cells, at most
/// `max_pixels` on the longer side; each cell takes the colour of its
/// highest point. Row 0 is the largest y (north up, as the trajectory plot).
/// `points` must not be empty.
TopView topView(const std::vector<Eigen::Vector3d>& points, int max_pixels);

}  // namespace omnimapper::report::detail
