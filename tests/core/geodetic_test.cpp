// core::geodetic: ECEF round trips, the ENU frame's axes, and known values.
#include "omnimapper/core/math/geodetic.h"

#include <gtest/gtest.h>

namespace omnimapper::core {
namespace {

TEST(Geodetic, EcefOfKnownPoints) {
  // On the equator at the prime meridian the ECEF point is (a + h, 0, 0).
  const Eigen::Vector3d e = geodeticToEcef({0.0, 0.0, 100.0});
  EXPECT_NEAR(e.x(), 6378237.0, 1e-6);
  EXPECT_NEAR(e.y(), 0.0, 1e-6);
  EXPECT_NEAR(e.z(), 0.0, 1e-6);
  // At the pole: z = b = a (1 - f).
  const Eigen::Vector3d pole = geodeticToEcef({90.0, 0.0, 0.0});
  EXPECT_NEAR(pole.z(), 6356752.314245, 1e-5);
}

TEST(Geodetic, EcefRoundTrip) {
  for (const Geodetic& g : {Geodetic{37.5665, 126.978, 38.0}, Geodetic{-33.87, 151.21, -12.0},
                           Geodetic{78.2, -15.6, 1500.0}, Geodetic{0.001, 179.999, 0.0}}) {
    const Geodetic back = ecefToGeodetic(geodeticToEcef(g));
    EXPECT_NEAR(back.latitude_deg, g.latitude_deg, 1e-11);
    EXPECT_NEAR(back.longitude_deg, g.longitude_deg, 1e-11);
    EXPECT_NEAR(back.altitude_m, g.altitude_m, 1e-6);
  }
}

TEST(Geodetic, LocalEnuAxesAndRoundTrip) {
  const LocalEnu enu({37.5, 127.0, 50.0});
  EXPECT_LT(enu.toEnu(enu.origin()).norm(), 1e-9);
  // A small step north raises y only; one east raises x only; up raises z.
  const Eigen::Vector3d north = enu.toEnu({37.5001, 127.0, 50.0});
  EXPECT_NEAR(north.y(), 11.09, 0.05);  // ~111 km per degree of latitude
  EXPECT_NEAR(north.x(), 0.0, 1e-6);
  const Eigen::Vector3d east = enu.toEnu({37.5, 127.0001, 50.0});
  EXPECT_GT(east.x(), 8.0);
  EXPECT_NEAR(east.y(), 0.0, 1e-3);
  EXPECT_NEAR(enu.toEnu({37.5, 127.0, 60.0}).z(), 10.0, 1e-6);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(1234.5, -876.25, 3.5),
                                  Eigen::Vector3d(-20000.0, 15000.0, -40.0)}) {
    EXPECT_LT((enu.toEnu(enu.toGeodetic(p)) - p).norm(), 1e-6);
  }
}

}  // namespace
}  // namespace omnimapper::core
