// Scan Context (Kim & Kim, "Scan Context: Egocentric Spatial Descriptor for
// Place Recognition within 3D Point Cloud Map", IROS 2018): a polar grid
// around the sensor, `rings` x `sectors` bins out to `max_radius`, each bin
// holding the highest point in it (z + height_offset, so the ground is >= 0;
// 0 = empty). The ring key (mean of each ring) is rotation invariant and
// ranks candidates; the column-shift search gives the distance (eq. 5-6) and
// the yaw between two scans of the same place.
// Plain value type; thread-safe (const).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "omnimapper/registration/cloud.h"

namespace omnimapper::plugins {

struct ScanContextOptions {
  int rings = 20;
  int sectors = 60;
  double max_radius = 80.0;    ///< m
  double height_offset = 2.0;  ///< m added to z (the sensor's height above the ground)
};

class ScanContext {
 public:
  ScanContext() = default;
  /// The descriptor of `points` (sensor frame: z up, x forward).
  ScanContext(const registration::Points& points, const ScanContextOptions& options);

  const Eigen::MatrixXd& matrix() const { return desc_; }  ///< rings x sectors
  const Eigen::VectorXd& ringKey() const { return ring_key_; }
  bool empty() const { return desc_.size() == 0; }

  struct Match {
    double distance = 1.0;  ///< 0 (same) .. 1 (unrelated)
    double yaw = 0.0;       ///< rad: T_this_other ~ Rz(yaw)
  };
  /// The best column shift of `other` against this descriptor.
  Match match(const ScanContext& other) const;

 private:
  Eigen::MatrixXd desc_;
  Eigen::VectorXd ring_key_;
};

}  // namespace omnimapper::plugins
