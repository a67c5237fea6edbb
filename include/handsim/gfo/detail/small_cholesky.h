// Pivoted Cholesky of a small symmetric positive semi-definite matrix, N fixed (3 for the
// Schur complement of W W^T), with plain loops that the compiler unrolls: for such sizes Eigen's
// general triangular solves cost several times the arithmetic. Internal to gfo (public only so that
// solver objects can hold it inline).
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

#include "handsim/gfo/detail/lanes.h"

namespace handsim::gfo::detail {

// Triangular solves in place, L in the lower triangle of l, with the inverses of its
// diagonal (divisions are slow: the solves multiply by them): L y = b, L^T x = y, and
// both, L L^T x = b. T: double, or Lane for kLanes independent systems at once.
template <int N, class T>
void solve_lower_in_place(const T (&l)[N][N], const T (&inv_diag)[N], T* b) {
  for (int i = 0; i < N; ++i) {
    T v = b[i];
    for (int j = 0; j < i; ++j) v -= l[i][j] * b[j];
    b[i] = v * inv_diag[i];
  }
}
template <int N, class T>
void solve_upper_in_place(const T (&l)[N][N], const T (&inv_diag)[N], T* b) {
  for (int i = N - 1; i >= 0; --i) {
    T v = b[i];
    for (int j = i + 1; j < N; ++j) v -= l[j][i] * b[j];
    b[i] = v * inv_diag[i];
  }
}
template <int N, class T>
void solve_llt_in_place(const T (&l)[N][N], const T (&inv_diag)[N], T* b) {
  solve_lower_in_place<N, T>(l, inv_diag, b);
  solve_upper_in_place<N, T>(l, inv_diag, b);
}

template <int N>
class PivotedCholesky {
 public:
  // Factorises P A P^T = L L^T with the largest remaining diagonal as pivot. Returns the
  // ratio of the last to the first pivot, an estimate of lambda_min / lambda_max (0 if
  // the matrix is not positive definite).
  template <class Matrix>
  double factor(const Matrix& A) {
    for (int i = 0; i < N; ++i) {
      perm_[i] = i;
      for (int j = 0; j < N; ++j) l_[i][j] = A(i, j);
    }
    double first = 0;
    double last = 0;
    last_pivot_ = 0;
    for (int k = 0; k < N; ++k) {
      int p = k;
      for (int i = k + 1; i < N; ++i)
        if (l_[i][i] > l_[p][p]) p = i;
      if (p != k) {
        std::swap(perm_[k], perm_[p]);
        for (int j = 0; j < N; ++j) std::swap(l_[k][j], l_[p][j]);
        for (int i = 0; i < N; ++i) std::swap(l_[i][k], l_[i][p]);
      }
      const double pivot = l_[k][k];
      if (k == 0) first = pivot;
      last = pivot;
      last_pivot_ = pivot;
      if (!(pivot > 0)) return 0;
      const double d = std::sqrt(pivot);
      l_[k][k] = d;
      inv_diag_[k] = 1.0 / d;  // divisions are slow: the solves multiply by this
      for (int i = k + 1; i < N; ++i) l_[i][k] *= inv_diag_[k];
      // The whole trailing block, both triangles: a later pivot swap reads either.
      for (int j = k + 1; j < N; ++j)
        for (int i = k + 1; i < N; ++i) l_[i][j] -= l_[i][k] * l_[j][k];
    }
    return first > 0 ? last / first : 0;
  }

  // The smallest pivot (the last one): an estimate of lambda_min.
  double last_pivot() const { return last_pivot_; }

  // Solves A x = b in place for one column of N values.
  void solve_in_place(double* b) const {
    double y[N];
    for (int i = 0; i < N; ++i) y[i] = b[perm_[i]];
    solve_llt_in_place<N>(l_, inv_diag_, y);
    for (int i = 0; i < N; ++i) b[perm_[i]] = y[i];
  }

 private:
  double l_[N][N];  // lower triangle: L (upper part is scratch)
  double inv_diag_[N];
  double last_pivot_ = 0;
  int perm_[N];
};

// Cholesky L L^T of a small symmetric positive definite matrix, N fixed, without pivoting
// (backward stable for positive definite matrices, and accurate on the well-scaled ones
// the exact solver gives it), from the lower triangle only. T = Lane factors kLanes
// matrices at once.
template <int N, class T = double>
class Cholesky {
 public:
  // False if a pivot is not positive (the matrix is not numerically positive definite;
  // for lanes, in any lane).
  bool factor(const T (&a)[N][N]) {
    for (int k = 0; k < N; ++k) {
      T pivot = a[k][k];
      for (int j = 0; j < k; ++j) pivot -= l_[k][j] * l_[k][j];
      if (!all_positive(pivot)) return false;
      const T d = sqrt_of(pivot);
      l_[k][k] = d;
      inv_diag_[k] = 1.0 / d;
      for (int i = k + 1; i < N; ++i) {
        T v = a[i][k];
        for (int j = 0; j < k; ++j) v -= l_[i][j] * l_[k][j];
        l_[i][k] = v * inv_diag_[k];
      }
    }
    return true;
  }

  // Solves A x = b in place for one column of N values.
  void solve_in_place(T* b) const { solve_llt_in_place<N, T>(l_, inv_diag_, b); }
  // The two halves of that solve: L y = b, and L^T x = y.
  void solve_lower(T* b) const { solve_lower_in_place<N, T>(l_, inv_diag_, b); }
  void solve_upper(T* b) const { solve_upper_in_place<N, T>(l_, inv_diag_, b); }
  // L's entries (i > j) and the inverses of its diagonal, for solves on whole blocks.
  const T& lower(int i, int j) const { return l_[i][j]; }
  const T& inv_diag(int i) const { return inv_diag_[i]; }

 private:
  T l_[N][N] = {};  // lower triangle: L
  T inv_diag_[N] = {};
};

}  // namespace handsim::gfo::detail
