// NoiseModel: a zero-mean Gaussian on a residual, stored as its upper
// triangular square-root information R (R^T R = Omega = Sigma^-1).
//
// Whitening maps an error e to r = R e, so that |r|^2 = e^T Omega e is the
// chi-square contribution g2o reports. Construction validates the input: a
// matrix with NaN/Inf, a non-symmetric matrix, or one that is not positive
// definite is rejected with a message (Result), never silently used.
#pragma once

#include <Eigen/Core>
#include <string>

#include "omnimapper/core/base/status.h"

namespace omnimapper::core {

class NoiseModel {
 public:
  /// Isotropic/diagonal model from standard deviations (units of the residual).
  static Result<NoiseModel> fromSigmas(const Eigen::VectorXd& sigmas);
  static Result<NoiseModel> isotropic(int dim, double sigma);
  /// Full covariance matrix Sigma (symmetric positive definite).
  static Result<NoiseModel> fromCovariance(const Eigen::MatrixXd& covariance);
  /// Full information matrix Omega (symmetric positive definite).
  static Result<NoiseModel> fromInformation(const Eigen::MatrixXd& information);
  /// Unit information (whitening is the identity).
  static NoiseModel unit(int dim);
  /// Square-root information given directly (any square R with full rank;
  /// used by linearised priors from marginalisation).
  static Result<NoiseModel> fromSqrtInformation(const Eigen::MatrixXd& sqrt_information);

  using SqrtInformation = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  NoiseModel() = default;
  int dim() const { return static_cast<int>(sqrt_info_.rows()); }
  const SqrtInformation& sqrtInformation() const { return sqrt_info_; }
  Eigen::MatrixXd information() const { return sqrt_info_.transpose() * sqrt_info_; }
  Eigen::MatrixXd covariance() const;

  /// r = R e in place (e has dim() entries). Allocation-free.
  void whitenInPlace(double* e) const;
  /// J = R J in place for a dim() x cols row-major matrix. Allocation-free.
  void whitenJacobianInPlace(double* jacobian, int cols) const;

 private:
  explicit NoiseModel(Eigen::MatrixXd sqrt_info);
  // Row-major copy of R for the allocation-free loops; R is upper triangular
  // when built from sigmas/covariance/information.
  SqrtInformation sqrt_info_;
  bool upper_triangular_ = true;
};

}  // namespace omnimapper::core
