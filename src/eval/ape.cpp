#include "omnimapper/eval/ape.h"

#include <cmath>

#include "omnimapper/core/math/so3.h"

namespace omnimapper::eval {

namespace {
constexpr double kRadToDeg = 57.295779513082320876798;  // 180 / pi
}  // namespace

ApeResult computeApe(const MatchedPoses& poses) {
  ApeResult r;
  const std::size_t n = poses.size();
  r.stamps = poses.stamps;
  r.translation_errors.reserve(n);
  r.rotation_errors_deg.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    r.translation_errors.push_back((poses.est[i].translation() - poses.gt[i].translation()).norm());
    // The rotation of E = P^-1 Q (evo's ape_base, Kümmerle's notation).
    const Eigen::Quaterniond e = poses.est[i].rotation().conjugate() * poses.gt[i].rotation();
    r.rotation_errors_deg.push_back(core::logQuaternion(e).norm() * kRadToDeg);
  }
  r.translation = computeStats(r.translation_errors);
  r.rotation_deg = computeStats(r.rotation_errors_deg);
  return r;
}

}  // namespace omnimapper::eval
