#include "handsim/gfo/detail/small_cholesky.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Dense>

namespace handsim::gfo::detail {
namespace {

// B B^T for a standard normal N x K matrix B whose row `row` is multiplied by `scale`.
template <int N, int K>
Eigen::Matrix<double, N, N> random_spd(std::mt19937_64& rng, int row, double scale) {
  std::normal_distribution<double> g;
  Eigen::Matrix<double, N, K> B;
  for (int i = 0; i < B.size(); ++i) B(i) = g(rng);
  B.row(row) *= scale;
  return B * B.transpose();
}

TEST(PivotedCholesky, SolvesLikeEigenOnRandomSpdMatrices) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 200; ++trial) {
    // Uneven scales exercise the pivoting.
    const Eigen::Matrix<double, 6, 6> A = random_spd<6, 12>(rng, trial % 6, 1e-3);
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

TEST(Cholesky, SolvesFromTheLowerTriangleOnRandomSpdMatrices) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 200; ++trial) {
    // A large diagonal entry, as the exact solver's blocks have.
    const Eigen::Matrix4d A = random_spd<4, 8>(rng, trial % 4, 1e4);
    double a[4][4];
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) a[i][j] = j <= i ? A(i, j) : std::nan("");  // upper unread
    Cholesky<4> chol;
    ASSERT_TRUE(chol.factor(a));
    Eigen::Vector4d b;
    for (int i = 0; i < 4; ++i) b(i) = g(rng);
    Eigen::Vector4d x = b;
    chol.solve_in_place(x.data());
    const Eigen::Vector4d ref = A.llt().solve(b);
    EXPECT_LT((x - ref).norm(), 1e-8 * ref.norm());
  }
}

TEST(Cholesky, RefusesMatricesThatAreNotPositiveDefinite) {
  double semi[3][3] = {{1, 0, 0}, {1, 1, 0}, {0, 0, 1}};  // [[1,1,0],[1,1,0],[0,0,1]]: singular
  Cholesky<3> chol;
  EXPECT_FALSE(chol.factor(semi));
  double indefinite[3][3] = {{1, 0, 0}, {0, -1, 0}, {0, 0, 1}};
  EXPECT_FALSE(chol.factor(indefinite));
  double nan[3][3] = {{std::nan(""), 0, 0}, {0, 1, 0}, {0, 0, 1}};
  EXPECT_FALSE(chol.factor(nan));
}

}  // namespace
}  // namespace handsim::gfo::detail
