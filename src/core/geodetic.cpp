#include "omnimapper/core/math/geodetic.h"

#include <cmath>

namespace omnimapper::core {

namespace {

// WGS84 defining constants (NIMA TR8350.2, table 3.1).
constexpr double kA = 6378137.0;
constexpr double kF = 1.0 / 298.257223563;
constexpr double kE2 = kF * (2.0 - kF);  // first eccentricity squared
constexpr double kDegToRad = M_PI / 180.0;

}  // namespace

Eigen::Vector3d geodeticToEcef(const Geodetic& g) {
  const double lat = g.latitude_deg * kDegToRad, lon = g.longitude_deg * kDegToRad;
  const double s = std::sin(lat), c = std::cos(lat);
  const double n = kA / std::sqrt(1.0 - kE2 * s * s);  // prime-vertical radius
  return {(n + g.altitude_m) * c * std::cos(lon), (n + g.altitude_m) * c * std::sin(lon),
          (n * (1.0 - kE2) + g.altitude_m) * s};
}

Geodetic ecefToGeodetic(const Eigen::Vector3d& ecef) {
  // Fixed-point iteration on latitude (Heiskanen & Moritz, "Physical Geodesy",
  // eq. 5-27); it converges quadratically for points near the ellipsoid, and a
  // few extra rounds cost nothing.
  const double p = std::hypot(ecef.x(), ecef.y());
  const double lon = std::atan2(ecef.y(), ecef.x());
  double lat = std::atan2(ecef.z(), p * (1.0 - kE2));
  double h = 0.0;
  for (int i = 0; i < 10; ++i) {
    const double s = std::sin(lat);
    const double n = kA / std::sqrt(1.0 - kE2 * s * s);
    h = p / std::cos(lat) - n;
    const double next = std::atan2(ecef.z(), p * (1.0 - kE2 * n / (n + h)));
    const bool converged = std::abs(next - lat) < 1e-15;
    lat = next;
    if (converged) break;
  }
  return {lat / kDegToRad, lon / kDegToRad, h};
}

LocalEnu::LocalEnu(const Geodetic& origin) : origin_(origin), origin_ecef_(geodeticToEcef(origin)) {
  const double lat = origin.latitude_deg * kDegToRad, lon = origin.longitude_deg * kDegToRad;
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  R_enu_ecef_ << -so, co, 0.0,  //
      -sl * co, -sl * so, cl,   //
      cl * co, cl * so, sl;
}

Eigen::Vector3d LocalEnu::toEnu(const Geodetic& g) const {
  return R_enu_ecef_ * (geodeticToEcef(g) - origin_ecef_);
}

Geodetic LocalEnu::toGeodetic(const Eigen::Vector3d& enu) const {
  return ecefToGeodetic(origin_ecef_ + R_enu_ecef_.transpose() * enu);
}

}  // namespace omnimapper::core
