// Private to gfo: the stages of the exact solver's interior-point method (see
// exact_solver.h for the problem and exact_solver.cpp for the loop that calls them), on
// the packs of contacts of include/handsim/gfo/detail/exact_pack.h. Each stage is
// instantiated for D = 3 (PCWF) and D = 4 (SFCE).
#pragma once

#include <algorithm>
#include <cmath>
#include <span>

#include "handsim/gfo/contact.h"
#include "handsim/gfo/detail/exact_pack.h"

namespace handsim::gfo::detail {

// The scalars of the homogeneous embedding: the problem's, and the iterate's.
struct Embedding {
  Vector6d b = Vector6d::Zero();  // Q with its moment rows divided by L, then by its norm
  double q_norm = 0;              // the norm b was divided by
  int num_bounds = 0;             // contacts with a normal-force bound
  double degree = 0;              // of the cone product (the zero cone has none)
  Vector6d y = Vector6d::Zero();  // dual of E u = b tau
  double tau = 1, kappa = 1;
};

// The 6 x 6 Schur complement of the KKT system, factored, and its right-hand side.
struct Schur {
  Cholesky<6> chol;
  Vector6d rhs_y = Vector6d::Zero();
};

// Residuals of the embedding at the current point, and the magnitudes its stopping tests
// are relative to.
struct Residuals {
  Vector6d ry = Vector6d::Zero();  // E u - b tau
  double rtau = 0;                 // b^T z + kappa + u^T P u / tau
  double xPx = 0, btz = 0, sz = 0;
  double x_max = 0, s_max = 0, z_max = 0, px_max = 0, ry_max = 0, rx_max = 0;
};

// ---- exact_setup.cpp ----

// Fills the packs' ConeData from the contacts (unit normals) and sets e.b, e.q_norm,
// e.num_bounds and e.degree. Returns false when Q is zero (F = 0 is then optimal).
template <int D>
bool load_problem(std::span<const Contact> contacts, const Vector6d& wrench_W, double inv_l,
                  Packs<D> packs, Embedding& e);
// The starting point: the KKT solution with W = I shifted into the interior, blended
// with the packs' warm points and `warm_y` by `warm_weight` if it is > 0. False if the KKT
// system is singular.
template <int D>
bool start(Packs<D> packs, Embedding& e, Schur& schur, double warm_weight, const Vector6d& warm_y);

// ---- exact_kkt.cpp ----

// Factors the KKT system at the packs' current scaling (ConeWork: v_mat, w_eig_inv2,
// h_b). False if it is singular.
template <int D>
bool factor_kkt(Packs<D> packs, Schur& schur);
// Solves it for the right-hand side in rhs_x, rhs_c, rhs_b and schur.rhs_y, refined
// against the full system when any contact has a bound; the solution goes to
// (work.*out) and out_y. xc_zero: rhs_x and rhs_c are zero and are not read.
template <int D>
void solve_kkt(Packs<D> packs, Schur& schur, int num_bounds, KktSolution<D> ConeWork<D>::*out,
               Vector6d& out_y, bool xc_zero = false);
// The system with right-hand side (0, b): the starting point and the embedding's extra
// direction in every iteration.
template <int D>
void solve_kkt_for_b(Packs<D> packs, Schur& schur, const Embedding& e, Vector6d& out_y);

// ---- exact_iteration.cpp ----

template <int D>
Residuals residuals(Packs<D> packs, const Embedding& e);
// Nesterov-Todd scaling of every cone at the current point, and its eigenbasis. False
// when a point has left the cones' interior.
template <int D>
bool scale_cones(Packs<D> packs);
// The Mehrotra predictor-corrector direction and its step length; false on a numerical
// failure. Moves the point by that step.
template <int D>
bool step(Packs<D> packs, Embedding& e, Schur& schur, const Residuals& r);

// ---- Helpers shared by the stages ----

// Reductions over the first n lanes (the contacts of a pack).
inline double lane_sum(const Lane& v, int n) {
  double r = 0;
  for (int l = 0; l < n; ++l) r += v(l);
  return r;
}
inline double lane_min(const Lane& v, int n, double r) {
  for (int l = 0; l < n; ++l) r = std::min(r, v(l));
  return r;
}
// The largest |entry| over the contacts (`active` is 1 on them and 0 on padding) and r.
// A NaN may be lost here; the iteration catches NaNs in x, y, s and z by other tests.
template <int D>
double pack_max_abs(const Lane (&v)[D], const Lane& active, double r) {
  Lane big = v[0].abs();
  for (int j = 1; j < D; ++j) big = big.max(v[j].abs());
  return std::max(r, (big * active).maxCoeff());
}
inline double pack_max_abs(const Lane& v, const Lane& active, double r) {
  return std::max(r, (v.abs() * active).maxCoeff());
}
inline double max_abs(const Vector6d& v, double r) {
  for (int a = 0; a < 6; ++a)
    if (!(std::abs(v(a)) <= r)) r = std::abs(v(a));
  return r;
}

// out = E^T y for the pack's contacts, and acc += E x (E's lanes are zero on padding).
template <int D>
void pack_et_y(const ConeData<D>& data, const Vector6d& y, Lane (&out)[D]) {
  for (int row = 0; row < D; ++row) {
    out[row] = data.E[0][row] * y(0);
    for (int a = 1; a < 6; ++a) out[row] += data.E[a][row] * y(a);
  }
}
template <int D>
void pack_add_e_x(const ConeData<D>& data, const Lane (&x)[D], Lane (&acc)[6]) {
  for (int a = 0; a < 6; ++a)
    for (int row = 0; row < D; ++row) acc[a] += data.E[a][row] * x[row];
}

// Padding lanes hold the cone's identity (x = 0, s = z = e), where every formula of the
// iteration stays finite; their E is zero, so they never reach the 6 x 6 system.
template <int D>
void reset_padding(int count, ConePoint<D>& point) {
  for (int l = count; l < kLanes; ++l) {
    for (int j = 0; j < D; ++j) point.x[j](l) = point.s[j](l) = point.z[j](l) = 0;
    point.s[0](l) = point.z[0](l) = 1;
    point.sb(l) = point.zb(l) = 1;
  }
}

}  // namespace handsim::gfo::detail
