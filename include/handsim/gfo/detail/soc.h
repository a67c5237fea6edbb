// The algebra of the second-order cone Q = {(u0, u1): u0 >= ||u1||} that a primal-dual
// interior-point method needs: Jordan product and its inverse, the Nesterov-Todd scaling
// and the step to the boundary. Fixed dimension D (3 for PCWF, 4 for SFCE), on kLanes
// cones at once: a cone vector is Lane u[D], u[j] holding coordinate j of every lane's
// vector. Internal to gfo.
// Formulas as in L. Vandenberghe, "The CVXOPT linear and quadratic cone program solvers"
// (2010), section 4.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "handsim/gfo/detail/lanes.h"

namespace handsim::gfo::detail {

template <int D>
Lane soc_tail_norm(const Lane (&u)[D]) {
  Lane r = u[1] * u[1];
  for (int j = 2; j < D; ++j) r += u[j] * u[j];
  return r.sqrt();
}

template <int D>
Lane soc_dot(const Lane (&u)[D], const Lane (&v)[D]) {
  Lane r = u[0] * v[0];
  for (int j = 1; j < D; ++j) r += u[j] * v[j];
  return r;
}

// u^T J u with J = diag(1, -1, ..., -1), as (u0 - |u1|)(u0 + |u1|): no cancellation near
// the boundary.
template <int D>
Lane soc_det(const Lane (&u)[D]) {
  const Lane r = soc_tail_norm<D>(u);
  return (u[0] - r) * (u[0] + r);
}

// u0 - |u1|: the smallest eigenvalue; > 0 in the interior.
template <int D>
Lane soc_min_eig(const Lane (&u)[D]) {
  return u[0] - soc_tail_norm<D>(u);
}

// w = u o v = (u^T v, u0 v1 + v0 u1); w must not be u or v.
template <int D>
void jordan_product(const Lane (&u)[D], const Lane (&v)[D], Lane (&w)[D]) {
  w[0] = soc_dot<D>(u, v);
  for (int j = 1; j < D; ++j) w[j] = u[0] * v[j] + v[0] * u[j];
}

// The v with lambda o v = r, lambda in the interior, given 1 / det(lambda) and 1 / lambda0:
// an interior-point iteration divides by the same lambda more than once, and divisions
// and square roots share one slow unit. v must not be lambda or r.
template <int D>
void jordan_divide(const Lane (&lambda)[D], const Lane& inv_det, const Lane& inv_lambda0,
                   const Lane (&r)[D], Lane (&v)[D]) {
  Lane t = lambda[0] * r[0];
  for (int j = 1; j < D; ++j) t -= lambda[j] * r[j];
  v[0] = t * inv_det;
  for (int j = 1; j < D; ++j) v[j] = (r[j] - v[0] * lambda[j]) * inv_lambda0;
}

// Nesterov-Todd scaling of pairs (s, z) in the interior: the symmetric positive definite
// W = eta (2 w w^T - J), w^T J w = 1, with W z = W^-1 s (= lambda, the scaled point).
template <int D>
struct NtScaling {
  Lane eta, inv_eta;
  Lane w[D];
  Lane w1_norm;                     // |w1|
  Lane w1_dir[D - 1];               // w1 / |w1| (e1 where w1 = 0)
  Lane lambda_det, inv_lambda_det;  // det(lambda) = sqrt(det s det z), and 1 / it

  // The scaling of the cone's identity with itself: W = I.
  void set_identity() {
    eta.setOnes();
    inv_eta.setOnes();
    w1_norm.setZero();
    lambda_det.setOnes();
    inv_lambda_det.setOnes();
    for (int j = 0; j < D; ++j) w[j].setZero();
    w[0].setOnes();
    for (int j = 0; j < D - 1; ++j) w1_dir[j].setZero();
    w1_dir[0].setOnes();
  }

