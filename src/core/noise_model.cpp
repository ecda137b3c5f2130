#include "omnimapper/core/graph/noise_model.h"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <cmath>
#include <sstream>
#include <vector>

namespace omnimapper::core {

namespace {

std::string describe(const Eigen::MatrixXd& m) {
  std::ostringstream os;
  Eigen::IOFormat fmt(6, Eigen::DontAlignCols, ", ", "; ", "", "", "[", "]");
  os << m.format(fmt);
  return os.str();
}

Status checkSquareSymmetricFinite(const Eigen::MatrixXd& m, const char* what) {
  if (m.rows() == 0 || m.rows() != m.cols()) {
    return Status::Error(std::string(what) + " must be a non-empty square matrix, got " +
                         std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
  }
  if (!m.allFinite()) return Status::Error(std::string(what) + " has NaN or Inf entries: " + describe(m));
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    return Status::Error(std::string(what) + " is not symmetric: " + describe(m));
  }
  return Status::Ok();
}

}  // namespace

NoiseModel::NoiseModel(Eigen::MatrixXd sqrt_info) : sqrt_info_(std::move(sqrt_info)) {
  const Eigen::Index n = sqrt_info_.rows();
  upper_triangular_ = true;
  for (Eigen::Index i = 1; i < n && upper_triangular_; ++i)
    for (Eigen::Index j = 0; j < i; ++j)
      if (sqrt_info_(i, j) != 0.0) {
        upper_triangular_ = false;
        break;
      }
}

Result<NoiseModel> NoiseModel::fromSigmas(const Eigen::VectorXd& sigmas) {
  if (sigmas.size() == 0) return Status::Error("noise sigmas must not be empty");
  for (Eigen::Index i = 0; i < sigmas.size(); ++i) {
    if (!std::isfinite(sigmas[i]) || sigmas[i] <= 0.0) {
      return Status::Error("noise sigma " + std::to_string(i) + " must be finite and > 0, got " +
                           std::to_string(sigmas[i]));
    }
  }
  return NoiseModel(Eigen::MatrixXd(sigmas.cwiseInverse().asDiagonal()));
}

Result<NoiseModel> NoiseModel::isotropic(int dim, double sigma) {
  if (dim <= 0) return Status::Error("noise dimension must be > 0");
  return fromSigmas(Eigen::VectorXd::Constant(dim, sigma));
}

NoiseModel NoiseModel::unit(int dim) { return NoiseModel(Eigen::MatrixXd::Identity(dim, dim)); }

Result<NoiseModel> NoiseModel::fromInformation(const Eigen::MatrixXd& information) {
  if (Status s = checkSquareSymmetricFinite(information, "information matrix"); !s.ok()) return s;
  // Omega = L L^T (Cholesky), so R = L^T is upper triangular with R^T R = Omega.
  Eigen::LLT<Eigen::MatrixXd> llt(information);
  if (llt.info() != Eigen::Success) {
    return Status::Error("information matrix is not positive definite: " + describe(information));
  }
  Eigen::MatrixXd r = llt.matrixU();
  const double max_diag = r.diagonal().cwiseAbs().maxCoeff();
  if (!(r.diagonal().minCoeff() > 1e-12 * max_diag)) {
    return Status::Error("information matrix is not positive definite (singular): " +
                         describe(information));
  }
  return NoiseModel(std::move(r));
}

Result<NoiseModel> NoiseModel::fromCovariance(const Eigen::MatrixXd& covariance) {
  if (Status s = checkSquareSymmetricFinite(covariance, "covariance matrix"); !s.ok()) return s;
  Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() != Eigen::Success || !(llt.matrixL().toDenseMatrix().diagonal().minCoeff() > 0.0)) {
    return Status::Error("covariance matrix is not positive definite: " + describe(covariance));
  }
  Eigen::MatrixXd info = llt.solve(Eigen::MatrixXd::Identity(covariance.rows(), covariance.cols()));
  info = 0.5 * (info + info.transpose()).eval();
  return fromInformation(info);
}

Result<NoiseModel> NoiseModel::fromSqrtInformation(const Eigen::MatrixXd& sqrt_information) {
  if (sqrt_information.rows() == 0 || !sqrt_information.allFinite()) {
    return Status::Error("square-root information must be non-empty and finite");
  }
  // The header's contract: square and full rank. A non-square R would be
  // read as its leading dim x dim block by the whitening loops; a singular one
  // gives a degenerate (semi-definite) information R^T R.
  if (sqrt_information.rows() != sqrt_information.cols()) {
    return Status::Error("square-root information must be square, got " +
                         std::to_string(sqrt_information.rows()) + "x" +
                         std::to_string(sqrt_information.cols()));
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(sqrt_information);
  qr.setThreshold(1e-12);
  if (qr.rank() < sqrt_information.rows()) {
    return Status::Error("square-root information is rank deficient (rank " +
                         std::to_string(qr.rank()) + " of " +
                         std::to_string(sqrt_information.rows()) + "): " +
                         describe(sqrt_information));
  }
  return NoiseModel(sqrt_information);
}

Eigen::MatrixXd NoiseModel::covariance() const {
  const Eigen::MatrixXd info = information();
  return info.llt().solve(Eigen::MatrixXd::Identity(info.rows(), info.cols()));
}

void NoiseModel::whitenInPlace(double* e) const {
  const int n = dim();
  if (upper_triangular_) {
    // Row i of R only reads e[j >= i], so increasing i can overwrite in place.
    for (int i = 0; i < n; ++i) {
      double s = 0.0;
      for (int j = i; j < n; ++j) s += sqrt_info_(i, j) * e[j];
      e[i] = s;
    }
    return;
  }
  std::vector<double> tmp(e, e + n);
  for (int i = 0; i < n; ++i) {
    double s = 0.0;
    for (int j = 0; j < n; ++j) s += sqrt_info_(i, j) * tmp[j];
    e[i] = s;
  }
}

void NoiseModel::whitenJacobianInPlace(double* jacobian, int cols) const {
  const int n = dim();
  if (upper_triangular_) {
    for (int i = 0; i < n; ++i) {
      for (int c = 0; c < cols; ++c) {
        double s = 0.0;
        for (int j = i; j < n; ++j) s += sqrt_info_(i, j) * jacobian[j * cols + c];
        jacobian[i * cols + c] = s;
      }
    }
    return;
  }
  std::vector<double> tmp(jacobian, jacobian + n * cols);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < cols; ++c) {
      double s = 0.0;
      for (int j = 0; j < n; ++j) s += sqrt_info_(i, j) * tmp[j * cols + c];
      jacobian[i * cols + c] = s;
    }
}

}  // namespace omnimapper::core
