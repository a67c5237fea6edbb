// The algebra of the second-order cone Q = {(u0, u1): u0 >= ||u1||} that a primal-dual
// interior-point method needs: Jordan product and its inverse, the Nesterov-Todd scaling
// and the step to the boundary. Fixed dimension D (3 for PCWF, 4 for SFCE). Internal to gfo.
// Formulas as in L. Vandenberghe, "The CVXOPT linear and quadratic cone program solvers"
// (2010), section 4.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace handsim::gfo::detail {

template <int D>
using SocVector = Eigen::Matrix<double, D, 1>;

// u^T J u with J = diag(1, -1, ..., -1), as (u0 - |u1|)(u0 + |u1|): no cancellation near
// the boundary.
template <int D>
double soc_det(const SocVector<D>& u) {
  const double r = u.template tail<D - 1>().norm();
  return (u(0) - r) * (u(0) + r);
}

// u0 - |u1|: the smallest eigenvalue; > 0 in the interior.
template <int D>
double soc_min_eig(const SocVector<D>& u) {
  return u(0) - u.template tail<D - 1>().norm();
}

// u o v = (u^T v, u0 v1 + v0 u1).
template <int D>
SocVector<D> jordan_product(const SocVector<D>& u, const SocVector<D>& v) {
  SocVector<D> w;
  w(0) = u.dot(v);
  w.template tail<D - 1>() = u(0) * v.template tail<D - 1>() + v(0) * u.template tail<D - 1>();
  return w;
}

// The v with lambda o v = r, lambda in the interior, given 1 / det(lambda) and 1 / lambda0:
// an interior-point iteration divides by the same lambda more than once, and divisions
// and square roots share one slow unit.
template <int D>
SocVector<D> jordan_divide(const SocVector<D>& lambda, double inv_det, double inv_lambda0,
                           const SocVector<D>& r) {
  const auto l1 = lambda.template tail<D - 1>();
  SocVector<D> v;
  v(0) = (lambda(0) * r(0) - l1.dot(r.template tail<D - 1>())) * inv_det;
  v.template tail<D - 1>() = (r.template tail<D - 1>() - v(0) * l1) * inv_lambda0;
  return v;
}
template <int D>
SocVector<D> jordan_divide(const SocVector<D>& lambda, const SocVector<D>& r) {
  return jordan_divide<D>(lambda, 1.0 / soc_det<D>(lambda), 1.0 / lambda(0), r);
}

// Nesterov-Todd scaling of a pair (s, z) in the interior: the symmetric positive definite
// W = eta (2 w w^T - J), w^T J w = 1, with W z = W^-1 s (= lambda, the scaled point).
template <int D>
struct NtScaling {
  double eta = 1, inv_eta = 1;
  SocVector<D> w = SocVector<D>::UnitX();
  double w1_norm = 0;  // |w1|
  Eigen::Matrix<double, D - 1, 1> w1_dir = Eigen::Matrix<double, D - 1, 1>::UnitX();  // w1 / |w1|
  double lambda_det = 1, inv_lambda_det = 1;  // det(lambda) = sqrt(det s det z), and 1 / it

  // False when s or z is not in the interior (then nothing is changed).
  bool compute(const SocVector<D>& s, const SocVector<D>& z) {
    const double ds = soc_det<D>(s);
    const double dz = soc_det<D>(z);
    if (!(ds > 0 && dz > 0 && s(0) > 0 && z(0) > 0)) return false;
    const double ns = std::sqrt(ds);
    const double nz = std::sqrt(dz);
    // Square roots and divisions share one slow unit: as few as possible, and none that
    // can start early waits on another.
    lambda_det = ns * nz;
    inv_lambda_det = 1.0 / lambda_det;
    const double ins = nz * inv_lambda_det, inz = ns * inv_lambda_det;
    const SocVector<D> sb = s * ins;
    const SocVector<D> zb = z * inz;
    const double gamma = std::sqrt(0.5 * (1.0 + sb.dot(zb)));
    // wb = (sb + J zb) / (2 gamma) is the NT point (Q_wb zb = sb); W is the quadratic
    // representation of its square root w = (wb + e) / sqrt(2 (wb0 + 1)).
    const Eigen::Matrix<double, D - 1, 1> d1 = sb.template tail<D - 1>() - zb.template tail<D - 1>();
    const double d1_norm = d1.norm();
    const double inv_2gamma = 0.5 / gamma;
    const double wb0 = (sb(0) + zb(0)) * inv_2gamma;
    const double c = 1.0 / std::sqrt(2.0 * (wb0 + 1.0));
    w(0) = (wb0 + 1.0) * c;
    w.template tail<D - 1>() = d1 * (inv_2gamma * c);
    w1_norm = d1_norm * (inv_2gamma * c);
    if (d1_norm > 0) w1_dir = d1 * (1.0 / d1_norm);
    else w1_dir = Eigen::Matrix<double, D - 1, 1>::UnitX();
    eta = std::sqrt(ns * inz);
    inv_eta = eta * (nz * ins);  // eta^2 = ns / nz
    return true;
  }