  // False when s or z is not in the interior in some lane (then the members are not
  // meaningful).
  bool compute(const Lane (&s)[D], const Lane (&z)[D]) {
    const Lane ds = soc_det<D>(s);
    const Lane dz = soc_det<D>(z);
    if (!((ds > 0) && (dz > 0) && (s[0] > 0) && (z[0] > 0)).all()) return false;
    const Lane ns = ds.sqrt();
    const Lane nz = dz.sqrt();
    // Square roots and divisions share one slow unit: as few as possible, and none that
    // can start early waits on another.
    lambda_det = ns * nz;
    inv_lambda_det = 1.0 / lambda_det;
    const Lane ins = nz * inv_lambda_det, inz = ns * inv_lambda_det;
    Lane sb[D], zb[D];
    for (int j = 0; j < D; ++j) {
      sb[j] = s[j] * ins;
      zb[j] = z[j] * inz;
    }
    const Lane gamma = (0.5 * (1.0 + soc_dot<D>(sb, zb))).sqrt();
    // wb = (sb + J zb) / (2 gamma) is the NT point (Q_wb zb = sb); W is the quadratic
    // representation of its square root w = (wb + e) / sqrt(2 (wb0 + 1)).
    Lane d1[D - 1];
    Lane d1_sq = Lane::Zero();
    for (int j = 0; j < D - 1; ++j) {
      d1[j] = sb[j + 1] - zb[j + 1];
      d1_sq += d1[j] * d1[j];
    }
    const Lane d1_norm = d1_sq.sqrt();
    const Lane inv_2gamma = 0.5 / gamma;
    const Lane wb0 = (sb[0] + zb[0]) * inv_2gamma;
    const Lane c = 1.0 / (2.0 * (wb0 + 1.0)).sqrt();
    w[0] = (wb0 + 1.0) * c;
    const Lane f = inv_2gamma * c;
    for (int j = 0; j < D - 1; ++j) w[j + 1] = d1[j] * f;
    w1_norm = d1_norm * f;
    const Lane has_dir = (d1_norm > 0).template cast<double>();
    const Lane inv_d1 = has_dir / d1_norm.max(std::numeric_limits<double>::min());
    for (int j = 0; j < D - 1; ++j) w1_dir[j] = d1[j] * inv_d1;
    w1_dir[0] += 1.0 - has_dir;
    eta = (ns * inz).sqrt();
    inv_eta = eta * (nz * ins);  // eta^2 = ns / nz
    return true;
  }

  // W = V diag(values) V^T with V orthonormal (V[r][c]: row r, column c): eta (w0 +
  // |w1|)^2 on (1, w1/|w1|)/sqrt(2), eta / (w0 + |w1|)^2 (w^T J w = 1 makes w0 - |w1| its
  // inverse, without cancellation) on (1, -w1/|w1|)/sqrt(2), and eta on the directions
  // (0, t), t orthogonal to w1. inv_values: the inverses, without a division; values only
  // where asked for (the solver needs the inverses alone).
  void eigen(Lane (&V)[D][D], Lane (&inv_values)[D], Lane (*values)[D] = nullptr) const {
    const auto& u = w1_dir;
    constexpr double kHalfSqrt2 = 0.70710678118654752440;
    for (int r = 0; r < D; ++r)
      for (int c = 0; c < D; ++c) V[r][c].setZero();
    V[0][0].setConstant(kHalfSqrt2);
    V[0][1].setConstant(kHalfSqrt2);
    for (int j = 1; j < D; ++j) {
      V[j][0] = kHalfSqrt2 * u[j - 1];
      V[j][1] = -kHalfSqrt2 * u[j - 1];
    }
    if constexpr (D == 3) {
      V[1][2] = -u[1];
      V[2][2] = u[0];
    } else {
      // t1 orthogonal to u, as Eigen's unitOrthogonal() picks it; t2 = u x t1.
      const Lane eps = u[2].abs() * Eigen::NumTraits<double>::dummy_precision();
      const auto xy = (u[0].abs() > eps) || (u[1].abs() > eps);
      const Lane inv_xy =
          1.0 / (u[0] * u[0] + u[1] * u[1]).max(std::numeric_limits<double>::min()).sqrt();
      const Lane inv_yz =
          1.0 / (u[1] * u[1] + u[2] * u[2]).max(std::numeric_limits<double>::min()).sqrt();
      const Lane t1[3] = {xy.select(-u[1] * inv_xy, Lane::Zero()),
                          xy.select(u[0] * inv_xy, -u[2] * inv_yz),
                          xy.select(Lane::Zero(), u[1] * inv_yz)};
      for (int j = 0; j < 3; ++j) {
        V[j + 1][2] = t1[j];
        V[j + 1][3] = u[(j + 1) % 3] * t1[(j + 2) % 3] - u[(j + 2) % 3] * t1[(j + 1) % 3];
      }
    }
    const Lane big = (w[0] + w1_norm) * (w[0] + w1_norm);
    const Lane inv_big = 1.0 / big;
    for (int j = 0; j < D; ++j) inv_values[j] = inv_eta;
    inv_values[0] = inv_eta * inv_big;
    inv_values[1] = inv_eta * big;
    if (values) {
      for (int j = 0; j < D; ++j) (*values)[j] = eta;
      (*values)[0] = eta * big;
      (*values)[1] = eta * inv_big;
    }
  }

