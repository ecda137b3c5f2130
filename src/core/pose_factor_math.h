// What the Pose2 and Pose3 variants of a factor have in common, so that one
// class template (between, position, pose-point factors) and the range-bearing
// factor are written once over the pose type. Private to src/core.
//
// Conventions: poses are T_world_base perturbed by the shared retraction
// T (+) d = (R Exp(d_rot), t + R d_t) (variable.h), so tangent vectors are
// (translation, rotation); Jacobians are row-major, as Factor::evaluate wants.
#pragma once

#include <Eigen/Core>
#include <string>

#include "omnimapper/core/graph/variable.h"
#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/math/so3.h"

namespace omnimapper::core::detail {

/// A row-major Jacobian block (Eigen has no row-major column vectors, so
/// callers only name blocks with at least two columns).
template <int Rows, int Cols>
using RowMat = Eigen::Matrix<double, Rows, Cols, Eigen::RowMajor>;

template <typename PoseT>
struct PoseKind;

template <>
struct PoseKind<Pose2> {
  static constexpr const char* kSuffix = "2";  // "BetweenPose2", "Position2", ...
  static VariableType pose() { return VariableType::pose2(); }
  static VariableType point() { return VariableType::point2(); }
  /// d(R(w) v)/dw at w = 0: J v, J the 90-degree rotation.
  static Eigen::Vector2d rotationDerivative(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }
};

template <>
struct PoseKind<Pose3> {
  static constexpr const char* kSuffix = "3";
  static VariableType pose() { return VariableType::pose3(); }
  static VariableType point() { return VariableType::point3(); }
  /// d(Exp(w) v)/dw at w = 0: -[v]x (Exp(w) v ~= v + w x v).
  static Eigen::Matrix3d rotationDerivative(const Eigen::Vector3d& v) { return -hat(v); }
};

/// Number of rotation coordinates in a pose's tangent: 1 for SE(2), 3 for SE(3).
template <typename PoseT>
constexpr int kRotationDim = PoseT::kTangentDim - PoseT::kPointDim;

/// "<base><2|3><tail>", e.g. factorName<Pose2>("BetweenPose", "Factor").
template <typename PoseT>
std::string factorName(const char* base, const char* tail = "") {
  return std::string(base) + PoseKind<PoseT>::kSuffix + tail;
}

/// A world point l seen from the sensor of a pose: p_b = T^-1 l in the base
/// frame, p = T_base_sensor^-1 p_b in the sensor frame, with dp/dx and dp/dl.
template <typename PoseT>
struct SensorPoint {
  using Point = typename PoseT::Point;
  static constexpr int kD = PoseT::kPointDim;

  SensorPoint(const PoseT& T_world_base, const PoseT& T_base_sensor, const Point& l)
      : T_wb(T_world_base),
        T_bs(T_base_sensor),
        p_base(T_world_base.transformTo(l)),
        p(T_base_sensor.transformTo(p_base)) {}

  /// dp/d(delta pose). p_b = R^T (l - t) under (R Exp(w), t + R rho) becomes
  /// Exp(-w) (p_b - rho), so dp_b/drho = -I and dp_b/dw = -rotationDerivative(p_b)
  /// (2D: (p_b.y, -p_b.x); 3D: [p_b]x); p = R_s^T (p_b - t_s) multiplies by R_s^T.
  Eigen::Matrix<double, kD, PoseT::kTangentDim> poseJacobian() const {
    const Eigen::Matrix<double, kD, kD> rs_t = T_bs.rotationMatrix().transpose();
    Eigen::Matrix<double, kD, PoseT::kTangentDim> J;
    J.template leftCols<kD>() = -rs_t;
    J.template rightCols<kRotationDim<PoseT>>() =
        -rs_t * PoseKind<PoseT>::rotationDerivative(p_base);
    return J;
  }
  /// dp/dl = R_s^T R^T.
  Eigen::Matrix<double, kD, kD> pointJacobian() const {
    return T_bs.rotationMatrix().transpose() * T_wb.rotationMatrix().transpose();
  }

  PoseT T_wb;  // T_world_base
  PoseT T_bs;  // T_base_sensor
  Point p_base;
  Point p;
};

}  // namespace omnimapper::core::detail
