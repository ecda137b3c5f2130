// Scan Context, Kim & Kim, IROS 2018. Equation numbers refer to the paper.
#include "omnimapper/plugins/scan_context.h"

#include <cmath>

namespace omnimapper::plugins {

namespace {
constexpr double kTwoPi = 6.28318530717958647692;
}

ScanContext::ScanContext(const registration::Points& points, const ScanContextOptions& o) {
  desc_ = Eigen::MatrixXd::Zero(o.rings, o.sectors);
  // Eq. (1)-(2): bin (ring, sector) keeps the maximum height of its points.
  for (const Eigen::Vector3d& p : points) {
    const double r = std::hypot(p.x(), p.y());
    if (!(r < o.max_radius) || r <= 0.0) continue;
    const double angle = std::atan2(p.y(), p.x()) + kTwoPi / 2.0;  // [0, 2 pi]
    const int ring = std::min(o.rings - 1, static_cast<int>(r / o.max_radius * o.rings));
    const int sector = std::min(o.sectors - 1, static_cast<int>(angle / kTwoPi * o.sectors));
    desc_(ring, sector) = std::max(desc_(ring, sector), p.z() + o.height_offset);
  }
  ring_key_ = desc_.rowwise().mean();
}

ScanContext::Match ScanContext::match(const ScanContext& other) const {
  Match best;
  if (empty() || other.empty() || desc_.cols() != other.desc_.cols()) return best;
  const int sectors = static_cast<int>(desc_.cols());
  for (int shift = 0; shift < sectors; ++shift) {
    // Eq. (5): the mean over sector columns of 1 - cos(angle between the
    // columns), skipping columns empty in either scan; eq. (6): min over shifts.
    double sum = 0.0;
    int used = 0;
    for (int j = 0; j < sectors; ++j) {
      const auto a = desc_.col(j);
      const auto b = other.desc_.col((j + shift) % sectors);
      const double na = a.norm(), nb = b.norm();
      if (na <= 0.0 || nb <= 0.0) continue;
      sum += 1.0 - a.dot(b) / (na * nb);
      ++used;
    }
    if (used == 0) continue;
    const double d = sum / used;
    if (d < best.distance) {
      best.distance = d;
      // Column j of this scan matches column j + shift of the other: a point
      // at azimuth phi in this frame is at phi + shift * step in the other's,
      // so the other frame is this one turned by -shift * step.
      best.yaw = -shift * kTwoPi / sectors;
    }
  }
  return best;
}

}  // namespace omnimapper::plugins
