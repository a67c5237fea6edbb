#include "handsim/gfo/detail/small_cholesky.h"

#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace handsim::gfo::detail {
namespace {

TEST(PivotedCholesky, SolvesLikeEigenOnRandomSpdMatrices) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix<double, 6, 12> B;
    for (int i = 0; i < B.size(); ++i) B(i) = g(rng);
    B.row(trial % 6) *= 1e-3;  // uneven scales exercise the pivoting
    const Eigen::Matrix<double, 6, 6> A = B * B.transpose();
    PivotedCholesky<6> chol;
    const double ratio = chol.factor(A);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(A);
    const double true_ratio = eig.eigenvalues()(0) / eig.eigenvalues()(5);
    // The pivot ratio is an estimate of the eigenvalue ratio, within a modest factor.
    EXPECT_GT(ratio, true_ratio * 0.5);
    EXPECT_LT(ratio, true_ratio * 1e3);
    Eigen::Matrix<double, 6, 1> b;
    for (int i = 0; i < 6; ++i) b(i) = g(rng);
    Eigen::Matrix<double, 6, 1> x = b;
    chol.solve_in_place(x.data());
    EXPECT_LT((A * x - b).norm(), 1e-9 * b.norm() / true_ratio * 1e-3);
  }
}

TEST(PivotedCholesky, RankDeficientMatrixHasATinyRatio) {
  Eigen::Matrix<double, 6, 5> B = Eigen::Matrix<double, 6, 5>::Random();
  const Eigen::Matrix<double, 6, 6> A = B * B.transpose();  // rank 5
  PivotedCholesky<6> chol;
  EXPECT_LT(chol.factor(A), 1e-14);
}

}  // namespace
}  // namespace handsim::gfo::detail