  // W = V diag(values) V^T with V orthonormal: eta (w0 + |w1|)^2 on (1, w1/|w1|)/sqrt(2),
  // eta / (w0 + |w1|)^2 (w^T J w = 1 makes w0 - |w1| its inverse, without cancellation)
  // on (1, -w1/|w1|)/sqrt(2), and eta on the directions (0, t), t orthogonal to w1.
  // inv_values: the inverses, without a division.
  void eigen(Eigen::Matrix<double, D, D>& V, SocVector<D>& values, SocVector<D>& inv_values) const {
    const auto& u = w1_dir;
    constexpr double kHalfSqrt2 = 0.70710678118654752440;
    V.setZero();
    V(0, 0) = V(0, 1) = kHalfSqrt2;
    V.col(0).template tail<D - 1>() = kHalfSqrt2 * u;
    V.col(1).template tail<D - 1>() = -kHalfSqrt2 * u;
    if constexpr (D == 3) {
      V(1, 2) = -u(1);
      V(2, 2) = u(0);
    } else {
      const Eigen::Vector3d t1 = Eigen::Vector3d(u).unitOrthogonal();
      V.col(2).template tail<3>() = t1;
      V.col(3).template tail<3>() = Eigen::Vector3d(u).cross(t1);
    }
    const double big = (w(0) + w1_norm) * (w(0) + w1_norm);
    const double inv_big = 1.0 / big;
    values.setConstant(eta);
    values(0) = eta * big;
    values(1) = eta * inv_big;
    inv_values.setConstant(inv_eta);
    inv_values(0) = inv_eta * inv_big;
    inv_values(1) = inv_eta * big;
  }
  void eigen(Eigen::Matrix<double, D, D>& V, SocVector<D>& values) const {
    SocVector<D> inv_values;
    eigen(V, values, inv_values);
  }

  // W v and W^-1 v, each O(D).
  SocVector<D> apply(const SocVector<D>& v) const {
    SocVector<D> r = (2.0 * w.dot(v)) * w;
    r(0) -= v(0);
    r.template tail<D - 1>() += v.template tail<D - 1>();
    return eta * r;
  }
  SocVector<D> apply_inverse(const SocVector<D>& v) const {
    SocVector<D> jw = w;
    jw.template tail<D - 1>() = -jw.template tail<D - 1>();
    SocVector<D> r = (2.0 * jw.dot(v)) * jw;
    r(0) -= v(0);
    r.template tail<D - 1>() += v.template tail<D - 1>();
    return r * inv_eta;
  }
  // W and W^-1 as dense matrices.
  Eigen::Matrix<double, D, D> matrix() const {
    Eigen::Matrix<double, D, D> m = (2.0 * eta) * w * w.transpose();
    m(0, 0) -= eta;
    m.diagonal().template tail<D - 1>().array() += eta;
    return m;
  }
  Eigen::Matrix<double, D, D> inverse_matrix() const {
    SocVector<D> jw = w;
    jw.template tail<D - 1>() = -jw.template tail<D - 1>();
    Eigen::Matrix<double, D, D> m = (2.0 * inv_eta) * jw * jw.transpose();
    m(0, 0) -= inv_eta;
    m.diagonal().template tail<D - 1>().array() += inv_eta;
    return m;
  }
};

// The largest step a <= a_max with u + a du in the cone, u in the interior with
// det_u = soc_det(u): the first positive root of det(u + a du) = c + 2 b a + a' a^2.
template <int D>
double soc_max_step(const SocVector<D>& u, const SocVector<D>& du, double a_max, double det_u) {
  // The cone is convex: if u + a_max du is inside, so is the whole segment.
  if (a_max < std::numeric_limits<double>::infinity()) {
    const SocVector<D> v = u + a_max * du;
    if (v(0) > 0 && v(0) * v(0) > v.template tail<D - 1>().squaredNorm()) return a_max;
  }
  const auto u1 = u.template tail<D - 1>();
  const auto d1 = du.template tail<D - 1>();
  const double a = du(0) * du(0) - d1.squaredNorm();
  const double b = u(0) * du(0) - u1.dot(d1);
  const double c = det_u;
  double root = std::numeric_limits<double>::infinity();
  if (a == 0) {
    if (b < 0) root = -c / (2.0 * b);
  } else {
    const double disc = b * b - a * c;
    if (disc >= 0) {
      // Roots q / a and c / q, with q = -(b + sign(b) sqrt(disc)): no cancellation. Two
      // divisions, not one of a q: that product can overflow or underflow.
      const double q = -(b + std::copysign(std::sqrt(disc), b));
      const double r1 = q / a;
      const double r2 = q != 0 ? c / q : std::numeric_limits<double>::infinity();
      if (r1 > 0) root = r1;
      if (r2 > 0) root = std::min(root, r2);
    }
  }
  return std::min(root, a_max);
}

template <int D>
double soc_max_step(const SocVector<D>& u, const SocVector<D>& du, double a_max) {
  return soc_max_step<D>(u, du, a_max, soc_det<D>(u));
}

}  // namespace handsim::gfo::detail
