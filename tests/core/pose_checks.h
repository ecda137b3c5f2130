// Checks of the pose types written once for core::Pose2 and core::Pose3, which
// share the group API (operator*, between, inverse, Log, isApprox, matrix) and
// core::interpolate: the pose2/pose3 tests call them with their own seeds.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <type_traits>

#include "numeric_jacobian.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::testing {

template <typename Pose>
::testing::AssertionResult posesNear(const Pose& a, const Pose& b, double tol) {
  if (a.isApprox(b, tol)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\n" << a.matrix() << "\nvs\n" << b.matrix();
}

/// Dimension of the points a Pose acts on.
template <typename Pose>
constexpr int kPointDim = std::is_same_v<Pose, core::Pose2> ? 2 : 3;

/// Composition on `trials` random triples: it is the matrix product and
/// associative; `extra(a * b)` adds the type's own checks on each product.
template <typename Pose, typename Extra>
void expectComposeMatchesMatrices(Random& rng, int trials, Extra extra) {
  for (int i = 0; i < trials; ++i) {
    const Pose a = rng.pose<Pose>(), b = rng.pose<Pose>(), c = rng.pose<Pose>();
    EXPECT_LT(((a * b).matrix() - a.matrix() * b.matrix()).norm(), 1e-12);
    EXPECT_TRUE(posesNear((a * b) * c, a * (b * c), 1e-12));
    extra(a * b);
  }
}

/// inverse() and between() on `trials` random pairs: a * a^-1 = a^-1 * a = I,
/// the matrix inverse, between(a, b) = a^-1 b and a * between(a, b) = b.
template <typename Pose>
void expectInverseAndBetween(Random& rng, int trials) {
  for (int i = 0; i < trials; ++i) {
    const Pose a = rng.pose<Pose>(), b = rng.pose<Pose>();
    EXPECT_TRUE(posesNear(a * a.inverse(), Pose(), 1e-12));
    EXPECT_TRUE(posesNear(a.inverse() * a, Pose(), 1e-12));
    EXPECT_LT((a.inverse().matrix() - a.matrix().inverse()).norm(), 1e-12);
    EXPECT_TRUE(posesNear(a.between(b), a.inverse() * b, 1e-12));
    EXPECT_TRUE(posesNear(a * a.between(b), b, 1e-12));
  }
}

/// T * p is the homogeneous matrix product and transformTo is its inverse
/// (= T^-1 * p), on `trials` random poses and points within 10 m.
template <typename Pose>
void expectActionAndTransformToAreInverse(Random& rng, int trials) {
  constexpr int D = kPointDim<Pose>;
  for (int i = 0; i < trials; ++i) {
    const Pose T = rng.pose<Pose>();
    const Eigen::Matrix<double, D, 1> p = rng.vec<D>(10.0);
    EXPECT_LT((T * p - (T.matrix() * p.homogeneous()).template head<D>()).norm(), 1e-12);
    EXPECT_LT((T.transformTo(T * p) - p).norm(), 1e-12);
    EXPECT_LT((T * T.transformTo(p) - p).norm(), 1e-12);
    EXPECT_LT((T.transformTo(p) - T.inverse() * p).norm(), 1e-12);
  }
}

/// Exp(Log(T)) = T on `trials` random poses with rotations up to pi.
template <typename Pose>
void expectExpOfLog(Random& rng, int trials) {
  for (int i = 0; i < trials; ++i) {
    const Pose T = rng.pose<Pose>(5.0, M_PI);
    EXPECT_TRUE(posesNear(Pose::Exp(T.Log()), T, 1e-11));
  }
}

/// interpolate(a, b, alpha) on `trials` random pairs: the endpoints, and the
/// constant-twist path (the midpoint splits the motion into two equal halves;
/// alpha scales the Log of the motion).
template <typename Pose>
void expectGeodesicInterpolation(Random& rng, int trials) {
  for (int i = 0; i < trials; ++i) {
    const Pose a = rng.pose<Pose>(), b = a * rng.pose<Pose>(2.0, 2.5);
    EXPECT_TRUE(posesNear(interpolate(a, b, 0.0), a, 1e-12));
    EXPECT_TRUE(posesNear(interpolate(a, b, 1.0), b, 1e-10));
    const Pose m = interpolate(a, b, 0.5);
    EXPECT_TRUE(posesNear(a.between(m), m.between(b), 1e-10));
    EXPECT_LT((a.between(m).Log() - 0.5 * a.between(b).Log()).norm(), 1e-10);
    const Pose q = interpolate(a, b, 0.25);
    EXPECT_LT((a.between(q).Log() - 0.25 * a.between(b).Log()).norm(), 1e-10);
  }
}

/// interpolate(t0, a, t1, b, t) on `trials` random pairs 0.1 s apart at Unix
/// time stamps (alpha must come from the exact nanosecond difference): the
/// endpoints, a quarter of the way, and constant velocity one interval beyond
/// either end.
template <typename Pose>
void expectInterpolationInTime(Random& rng, int trials) {
  const core::Timestamp t0(1305031102175304000LL);
  const core::Timestamp t1(t0.nanoseconds() + 100000000);  // +0.1 s
  const auto at = [](core::Timestamp t, std::int64_t dt_ns) {
    return core::Timestamp(t.nanoseconds() + dt_ns);
  };
  for (int i = 0; i < trials; ++i) {
    const Pose a = rng.pose<Pose>(), b = a * rng.pose<Pose>(1.0, 1.0);
    EXPECT_TRUE(posesNear(interpolate(t0, a, t1, b, t0), a, 1e-12));
    EXPECT_TRUE(posesNear(interpolate(t0, a, t1, b, t1), b, 1e-10));
    EXPECT_TRUE(
        posesNear(interpolate(t0, a, t1, b, at(t0, 25000000)), interpolate(a, b, 0.25), 1e-10));
    // One more interval continues with the same motion, one before t0 undoes it.
    EXPECT_TRUE(posesNear(interpolate(t0, a, t1, b, at(t1, 100000000)), b * a.between(b), 1e-10));
    EXPECT_TRUE(posesNear(interpolate(t0, a, t1, b, at(t0, -100000000)), a * a.between(b).inverse(),
                          1e-10));
  }
}

}  // namespace omnimapper::testing
