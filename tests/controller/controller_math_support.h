// Shared helpers for the controller-math tests (independent references; not library code).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <complex>
#include <stdexcept>
#include <string>

namespace skein::controller::testing {

// DARE  P = Q + A'PA - A'PB (R + B'PB)^{-1} B'PA  by the stable invariant subspace of the
// symplectic matrix (needs A invertible): Z = [[A + G A^-T Q, -G A^-T], [-A^-T Q, A^-T]],
// G = B R^-1 B'. P = X2 X1^-1 from the eigenvectors with |lambda| < 1.
inline Eigen::MatrixXd dare_by_symplectic_eigenvectors(const Eigen::MatrixXd& A,
                                                       const Eigen::MatrixXd& B,
                                                       const Eigen::MatrixXd& Q,
                                                       const Eigen::MatrixXd& R) {
  const int n = static_cast<int>(A.rows());
  const Eigen::MatrixXd Ait = A.inverse().transpose();
  const Eigen::MatrixXd G = B * R.inverse() * B.transpose();
  Eigen::MatrixXd Z(2 * n, 2 * n);
  Z << A + G * Ait * Q, -G * Ait, -Ait * Q, Ait;
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(Z.cast<std::complex<double>>());
  Eigen::MatrixXcd X(2 * n, n);
  int k = 0;
  for (int i = 0; i < 2 * n; ++i)
    if (std::abs(es.eigenvalues()(i)) < 1.0) {
      if (k == n) throw std::runtime_error("more than n stable eigenvalues");
      X.col(k++) = es.eigenvectors().col(i);
    }
  if (k != n) throw std::runtime_error("fewer than n stable eigenvalues");
  const Eigen::MatrixXcd P = X.bottomRows(n) * X.topRows(n).inverse();
  return P.real();
}

template <typename F>
void expect_invalid(F&& f, const std::string& name, const std::string& value) {
  try {
    f();
    ADD_FAILURE() << "expected std::invalid_argument naming " << name;
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(name), std::string::npos)
        << "message: " << msg << " (wanted " << name << ")";
    EXPECT_NE(msg.find(value), std::string::npos)
        << "message: " << msg << " (wanted " << value << ")";
  }
}

}  // namespace skein::controller::testing
