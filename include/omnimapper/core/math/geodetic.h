// Geodetic coordinates: WGS84 latitude/longitude/altitude to a local
// east-north-up (ENU) frame and back, exactly (through Earth-centred,
// Earth-fixed coordinates), so GPS fixes from a reader and positions from the
// simulator agree to well below a millimetre over any dataset's extent.
//
// Units: degrees for latitude and longitude, metres for altitude (above the
// WGS84 ellipsoid) and for every Cartesian coordinate. Pure functions, safe
// from any thread.
#pragma once

#include <Eigen/Core>

namespace omnimapper::core {

struct Geodetic {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;
};

/// WGS84 geodetic to ECEF (metres).
Eigen::Vector3d geodeticToEcef(const Geodetic& g);
/// ECEF to WGS84 geodetic (iterative, converged to < 1e-9 m anywhere near the surface).
Geodetic ecefToGeodetic(const Eigen::Vector3d& ecef);

/// A local ENU tangent frame anchored at `origin` (x east, y north, z up).
class LocalEnu {
 public:
  explicit LocalEnu(const Geodetic& origin);
  const Geodetic& origin() const { return origin_; }
  Eigen::Vector3d toEnu(const Geodetic& g) const;
  Geodetic toGeodetic(const Eigen::Vector3d& enu) const;

 private:
  Geodetic origin_;
  Eigen::Vector3d origin_ecef_;
  Eigen::Matrix3d R_enu_ecef_;
};

}  // namespace omnimapper::core