  // out = W v and out = W^-1 v, each O(D); out must not be v.
  void apply(const Lane (&v)[D], Lane (&out)[D]) const {
    const Lane f = 2.0 * soc_dot<D>(w, v);
    out[0] = eta * (f * w[0] - v[0]);
    for (int j = 1; j < D; ++j) out[j] = eta * (f * w[j] + v[j]);
  }
  void apply_inverse(const Lane (&v)[D], Lane (&out)[D]) const {
    Lane jwv = w[0] * v[0];
    for (int j = 1; j < D; ++j) jwv -= w[j] * v[j];
    const Lane f = 2.0 * jwv;
    out[0] = inv_eta * (f * w[0] - v[0]);
    for (int j = 1; j < D; ++j) out[j] = inv_eta * (v[j] - f * w[j]);
  }
};

// The largest step a <= a_max with u + a du in the cone, u in the interior with
// det_u = soc_det(u): the first positive root of det(u + a du) = c + 2 b a + a' a^2.
// Lane by lane, in scalar code: most lanes leave by the first test.
template <int D>
Lane soc_max_step(const Lane (&u)[D], const Lane (&du)[D], double a_max, const Lane& det_u) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Lane out;
  for (int l = 0; l < kLanes; ++l) {
    // The cone is convex: if u + a_max du is inside, so is the whole segment.
    if (a_max < kInf) {
      const double v0 = u[0](l) + a_max * du[0](l);
      double v1 = 0;
      for (int j = 1; j < D; ++j) {
        const double v = u[j](l) + a_max * du[j](l);
        v1 += v * v;
      }
      if (v0 > 0 && v0 * v0 > v1) {
        out(l) = a_max;
        continue;
      }
    }
    double a = du[0](l) * du[0](l), b = u[0](l) * du[0](l);
    for (int j = 1; j < D; ++j) {
      a -= du[j](l) * du[j](l);
      b -= u[j](l) * du[j](l);
    }
    const double c = det_u(l);
    double root = kInf;
    if (a == 0) {
      if (b < 0) root = -c / (2.0 * b);
    } else {
      const double disc = b * b - a * c;
      if (disc >= 0) {
        // Roots q / a and c / q, with q = -(b + sign(b) sqrt(disc)): no cancellation. Two
        // divisions, not one of a q: that product can overflow or underflow.
        const double q = -(b + std::copysign(std::sqrt(disc), b));
        const double r1 = q / a;
        const double r2 = q != 0 ? c / q : kInf;
        if (r1 > 0) root = r1;
        if (r2 > 0) root = std::min(root, r2);
      }
    }
    out(l) = std::min(root, a_max);
  }
  return out;
}

template <int D>
Lane soc_max_step(const Lane (&u)[D], const Lane (&du)[D], double a_max) {
  return soc_max_step<D>(u, du, a_max, soc_det<D>(u));
}

}  // namespace handsim::gfo::detail
