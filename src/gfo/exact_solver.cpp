#include "handsim/gfo/exact_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>

#include "handsim/gfo/detail/small_cholesky.h"
#include "handsim/gfo/grasp_matrix.h"
#include "problem_check.h"

namespace handsim::gfo {

const char* to_string(ExactStatus status) {
  switch (status) {
    case ExactStatus::kOptimal:
      return "optimal";
    case ExactStatus::kInfeasible:
      return "infeasible";
    case ExactStatus::kNotConverged:
      return "not_converged";
    case ExactStatus::kDegenerateGrasp:
      return "degenerate_grasp";
    case ExactStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

template <int MaxContacts>
void ExactSolverT<MaxContacts>::fail(ExactStatus status, const char* format, ...) {
  result_.status = status;
  std::va_list args;
  va_start(args, format);
  std::vsnprintf(result_.message.data(), result_.message.size(), format, args);
  va_end(args);
}

template <int MaxContacts>
const typename ExactSolverT<MaxContacts>::Result& ExactSolverT<MaxContacts>::solve(
    const GraspProblem& problem, const ExactParams& params) {
  Result& r = result_;
  r.iterations = 0;
  r.norm = r.gap = r.primal_residual = r.dual_residual = 0;
  r.certificate.setZero();
  r.certificate_bound = 0;
  r.message[0] = '\0';
  r.forces.resize(0);
  r.ratios.resize(0);
  if (!(params.gap_tolerance > 0 && params.gap_tolerance < 1)) {
    fail(ExactStatus::kInvalidInput, "gap_tolerance must be in (0, 1), got %g",
         params.gap_tolerance);
    return r;
  }
  if (!(params.feasibility_tolerance > 0 && params.feasibility_tolerance < 1)) {
    fail(ExactStatus::kInvalidInput, "feasibility_tolerance must be in (0, 1), got %g",
         params.feasibility_tolerance);
    return r;
  }
  if (!(params.warm_start >= 0 && params.warm_start < 1)) {
    fail(ExactStatus::kInvalidInput, "warm_start must be in [0, 1), got %g", params.warm_start);
    return r;
  }
  if (params.max_iterations < 1) {
    fail(ExactStatus::kInvalidInput, "max_iterations must be >= 1, got %d", params.max_iterations);
    return r;
  }
  if (!detail::check_problem(problem, MaxContacts == Eigen::Dynamic ? -1 : MaxContacts,
                             r.message.data(), r.message.size())) {
    r.status = ExactStatus::kInvalidInput;
    return r;
  }
  const int m = static_cast<int>(problem.contacts.size());
  if constexpr (MaxContacts == Eigen::Dynamic) contacts_.resize(m);
  for (int i = 0; i < m; ++i) {
    contacts_[i] = problem.contacts[i];
    contacts_[i].n_W.normalize();
  }
  const double inv_l = 1.0 / grasp_length_scale(std::span<const Contact>(contacts_.data(), m));
  if (!detail::gram_schur(problem.model, contacts_.data(), m, inv_l).full_rank) {
    fail(ExactStatus::kDegenerateGrasp,
         "grasp matrix is rank deficient (contacts collinear or coincident?)");
    return r;
  }
  if (problem.model == ContactModel::kPoint) {
    if constexpr (MaxContacts == Eigen::Dynamic) point_.resize(detail::num_packs(m));
    run<3>(problem, params, inv_l, point_);
  } else {
    if constexpr (MaxContacts == Eigen::Dynamic) soft_.resize(detail::num_packs(m));
    run<4>(problem, params, inv_l, soft_);
  }
  return r;
}

namespace {

using detail::kLanes;
using detail::Lane;

// Reductions over the first n lanes (the contacts of a pack).
double lane_sum(const Lane& v, int n) {
  double r = 0;
  for (int l = 0; l < n; ++l) r += v(l);
  return r;
}
double lane_min(const Lane& v, int n, double r) {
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
double pack_max_abs(const Lane& v, const Lane& active, double r) {
  return std::max(r, (v.abs() * active).maxCoeff());
}
double max_abs(const Vector6d& v, double r) {
  for (int a = 0; a < 6; ++a)
    if (!(std::abs(v(a)) <= r)) r = std::abs(v(a));
  return r;
}

// out = E^T y for the pack's contacts, and acc += E x (E's lanes are zero on padding).
template <int D>
void pack_et_y(const detail::ExactPack<D>& k, const Vector6d& y, Lane (&out)[D]) {
  for (int rr = 0; rr < D; ++rr) {
    out[rr] = k.E[0][rr] * y(0);
    for (int a = 1; a < 6; ++a) out[rr] += k.E[a][rr] * y(a);
  }
}
template <int D>
void pack_add_e_x(const detail::ExactPack<D>& k, const Lane (&x)[D], Lane (&acc)[6]) {
  for (int a = 0; a < 6; ++a)
    for (int rr = 0; rr < D; ++rr) acc[a] += k.E[a][rr] * x[rr];
}

// Padding lanes hold the cone's identity (x = 0, s = z = e), where every formula of the
// iteration stays finite; their E is zero, so they never reach the 6 x 6 system.
template <int D>
void reset_padding(detail::ExactPack<D>& k) {
  for (int l = k.count; l < kLanes; ++l) {
    for (int j = 0; j < D; ++j) k.x[j](l) = k.s[j](l) = k.z[j](l) = 0;
    k.s[0](l) = k.z[0](l) = 1;
    k.sb(l) = k.zb(l) = 1;
  }
}

}  // namespace

// The cone QP  min 1/2 u^T P u  s.t.  E u = b,  u in K,  u0 <= ub  in Clarabel's form
// (A u + s = b, s in K; here A = [E; -I; e0^T], the first block a zero cone) on the
// homogeneous self-dual embedding (Goulart and Chen, "Clarabel: an interior-point solver
// for conic programs with quadratic objectives", 2024):
//
//   P u + A^T z = 0,  A u + s = b tau,  u^T P u / tau + b^T z + kappa = 0,
//
// s, z in the cones, tau, kappa >= 0. tau > 0 at the end gives the optimum u / tau;
// tau -> 0 with b^T z < 0 gives a certificate of infeasibility (A^T z = 0, z in K*).
// b is Q (moment rows / L) divided by its norm, so every tolerance is relative.
// The contacts are processed kLanes at a time, one per lane (see ExactPack): the
// per-contact arithmetic is the same for all of them.
template <int MaxContacts>
template <int D>
void ExactSolverT<MaxContacts>::run(const GraspProblem& problem, const ExactParams& params,
                                    double inv_l, PerPack<detail::ExactPack<D>>& cs) {
  using detail::NtScaling;
  using Pack = detail::ExactPack<D>;
  using LV = Lane[D];
  const int m = static_cast<int>(problem.contacts.size());
  const int np = detail::num_packs(m);
  Result& r = result_;

  Vector6d b = problem.wrench_W;
  b.tail<3>() *= inv_l;
  const double q_norm = b.norm();
  r.forces.setZero(D * m);
  r.ratios.resize(m);
  if (q_norm == 0) {  // nothing to balance: F = 0 is optimal and admissible
    for (int i = 0; i < m; ++i) r.ratios(i) = kRatioNotPushing;
    r.status = ExactStatus::kOptimal;
    return;
  }
  b /= q_norm;

  int num_bounds = 0;
  for (int q = 0; q < np; ++q) {
    auto& k = cs[q];
    k.count = std::min(kLanes, m - q * kLanes);
    for (int a = 0; a < 6; ++a)
      for (int j = 0; j < D; ++j) k.E[a][j].setZero();
    for (int a = 0; a < 3; ++a)
      for (int j = 0; j < 3; ++j) k.R[a][j].setConstant(a == j ? 1.0 : 0.0);
    for (int j = 0; j < D; ++j) {
      k.scale[j].setOnes();
      k.p[j].setConstant(2.0);
    }
    k.bounded.setZero();
    k.ub.setZero();
    k.active.setZero();
    for (int l = 0; l < k.count; ++l) {
      const Contact& c = contacts_[q * kLanes + l];
      Eigen::Matrix3d R;
      R.col(0) = c.n_W;
      R.col(1) = c.n_W.unitOrthogonal();
      R.col(2) = c.n_W.cross(Eigen::Vector3d(R.col(1)));
      Eigen::Matrix<double, D, 1> scale;
      if constexpr (D == 3)
        scale << 1.0 / c.mu, 1.0, 1.0;
      else
        scale << 1.0, c.mu, c.mu, c.mu_torsion;
      const Eigen::Vector3d s = c.p_OC_W * inv_l;
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector3d e = R.col(j);
        const Eigen::Vector3d moment = scale(j) * s.cross(e);
        for (int a = 0; a < 3; ++a) {
          k.E[a][j](l) = scale(j) * e(a);
          k.E[a + 3][j](l) = moment(a);
          k.R[a][j](l) = R(a, j);
        }
      }
      if constexpr (D == 4)
        for (int a = 0; a < 3; ++a) k.E[a + 3][3](l) = (scale(3) * inv_l) * c.n_W(a);
      for (int j = 0; j < D; ++j) {
        k.scale[j](l) = scale(j);
        k.p[j](l) = 2.0 * scale(j) * scale(j);
      }
      const bool bounded = std::isfinite(c.max_normal_force);
      k.bounded(l) = bounded ? 1.0 : 0.0;
      k.ub(l) = bounded ? c.max_normal_force / (scale(0) * q_norm) : 0.0;
      k.active(l) = 1.0;
      num_bounds += bounded;
    }
    k.any_bounded = (k.bounded > 0).any();
  }
  const double degree = m + num_bounds;  // of the cone product (the zero cone has none)

  // KKT systems [P A^T; A -H] (H = W^2 per cone, 0 for the zero cone), by elimination of
  // the cone duals and then of u: M = P + W^-2 (+ e0 e0^T / h_b) per contact, and the
  // 6 x 6 Schur complement S = sum E M^-1 E^T. Near the optimum W^-2 has eigenvalues
  // from 1e-10 to 1e10 along directions oblique to the axes, and rounding in the product
  // W^-2 r and in M^-1 spreads the error of the large ones over all the components.
  // Each cone's block is therefore solved in W's eigenbasis V (known in closed form),
  // where W^-2 is diagonal: M' = V^T P V + diag(w_eig^-2) has its large entries on the
  // diagonal, where Cholesky resolves them without spreading.
  // Both are positive definite, so Cholesky needs no pivoting.
  detail::Cholesky<6> chol6;
  auto factor = [&]() {
    Lane S[6][6];
    for (int a = 0; a < 6; ++a)
      for (int c = 0; c <= a; ++c) S[a][c].setZero();
    for (int q = 0; q < np; ++q) {
      auto& k = cs[q];
      Lane M[D][D];
      const Lane bound_weight = k.bounded / k.h_b;
      for (int a = 0; a < D; ++a)
        for (int c = 0; c <= a; ++c) {
          Lane v = k.v_mat[0][a] * k.p[0] * k.v_mat[0][c];
          if (k.any_bounded) v += bound_weight * k.v_mat[0][a] * k.v_mat[0][c];
          for (int rr = 1; rr < D; ++rr) v += k.v_mat[rr][a] * k.p[rr] * k.v_mat[rr][c];
          M[a][c] = v;
        }
      for (int a = 0; a < D; ++a) M[a][a] += k.w_eig_inv2[a];
      if (!k.chol.factor(M)) return false;
      // M = L L^T: E V M^-1 (E V)^T = G G^T with G = E V L^-T, by forward substitution.
      for (int j = 0; j < D; ++j)
        for (int a = 0; a < 6; ++a) {
          Lane v = k.E[a][0] * k.v_mat[0][j];
          for (int rr = 1; rr < D; ++rr) v += k.E[a][rr] * k.v_mat[rr][j];
          for (int l = 0; l < j; ++l) v -= k.chol.lower(j, l) * k.g[a][l];
          k.g[a][j] = v * k.chol.inv_diag(j);
        }
      for (int a = 0; a < 6; ++a)
        for (int c = 0; c <= a; ++c)
          for (int j = 0; j < D; ++j) S[a][c] += k.g[a][j] * k.g[c][j];
    }
    double Sd[6][6];
    for (int a = 0; a < 6; ++a)
      for (int c = 0; c <= a; ++c) Sd[a][c] = S[a][c].sum();
    if (chol6.factor(Sd)) return true;
    // Close to a certificate of infeasibility most contacts' M^-1 vanish and S can lose
    // rank. Then 1e-12 of its largest diagonal entry is added to the diagonal: the
    // direction is slightly inexact, which the next iteration's residuals (computed
    // afresh) and, with bounds, the refinement against the full system absorb. Only
    // where the plain factorisation fails, which would otherwise end the solve.
    double big = 0;
    for (int a = 0; a < 6; ++a) big = std::max(big, Sd[a][a]);
    for (int a = 0; a < 6; ++a) Sd[a][a] += 1e-12 * big;
    return chol6.factor(Sd);
  };
  // Solves with the right-hand side in rhs_x, rhs_y, rhs_c, rhs_b; xc_zero: rhs_x and
  // rhs_c are zero (the system for b), and are not read.
  Vector6d rhs_y;
  auto kkt_solve = [&](LV Pack::*out_x, LV Pack::*out_z, Lane Pack::*out_zb, Vector6d& out_y,
                       bool xc_zero = false) {
    Lane tl[6];
    for (int a = 0; a < 6; ++a) tl[a].setZero();
    for (int q = 0; q < np; ++q) {
      auto& k = cs[q];
      if (xc_zero && !k.any_bounded) {
        for (int j = 0; j < D; ++j) k.rc_eig[j].setZero(), k.kkt_v[j].setZero();
        continue;
      }
      Lane rt[D];
      if (xc_zero) {
        for (int j = 0; j < D; ++j) k.rc_eig[j].setZero(), rt[j].setZero();
      } else {
        for (int j = 0; j < D; ++j) {
          Lane c = k.v_mat[0][j] * k.rhs_c[0], x = k.v_mat[0][j] * k.rhs_x[0];
          for (int rr = 1; rr < D; ++rr) {
            c += k.v_mat[rr][j] * k.rhs_c[rr];
            x += k.v_mat[rr][j] * k.rhs_x[rr];
          }
          k.rc_eig[j] = c;
          rt[j] = x - k.w_eig_inv2[j] * c;
        }
      }
      if (k.any_bounded) {
        const Lane f = k.rhs_b / k.h_b;  // rhs_b is 0 where unbounded
        for (int j = 0; j < D; ++j) rt[j] += f * k.v_mat[0][j];
      }
      k.chol.solve_lower(rt);
      for (int j = 0; j < D; ++j) k.kkt_v[j] = rt[j];
      for (int a = 0; a < 6; ++a)
        for (int j = 0; j < D; ++j) tl[a] += k.g[a][j] * rt[j];
    }
    double t[6];
    for (int a = 0; a < 6; ++a) t[a] = tl[a].sum() - rhs_y(a);
    chol6.solve_in_place(t);
    for (int a = 0; a < 6; ++a) out_y(a) = t[a];
    for (int q = 0; q < np; ++q) {
      auto& k = cs[q];
      Lane xe[D], ze[D];  // du and W dz in the eigenbasis
      for (int j = 0; j < D; ++j) {
        Lane v = k.kkt_v[j];
        for (int a = 0; a < 6; ++a) v -= k.g[a][j] * t[a];
        xe[j] = v;
      }
      k.chol.solve_upper(xe);
      // W dz = -W^-1 (du + rhs_c): diagonal here, so W^-2 is never applied.
      for (int j = 0; j < D; ++j) ze[j] = -k.w_eig_inv[j] * (xe[j] + k.rc_eig[j]);
      LV& x = k.*out_x;
      LV& z = k.*out_z;
      for (int rr = 0; rr < D; ++rr) {
        Lane vx = k.v_mat[rr][0] * xe[0], vz = k.v_mat[rr][0] * ze[0];
        for (int j = 1; j < D; ++j) {
          vx += k.v_mat[rr][j] * xe[j];
          vz += k.v_mat[rr][j] * ze[j];
        }
        x[rr] = vx;
        z[rr] = vz;
      }
      if (k.any_bounded)
        k.*out_zb = k.bounded * ((x[0] - k.rhs_b) / k.h_b);
      else
        (k.*out_zb).setZero();
    }
  };

  // A normal-force bound adds e0 e0^T / h_b to M, with 1/h_b large when it is active: a
  // second large term, oblique to the eigenbasis. With bounds each solve is therefore
  // refined against the residual of the full system; without, the eigenbasis solve is
  // accurate to rounding (residuals ~1e-15 relative on the paper's examples) and the
  // refinement would only cost.
  constexpr int kRefinements = 3;
  constexpr double kRefineTolerance = 1e-14;
  auto kkt_solve_refined = [&](LV Pack::*out_x, LV Pack::*out_z, Lane Pack::*out_zb,
                               Vector6d& out_y, bool xc_zero = false) {
    if (num_bounds == 0) {
      kkt_solve(out_x, out_z, out_zb, out_y, xc_zero);
      return;
    }
    const Vector6d orig_y = rhs_y;
    double rhs_norm = max_abs(orig_y, 1.0);
    for (int q = 0; q < np; ++q) {
      auto& k = cs[q];
      for (int j = 0; j < D; ++j) {
        k.orig_x[j] = k.rhs_x[j];
        k.orig_c[j] = k.rhs_c[j];
      }
      k.orig_b = k.rhs_b;
      rhs_norm = pack_max_abs(k.orig_x, k.active, rhs_norm);
      rhs_norm = pack_max_abs(k.orig_c, k.active, rhs_norm);
      rhs_norm = pack_max_abs(k.orig_b, k.active, rhs_norm);
    }
    kkt_solve(out_x, out_z, out_zb, out_y, xc_zero);
    for (int pass = 0; pass < kRefinements; ++pass) {
      Lane ryl[6];
      for (int a = 0; a < 6; ++a) ryl[a].setZero();
      double residual = 0;
      for (int q = 0; q < np; ++q) {
        auto& k = cs[q];
        const LV& x = k.*out_x;
        const LV& z = k.*out_z;
        // Residuals in the scaled variable: W^2 (condition 1/mu^2 near the optimum) never
        // appears, only W and W^-1.
        Lane wz[D], winv_z[D], ety[D];
        k.nt.apply(z, wz);
        k.nt.apply_inverse(z, winv_z);
        pack_et_y<D>(k, out_y, ety);
        for (int rr = 0; rr < D; ++rr) {
          k.rhs_x[rr] = k.orig_x[rr] - (k.p[rr] * x[rr] + ety[rr] - winv_z[rr]);
          k.rhs_c[rr] = k.orig_c[rr] + x[rr] + wz[rr];
        }
        if (k.any_bounded) {
          k.rhs_x[0] -= k.*out_zb;
          k.rhs_b = k.bounded * (k.orig_b - (x[0] - k.h_b * k.*out_zb));
        }
        pack_add_e_x<D>(k, x, ryl);
        residual = pack_max_abs(k.rhs_x, k.active, residual);
        residual = pack_max_abs(k.rhs_c, k.active, residual);
        residual = pack_max_abs(k.rhs_b, k.active, residual);
      }
      for (int a = 0; a < 6; ++a) rhs_y(a) = orig_y(a) - ryl[a].sum();
      residual = max_abs(rhs_y, residual);
      // Early iterations are accurate to rounding already.
      if (residual <= kRefineTolerance * rhs_norm) break;
      Vector6d fix_y;
      kkt_solve(&Pack::fix_x, &Pack::fix_zs, &Pack::fix_zb, fix_y);
      out_y += fix_y;
      for (int q = 0; q < np; ++q) {
        auto& k = cs[q];
        for (int j = 0; j < D; ++j) {
          (k.*out_x)[j] += k.fix_x[j];
          (k.*out_z)[j] += k.fix_zs[j];
        }
        k.*out_zb += k.fix_zb;
      }
    }
  };

  // The system with right-hand side (0, b): the starting point (with W = I) and the
  // embedding's extra direction in every iteration.
  auto solve_for_b = [&](LV Pack::*out_x, LV Pack::*out_z, Lane Pack::*out_zb, Vector6d& out_y) {
    for (int q = 0; q < np; ++q) {
      auto& k = cs[q];
      for (int j = 0; j < D; ++j) k.rhs_x[j].setZero(), k.rhs_c[j].setZero();
      k.rhs_b = k.ub;
    }
    rhs_y = b;
    kkt_solve_refined(out_x, out_z, out_zb, out_y, true);
  };

  // Starting point: the KKT solution with W = I (the least-squares point of E u = b),
  // s = -z, then both shifted into the interior by a multiple of the cone's identity.
  for (int q = 0; q < np; ++q) {
    auto& k = cs[q];
    for (int a = 0; a < D; ++a)
      for (int c = 0; c < D; ++c) k.v_mat[a][c].setConstant(a == c ? 1.0 : 0.0);
    for (int j = 0; j < D; ++j) k.w_eig_inv[j].setOnes(), k.w_eig_inv2[j].setOnes();
    k.nt.set_identity();
    k.h_b.setOnes();
  }
  Vector6d y, y1, y2, dy;
  if (!factor()) {
    fail(ExactStatus::kDegenerateGrasp, "KKT system singular at the starting point");
    return;
  }
  solve_for_b(&Pack::x, &Pack::z, &Pack::zb, y);
  double shift_s = -std::numeric_limits<double>::infinity();
  double shift_z = shift_s;
  for (int q = 0; q < np; ++q) {
    auto& k = cs[q];
    for (int j = 0; j < D; ++j) k.s[j] = -k.z[j];
    k.sb = -k.zb;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    shift_s = std::max(shift_s, -lane_min(detail::soc_min_eig<D>(k.s), k.count, kInf));
    shift_z = std::max(shift_z, -lane_min(detail::soc_min_eig<D>(k.z), k.count, kInf));
    for (int l = 0; l < k.count; ++l)
      if (k.bounded(l) > 0) {
        shift_s = std::max(shift_s, -k.sb(l));
        shift_z = std::max(shift_z, -k.zb(l));
      }
  }
  for (int q = 0; q < np; ++q) {
    auto& k = cs[q];
    if (shift_s >= 0) k.s[0] += 1.0 + shift_s;
    if (shift_z >= 0) k.z[0] += 1.0 + shift_z;
    for (int l = 0; l < kLanes; ++l) {
      if (!(k.bounded(l) > 0)) {
        k.sb(l) = k.zb(l) = 1;  // unused: kept finite
      } else {
        if (shift_s >= 0) k.sb(l) += 1.0 + shift_s;
        if (shift_z >= 0) k.zb(l) += 1.0 + shift_z;
      }
    }
  }
  double tau = 1, kappa = 1;
  const double lw = params.warm_start;
  if (lw > 0 && warm_m_ == m && warm_model_ == problem.model) {
    y = lw * warm_y_ + (1 - lw) * y;
    for (int q = 0; q < np; ++q) {
      auto& k = cs[q];
      for (int j = 0; j < D; ++j) {
        k.x[j] = lw * k.wx[j] + (1 - lw) * k.x[j];
        k.s[j] = lw * k.ws[j] + (1 - lw) * k.s[j];
        k.z[j] = lw * k.wz[j] + (1 - lw) * k.z[j];
      }
      for (int l = 0; l < k.count; ++l)
        if (k.bounded(l) > 0) {
          k.sb(l) = lw * k.wsb(l) + (1 - lw) * k.sb(l);
          k.zb(l) = lw * k.wzb(l) + (1 - lw) * k.zb(l);
        }
    }
    kappa = 1 - lw;
  }
  warm_m_ = 0;
  for (int q = 0; q < np; ++q) reset_padding<D>(cs[q]);

  const double tol_gap = params.gap_tolerance;
  const double tol_feas = params.feasibility_tolerance;
  for (int iter = 0;; ++iter) {
    r.iterations = iter;
    // Residuals of the embedding.
    Lane ryl[6];
    for (int a = 0; a < 6; ++a) ryl[a].setZero();
    double xPx = 0, btz = b.dot(y), sz = 0;
    double x_max = 0, s_max = 0, z_max = max_abs(y, 0.0), px_max = 0;
    double ry_max = 0, rx_max = 0;
    for (int q = 0; q < np; ++q) {
      auto& k = cs[q];
      const int n = k.count;
      Lane px[D];
      for (int rr = 0; rr < D; ++rr) px[rr] = k.p[rr] * k.x[rr];
      xPx += lane_sum(detail::soc_dot<D>(k.x, px), n);
      pack_add_e_x<D>(k, k.x, ryl);
      Lane ety[D];
      pack_et_y<D>(k, y, ety);
      for (int rr = 0; rr < D; ++rr) {
        k.rx[rr] = px[rr] + ety[rr] - k.z[rr];
        k.rc[rr] = k.s[rr] - k.x[rr];
      }
      sz += lane_sum(detail::soc_dot<D>(k.s, k.z), n);
      if (k.any_bounded) {
        k.rx[0] += k.bounded * k.zb;
        k.rb = k.bounded * (k.x[0] + k.sb - k.ub * tau);
        btz += lane_sum(k.ub * k.zb, n);
        sz += lane_sum(k.bounded * k.sb * k.zb, n);
        ry_max = pack_max_abs(k.rb, k.active, ry_max);
        for (int l = 0; l < n; ++l)
          if (k.bounded(l) > 0) {
            s_max = std::max(s_max, std::abs(k.sb(l)));
            z_max = std::max(z_max, std::abs(k.zb(l)));
          }
      } else {
        k.rb.setZero();
      }
      ry_max = pack_max_abs(k.rc, k.active, ry_max);
      rx_max = pack_max_abs(k.rx, k.active, rx_max);
      x_max = pack_max_abs(k.x, k.active, x_max);
      s_max = pack_max_abs(k.s, k.active, s_max);
      z_max = pack_max_abs(k.z, k.active, z_max);
      px_max = pack_max_abs(px, k.active, px_max);
    }
    Vector6d ry;
    for (int a = 0; a < 6; ++a) ry(a) = ryl[a].sum() - tau * b(a);
    ry_max = max_abs(ry, ry_max);
    const double rtau = btz + kappa + xPx / tau;
    if (!std::isfinite(rtau) || !std::isfinite(rx_max) || !std::isfinite(ry_max)) {
      fail(ExactStatus::kNotConverged, "numerical failure after %d iterations", iter);
      break;
    }

    // Stopping tests on the point divided by tau.
    const double pcost = 0.5 * xPx / (tau * tau);
    const double dcost = -pcost - btz / tau;
    const double gap_rel = std::abs(pcost - dcost) / std::max({std::abs(pcost), std::abs(dcost),
                                                               std::numeric_limits<double>::min()});
    r.gap = gap_rel;
    r.primal_residual = ry_max / tau / (1.0 + std::max({1.0, x_max / tau, s_max / tau}));
    r.dual_residual = rx_max / tau / (1.0 + std::max(px_max, z_max) / tau);
    if (r.primal_residual <= tol_feas && r.dual_residual <= tol_feas && gap_rel <= tol_gap) {
      r.status = ExactStatus::kOptimal;
      warm_y_ = y / tau;
      const double inv_tau = 1.0 / tau;
      for (int q = 0; q < np; ++q) {
        auto& k = cs[q];
        for (int j = 0; j < D; ++j) {
          k.wx[j] = k.x[j] * inv_tau;
          k.ws[j] = k.s[j] * inv_tau;
          k.wz[j] = k.z[j] * inv_tau;
        }
        k.wsb = k.sb * inv_tau;
        k.wzb = k.zb * inv_tau;
      }
      warm_m_ = m;
      warm_model_ = problem.model;
      break;
    }
    // Infeasibility: b^T z < 0 with E^T y + e0 zb in K for every contact (tau -> 0).
    // That alone is the proof (with zb >= 0, y . E u >= -sum zb ub for every admissible
    // u), so it is accepted as soon as it holds, whether or not z has reached E^T y yet.
    if (btz < 0) {
      bool certified = true;
      double bound = 0;
      for (int q = 0; q < np; ++q) {
        auto& k = cs[q];
        Lane c[D];
        pack_et_y<D>(k, y, c);
        c[0] += k.bounded * k.zb;
        const Lane min_eig = detail::soc_min_eig<D>(c);
        for (int l = 0; l < k.count; ++l) certified = certified && min_eig(l) >= -tol_feas * -btz;
        bound += lane_sum(k.ub * k.zb, k.count);
      }
      // Physical units: y . (f, m) with the moment rows scaled back by 1/L; normalised by
      // its largest entry first, so that neither a huge nor a tiny y over- or underflows.
      Vector6d cert = y;
      cert.tail<3>() *= inv_l;
      const double big = cert.template lpNorm<Eigen::Infinity>();
      if (certified && std::isfinite(big) && big > 0) {
        cert /= big;
        const double norm = cert.norm();
        cert /= norm;
        bound *= q_norm / (big * norm);
        // What is reported must prove it in the units it is given in; otherwise go on.
        certified = std::isfinite(bound) && cert.allFinite() && cert.dot(problem.wrench_W) < -bound;
      } else {
        certified = false;
      }
      if (certified) {
        r.certificate = cert;
        r.certificate_bound = bound;
        r.status = ExactStatus::kInfeasible;
        if (r.certificate_bound > 0)
          fail(ExactStatus::kInfeasible,
               "no admissible forces apply the wrench: certificate y.Q = %.4g < -%.4g",
               r.certificate.dot(problem.wrench_W), r.certificate_bound);
        else
          fail(ExactStatus::kInfeasible,
               "no forces in the cones apply the wrench: certificate y.Q = %.4g < 0",
               r.certificate.dot(problem.wrench_W));
        r.forces.resize(0);  // there are none
        r.ratios.resize(0);
        r.norm = 0;
        return;
      }
    }
    if (iter >= params.max_iterations) {
      fail(ExactStatus::kNotConverged, "not converged within %d iterations (gap %.2g)", iter,
           gap_rel);
      break;
    }

    // Scaling and factorisation.
    const double mu = (sz + tau * kappa) / (degree + 1.0);
    bool ok = true;
    for (int q = 0; q < np && ok; ++q) {
      auto& k = cs[q];
      ok = k.nt.compute(k.s, k.z);
      k.nt.apply(k.z, k.lambda);
      k.inv_lambda0 = 1.0 / k.lambda[0];
      k.nt.eigen(k.v_mat, k.w_eig_inv);
      for (int j = 0; j < D; ++j) k.w_eig_inv2[j] = k.w_eig_inv[j].square();
      if (k.any_bounded) {  // 1 and 1 where unbounded (sb = zb = 1 there)
        k.h_b = k.sb / k.zb;
        k.lambda_b = (k.sb * k.zb).sqrt();
      }
    }
    if (!ok) {
      fail(ExactStatus::kNotConverged, "numerical failure (cone interior) after %d iterations",
           iter);
      break;
    }
    if (!factor()) {
      fail(ExactStatus::kNotConverged, "numerical failure (KKT system) after %d iterations", iter);
      break;
    }
    solve_for_b(&Pack::x1, &Pack::zs1, &Pack::zb1, y1);
    const double inv_tau = 1.0 / tau;
    double denom = -kappa * inv_tau;
    for (int q = 0; q < np; ++q) {
      auto& k = cs[q];
      Lane t = k.zs1[0] * k.zs1[0];
      for (int j = 1; j < D; ++j) t += k.zs1[j] * k.zs1[j];
      for (int j = 0; j < D; ++j) {
        const Lane e = k.x1[j] - k.x[j] * inv_tau;
        t += e * k.p[j] * e;
      }
      if (k.any_bounded) t += k.h_b * k.zb1 * k.zb1;
      denom -= lane_sum(t, k.count);
    }

    // Predictor (affine scaling), then corrector with centring sigma = (1 - a_aff)^3.
    double dtau = 0, dkappa = 0, alpha = 0, sigma = 0;
    for (int pass = 0; pass < 2; ++pass) {
      const bool affine = pass == 0;
      const double eta = affine ? 1.0 : 1.0 - sigma;
      const double target = affine ? 0.0 : sigma * mu;
      const double rtk = -tau * kappa + (affine ? 0.0 : target - dtau * dkappa);
      for (int q = 0; q < np; ++q) {
        auto& k = cs[q];
        // v = lambda \ r_s, r_s = -lambda o lambda (- ds~ o dz~ + sigma mu e).
        Lane v[D];
        if (affine) {
          for (int j = 0; j < D; ++j) v[j] = -k.lambda[j];
        } else {
          Lane ll[D], dd[D], rs[D];
          detail::jordan_product<D>(k.lambda, k.lambda, ll);
          detail::jordan_product<D>(k.ds_scaled, k.dz_scaled, dd);
          for (int j = 0; j < D; ++j) rs[j] = -ll[j] - dd[j];
          rs[0] += target;
          detail::jordan_divide<D>(k.lambda, k.nt.inv_lambda_det, k.inv_lambda0, rs, v);
        }
        Lane wv[D];
        k.nt.apply(v, wv);
        for (int j = 0; j < D; ++j) {
          k.rhs_x[j] = -eta * k.rx[j];
          k.rhs_c[j] = -eta * k.rc[j] - wv[j];
          k.kkt_v_saved[j] = v[j];
        }
        if (k.any_bounded) {
          Lane rsb = -k.lambda_b * k.lambda_b;
          if (!affine) rsb += target - k.dsb_scaled * k.dzb_scaled;
          const Lane vb = k.bounded * (rsb / k.lambda_b);
          k.rhs_b = -eta * k.rb - k.h_b.sqrt() * vb;
          k.vb_saved = vb;
        } else {
          k.rhs_b.setZero();
        }
      }
      rhs_y = -eta * ry;
      kkt_solve_refined(&Pack::x2, &Pack::zs2, &Pack::zb2, y2);
      double num = -eta * rtau - rtk * inv_tau - b.dot(y2);
      for (int q = 0; q < np; ++q) {
        const auto& k = cs[q];
        Lane t = k.p[0] * k.x[0] * k.x2[0];
        for (int j = 1; j < D; ++j) t += k.p[j] * k.x[j] * k.x2[j];
        t *= 2.0 * inv_tau;
        if (k.any_bounded) t += k.ub * k.zb2;
        num -= lane_sum(t, k.count);
      }
      dtau = num / denom;
      dkappa = (rtk - kappa * dtau) * inv_tau;
      dy = y2 + dtau * y1;
      // Steps beyond kStepCap cannot change alpha (at most 1, and 0.99 of the step), so
      // each cone's is computed against that cap rather than the running minimum: the
      // square roots and divisions of the cones then do not wait on each other.
      constexpr double kStepCap = 1.02;
      double step = kStepCap;
      if (dtau < 0) step = std::min(step, -tau / dtau);
      if (dkappa < 0) step = std::min(step, -kappa / dkappa);
      for (int q = 0; q < np; ++q) {
        auto& k = cs[q];
        for (int j = 0; j < D; ++j) {
          k.dz_scaled[j] = k.zs2[j] + dtau * k.zs1[j];
          // In the scaled space (s = W lambda, z = W^-1 lambda): ds~ = v - W dz, and the
          // step to the boundary from the well-centred lambda, not from s and z, one of
          // which is close to the boundary near the optimum.
          k.ds_scaled[j] = k.kkt_v_saved[j] - k.dz_scaled[j];
        }
        if (!affine) {  // the predictor's direction is used only in the scaled space
          for (int j = 0; j < D; ++j) k.dx[j] = k.x2[j] + dtau * k.x1[j];
          k.nt.apply_inverse(k.dz_scaled, k.dzc);
          k.nt.apply(k.ds_scaled, k.dsc);
        }
        const Lane st =
            detail::soc_max_step<D>(k.lambda, k.ds_scaled, kStepCap, k.nt.lambda_det)
                .min(detail::soc_max_step<D>(k.lambda, k.dz_scaled, kStepCap, k.nt.lambda_det));
        step = lane_min(st, k.count, step);
        if (k.any_bounded) {
          const Lane wb = k.h_b.sqrt();
          k.dzb = k.zb2 + dtau * k.zb1;  // 0 where unbounded
          k.dzb_scaled = wb * k.dzb;
          k.dsb_scaled = k.vb_saved - k.dzb_scaled;
          k.dsb = wb * k.dsb_scaled;
          for (int l = 0; l < k.count; ++l) {
            if (!(k.bounded(l) > 0)) continue;
            if (k.dsb_scaled(l) < 0) step = std::min(step, -k.lambda_b(l) / k.dsb_scaled(l));
            if (k.dzb_scaled(l) < 0) step = std::min(step, -k.lambda_b(l) / k.dzb_scaled(l));
          }
        }
      }
      if (affine) {
        alpha = std::min(1.0, step);
        sigma = (1.0 - alpha) * (1.0 - alpha) * (1.0 - alpha);
      } else {
        // 0.99 of the way to the boundary, as ECOS and Clarabel do.
        alpha = std::min(1.0, 0.99 * step);
      }
    }
    if (!(alpha > 0) || !std::isfinite(dtau)) {
      fail(ExactStatus::kNotConverged, "numerical failure (no step) after %d iterations", iter);
      break;
    }
    y += alpha * dy;
    for (int q = 0; q < np; ++q) {
      auto& k = cs[q];
      for (int j = 0; j < D; ++j) {
        k.x[j] += alpha * k.dx[j];
        k.s[j] += alpha * k.dsc[j];
        k.z[j] += alpha * k.dzc[j];
      }
      if (k.any_bounded) {  // dsb = dzb = 0 where unbounded
        k.sb += alpha * k.dsb;
        k.zb += alpha * k.dzb;
      }
      reset_padding<D>(k);
    }
    tau += alpha * dtau;
    kappa += alpha * dkappa;
  }

  // Forces of the last point (optimal, or the best the iterations reached).
  const double unscale = q_norm / tau;
  for (int i = 0; i < m; ++i) {
    const auto& k = cs[i / kLanes];
    const int l = i % kLanes;
    double f[D];
    for (int j = 0; j < D; ++j) f[j] = unscale * k.scale[j](l) * k.x[j](l);
    for (int a = 0; a < 3; ++a)
      r.forces(D * i + a) = k.R[a][0](l) * f[0] + k.R[a][1](l) * f[1] + k.R[a][2](l) * f[2];
    if constexpr (D == 4) r.forces(D * i + 3) = f[3];
  }
  if (!r.forces.allFinite()) {
    r.forces.setZero();
    for (int i = 0; i < m; ++i) r.ratios(i) = kRatioNotPushing;
    r.norm = 0;
    if (r.status == ExactStatus::kOptimal)
      fail(ExactStatus::kNotConverged, "numerical failure: non-finite forces");
    return;
  }
  for (int i = 0; i < m; ++i)
    r.ratios(i) = friction_ratio(problem.model, contacts_[i], r.forces.segment(D * i, D));
  r.norm = r.forces.norm();
}

template class ExactSolverT<kHandMaxContacts>;
template class ExactSolverT<Eigen::Dynamic>;

}  // namespace handsim::gfo
