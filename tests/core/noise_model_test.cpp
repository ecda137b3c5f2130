// Tests of omnimapper/core/graph/noise_model.h: R^T R = Omega for every
// constructor, whitened squared norms equal e^T Omega e, Jacobian whitening,
// and rejection (with a message) of NaN, non-symmetric, non-PD and zero-sigma input.
#include "omnimapper/core/graph/noise_model.h"

#include <gtest/gtest.h>

#include <limits>

#include "numeric_jacobian.h"

namespace omnimapper::core {
namespace {

using testing::Random;
using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// R recovered through the public whitening of the identity (R I = R), so the
// test does not depend on the sqrtInformation() accessor.
Eigen::MatrixXd whitenedIdentity(const NoiseModel& m) {
  RowMajorMatrix J = RowMajorMatrix::Identity(m.dim(), m.dim());
  m.whitenJacobianInPlace(J.data(), m.dim());
  return J;
}

Eigen::VectorXd whiten(const NoiseModel& m, Eigen::VectorXd e) {
  m.whitenInPlace(e.data());
  return e;
}

double relErr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1e-300, b.norm());
}

// Checks the invariants every valid model satisfies against a reference information matrix.
// `tol` is the relative accuracy expected of the information matrix (a model
// built from a covariance inherits the conditioning of the inverse).
void expectConsistent(const NoiseModel& m, const Eigen::MatrixXd& omega, Random& rng,
                      bool upper_triangular = true, double tol = 1e-12) {
  const int n = static_cast<int>(omega.rows());
  ASSERT_EQ(m.dim(), n);
  EXPECT_LT(relErr(m.information(), omega), tol);
  EXPECT_LT(relErr(m.covariance(), Eigen::MatrixXd(omega.inverse())), 1e-9);
  const Eigen::MatrixXd R = whitenedIdentity(m);
  EXPECT_LT(relErr(R.transpose() * R, omega), tol);
  if (upper_triangular) {
    EXPECT_EQ(R.triangularView<Eigen::StrictlyLower>().toDenseMatrix().norm(), 0.0) << R;
  }
  for (int i = 0; i < 20; ++i) {
    const Eigen::VectorXd e = rng.uniformVector(n, -3.0, 3.0);
    const Eigen::VectorXd r = whiten(m, e);
    const double chi2 = e.dot(omega * e);
    // Relative to |e|^2 |Omega|, not to chi2: e may lie along a weak direction
    // of an ill-conditioned Omega.
    EXPECT_NEAR(r.squaredNorm(), chi2, tol * std::max(1.0, e.squaredNorm() * omega.norm()));
    // Jacobian whitening is R J for a row-major dim x cols matrix.
    const int cols = 1 + i % 7;
    RowMajorMatrix J(n, cols);
    for (int c = 0; c < cols; ++c) J.col(c) = rng.uniformVector(n, -2.0, 2.0);
    const Eigen::MatrixXd expected = R * J;
    m.whitenJacobianInPlace(J.data(), cols);
    EXPECT_LT(relErr(J, expected), 1e-14);
  }
}

TEST(NoiseModelTest, FromSigmas) {
  Random rng(41);
  const Eigen::Vector3d sigmas(0.1, 2.0, 5.0);
  const auto m = NoiseModel::fromSigmas(sigmas);
  ASSERT_TRUE(m.ok()) << m.error();
  const Eigen::MatrixXd omega = sigmas.cwiseInverse().cwiseAbs2().asDiagonal();
  expectConsistent(*m, omega, rng);
  // Whitening divides by sigma.
  const Eigen::VectorXd r = whiten(*m, Eigen::Vector3d(1.0, 1.0, 1.0));
  EXPECT_NEAR(r[0], 10.0, 1e-14);
  EXPECT_NEAR(r[1], 0.5, 1e-15);
  EXPECT_NEAR(r[2], 0.2, 1e-15);
  EXPECT_NEAR(m->covariance()(2, 2), 25.0, 1e-13);
  // Tiny sigmas (high-precision priors) are fine.
  const auto tight = NoiseModel::fromSigmas(Eigen::Vector2d(1e-6, 1e-3));
  ASSERT_TRUE(tight.ok()) << tight.error();
  EXPECT_NEAR(tight->information()(0, 0), 1e12, 1e-3);
}

TEST(NoiseModelTest, Isotropic) {
  Random rng(42);
  const auto m = NoiseModel::isotropic(4, 0.5);
  ASSERT_TRUE(m.ok()) << m.error();
  expectConsistent(*m, 4.0 * Eigen::MatrixXd::Identity(4, 4), rng);
  EXPECT_FALSE(NoiseModel::isotropic(3, 0.0).ok());
  EXPECT_FALSE(NoiseModel::isotropic(3, -1.0).ok());
  EXPECT_FALSE(NoiseModel::isotropic(3, kNaN).ok());
}

TEST(NoiseModelTest, Unit) {
  Random rng(43);
  const NoiseModel m = NoiseModel::unit(6);
  expectConsistent(m, Eigen::MatrixXd::Identity(6, 6), rng);
  const Eigen::VectorXd e = rng.uniformVector(6, -1, 1);
  EXPECT_EQ((whiten(m, e) - e).norm(), 0.0);
}

TEST(NoiseModelTest, FromFullCovarianceAndInformation) {
  Random rng(44);
  for (int n : {1, 2, 3, 6, 15}) {
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::MatrixXd omega = rng.spd(n, 0.01, 1e4);
      const auto from_info = NoiseModel::fromInformation(omega);
      ASSERT_TRUE(from_info.ok()) << from_info.error();
      expectConsistent(*from_info, omega, rng);
      // From a covariance (conditioning 1e3: the model inverts it).
      const Eigen::MatrixXd sigma = rng.spd(n, 0.1, 100.0);
      const auto from_cov = NoiseModel::fromCovariance(sigma);
      ASSERT_TRUE(from_cov.ok()) << from_cov.error();
      EXPECT_LT(relErr(from_cov->covariance(), sigma), 1e-12);
      Eigen::MatrixXd omega_ref = sigma.inverse();
      omega_ref = 0.5 * (omega_ref + omega_ref.transpose());
      expectConsistent(*from_cov, omega_ref, rng, true, 1e-12);
    }
  }
}

TEST(NoiseModelTest, FromSqrtInformationAnySquareFullRank) {
  Random rng(45);
  // A general (not triangular) square-root information, as marginalisation produces.
  Eigen::MatrixXd R(3, 3);
  R << 2.0, 0.5, -1.0, 0.3, 1.5, 0.2, -0.4, 0.1, 3.0;
  const auto m = NoiseModel::fromSqrtInformation(R);
  ASSERT_TRUE(m.ok()) << m.error();
  expectConsistent(*m, R.transpose() * R, rng, /*upper_triangular=*/false);
  const Eigen::Vector3d e(1.0, -2.0, 0.5);
  EXPECT_LT((whiten(*m, e) - R * e).norm(), 1e-14);
  // Rank-deficient or malformed R is rejected.
  Eigen::MatrixXd singular = R;
  singular.row(2) = singular.row(0) + singular.row(1);
  EXPECT_FALSE(NoiseModel::fromSqrtInformation(singular).ok());
  Eigen::MatrixXd nan = R;
  nan(1, 1) = kNaN;
  EXPECT_FALSE(NoiseModel::fromSqrtInformation(nan).ok());
  EXPECT_FALSE(NoiseModel::fromSqrtInformation(Eigen::MatrixXd::Ones(2, 3)).ok());
}

TEST(NoiseModelTest, SqrtInformationAccessorReturnsTheStoredMatrix) {
  Random rng(46);
  const Eigen::MatrixXd omega = rng.spd(4);
  const auto m = NoiseModel::fromInformation(omega);
  ASSERT_TRUE(m.ok()) << m.error();
  const Eigen::MatrixXd R = m->sqrtInformation();
  EXPECT_LT((R - whitenedIdentity(*m)).norm(), 1e-15);
  EXPECT_LT(relErr(R.transpose() * R, omega), 1e-12);
}

TEST(NoiseModelTest, RejectsBadSigmas) {
  for (const Eigen::Vector3d& s :
       {Eigen::Vector3d(1.0, 0.0, 1.0), Eigen::Vector3d(1.0, -0.1, 1.0),
        Eigen::Vector3d(kNaN, 1.0, 1.0), Eigen::Vector3d(1.0, 1.0, kInf)}) {
    const auto m = NoiseModel::fromSigmas(s);
    EXPECT_FALSE(m.ok()) << s.transpose();
    EXPECT_FALSE(m.error().empty()) << s.transpose();
  }
  EXPECT_FALSE(NoiseModel::fromSigmas(Eigen::VectorXd()).ok());
}

TEST(NoiseModelTest, RejectsBadMatrices) {
  Random rng(47);
  const Eigen::MatrixXd good = rng.spd(3);
  Eigen::MatrixXd with_nan = good;
  with_nan(0, 1) = with_nan(1, 0) = kNaN;
  Eigen::MatrixXd with_inf = good;
  with_inf(2, 2) = kInf;
  Eigen::MatrixXd non_symmetric = good;
  non_symmetric(0, 2) += 0.5;
  Eigen::MatrixXd indefinite = Eigen::Vector3d(1.0, -1.0, 2.0).asDiagonal();
  Eigen::MatrixXd semidefinite = Eigen::Vector3d(1.0, 0.0, 2.0).asDiagonal();
  Eigen::MatrixXd rank_one = Eigen::Vector3d(1.0, 2.0, 3.0) * Eigen::RowVector3d(1.0, 2.0, 3.0);
  const Eigen::MatrixXd non_square = Eigen::MatrixXd::Identity(3, 2);
  struct Case {
    const char* what;
    Eigen::MatrixXd m;
  };
  for (const Case& c : {Case{"nan", with_nan}, Case{"inf", with_inf},
                        Case{"non-symmetric", non_symmetric}, Case{"indefinite", indefinite},
                        Case{"semidefinite", semidefinite}, Case{"rank one", rank_one},
                        Case{"non-square", non_square}, Case{"empty", Eigen::MatrixXd()}}) {
    const auto info = NoiseModel::fromInformation(c.m);
    EXPECT_FALSE(info.ok()) << "information " << c.what;
    EXPECT_FALSE(info.error().empty()) << "information " << c.what;
    const auto cov = NoiseModel::fromCovariance(c.m);
    EXPECT_FALSE(cov.ok()) << "covariance " << c.what;
    EXPECT_FALSE(cov.error().empty()) << "covariance " << c.what;
  }
  EXPECT_TRUE(NoiseModel::fromInformation(good).ok());
  EXPECT_TRUE(NoiseModel::fromCovariance(good).ok());
}

}  // namespace
}  // namespace omnimapper::core
