#include "handsim/gfo/exact_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>

#include "handsim/gfo/grasp_matrix.h"
#include "problem_check.h"
#include "handsim/gfo/detail/small_cholesky.h"
#include "soc.h"

namespace handsim::gfo {

const char* to_string(ExactStatus status) {
  switch (status) {
    case ExactStatus::kOptimal: return "optimal";
    case ExactStatus::kInfeasible: return "infeasible";
    case ExactStatus::kNotConverged: return "not_converged";
    case ExactStatus::kDegenerateGrasp: return "degenerate_grasp";
    case ExactStatus::kInvalidInput: return "invalid_input";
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
    fail(ExactStatus::kInvalidInput, "gap_tolerance must be in (0, 1), got %g", params.gap_tolerance);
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
    if constexpr (MaxContacts == Eigen::Dynamic) point_.resize(m);
    run<3>(problem, params, inv_l, point_);
  } else {
    if constexpr (MaxContacts == Eigen::Dynamic) soft_.resize(m);
    run<4>(problem, params, inv_l, soft_);
  }
  return r;
}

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
template <int MaxContacts>
template <int D>
void ExactSolverT<MaxContacts>::run(const GraspProblem& problem, const ExactParams& params,
                                    double inv_l, PerContact<detail::ExactContact<D>>& cs) {
  using Vec = Eigen::Matrix<double, D, 1>;
  using detail::NtScaling;
  const int m = static_cast<int>(problem.contacts.size());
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
  for (int i = 0; i < m; ++i) {
    const Contact& c = contacts_[i];
    auto& k = cs[i];
    const Eigen::Vector3d t1 = c.n_W.unitOrthogonal();
    k.R.col(0) = c.n_W;
    k.R.col(1) = t1;
    k.R.col(2) = c.n_W.cross(t1);
    if constexpr (D == 3) k.scale << 1.0 / c.mu, 1.0, 1.0;
    else k.scale << 1.0, c.mu, c.mu, c.mu_torsion;
    const Eigen::Vector3d s = c.p_OC_W * inv_l;
    for (int j = 0; j < 3; ++j) {
      k.E.col(j).template head<3>() = k.scale(j) * k.R.col(j);
      k.E.col(j).template tail<3>() = k.scale(j) * s.cross(Eigen::Vector3d(k.R.col(j)));
    }
    if constexpr (D == 4) {
      k.E.col(3).template head<3>().setZero();
      k.E.col(3).template tail<3>() = (k.scale(3) * inv_l) * c.n_W;
    }
    k.p = 2.0 * k.scale.array().square().matrix();
    k.bounded = std::isfinite(c.max_normal_force);
    k.ub = k.bounded ? c.max_normal_force / (k.scale(0) * q_norm) : 0.0;
    num_bounds += k.bounded;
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
  // Both are positive definite, so Cholesky needs no pivoting. The D x D work is plain
  // loops (3-vectors do not fill SIMD registers, and Eigen's fixed-size LLT costs several
  // times the arithmetic); the work on 6-row blocks is Eigen's, which vectorises it.
  using C = detail::ExactContact<D>;
  detail::Cholesky<6> chol6;
  auto factor = [&]() {
    double S[6][6] = {};
    for (int i = 0; i < m; ++i) {
      auto& k = cs[i];
      const double bound_weight = k.bounded ? 1.0 / k.h_b : 0.0;
      double M[D][D];
      for (int a = 0; a < D; ++a)
        for (int c = 0; c <= a; ++c) {
          double v = bound_weight * k.v_mat(0, a) * k.v_mat(0, c);
          for (int r = 0; r < D; ++r) v += k.v_mat(r, a) * k.p(r) * k.v_mat(r, c);
          M[a][c] = v;
        }
      for (int a = 0; a < D; ++a) M[a][a] += k.w_eig_inv2(a);
      if (!k.chol.factor(M)) return false;
      // M = L L^T: E V M^-1 (E V)^T = G G^T with G = E V L^-T, by forward substitution on
      // whole columns.
      const Eigen::Matrix<double, 6, D> ev = k.E.lazyProduct(k.v_mat);
      for (int j = 0; j < D; ++j) {
        Vector6d col = ev.col(j);
        for (int l = 0; l < j; ++l) col -= k.chol.lower(j, l) * k.g.col(l);
        k.g.col(j) = col * k.chol.inv_diag(j);
      }
      for (int a = 0; a < 6; ++a)
        for (int c = 0; c <= a; ++c) {
          double v = 0;
          for (int j = 0; j < D; ++j) v += k.g(a, j) * k.g(c, j);
          S[a][c] += v;
        }
    }
    return chol6.factor(S);
  };
  // Solves with the right-hand side in rhs_x, rhs_y, rhs_c, rhs_b; xc_zero: rhs_x and
  // rhs_c are zero (the system for b), and are not read.
  Vector6d rhs_y;
  auto kkt_solve = [&](Vec C::*out_x, Vec C::*out_z, double C::*out_zb, Vector6d& out_y,
                       bool xc_zero = false) {
    double t[6];
    for (int a = 0; a < 6; ++a) t[a] = -rhs_y(a);
    for (int i = 0; i < m; ++i) {
      auto& k = cs[i];
      if (xc_zero && !k.bounded) {
        k.rc_eig.setZero();
        k.kkt_v.setZero();
        continue;
      }
      double rt[D];
      if (xc_zero) {
        k.rc_eig.setZero();
        for (int j = 0; j < D; ++j) rt[j] = 0;
      } else {
        for (int j = 0; j < D; ++j) {
          double c = 0, x = 0;
          for (int r = 0; r < D; ++r) {
            c += k.v_mat(r, j) * k.rhs_c(r);
            x += k.v_mat(r, j) * k.rhs_x(r);
          }
          k.rc_eig(j) = c;
          rt[j] = x - k.w_eig_inv2(j) * c;
        }
      }
      if (k.bounded) {
        const double f = k.rhs_b / k.h_b;
        for (int j = 0; j < D; ++j) rt[j] += f * k.v_mat(0, j);
      }
      k.chol.solve_lower(rt);
      for (int j = 0; j < D; ++j) k.kkt_v(j) = rt[j];
      for (int a = 0; a < 6; ++a)
        for (int j = 0; j < D; ++j) t[a] += k.g(a, j) * rt[j];
    }
    chol6.solve_in_place(t);
    for (int a = 0; a < 6; ++a) out_y(a) = t[a];
    for (int i = 0; i < m; ++i) {
      auto& k = cs[i];
      double xe[D], ze[D];  // du and W dz in the eigenbasis
      for (int j = 0; j < D; ++j) {
        double v = k.kkt_v(j);
        for (int a = 0; a < 6; ++a) v -= k.g(a, j) * t[a];
        xe[j] = v;
      }
      k.chol.solve_upper(xe);
      // W dz = -W^-1 (du + rhs_c): diagonal here, so W^-2 is never applied.
      for (int j = 0; j < D; ++j) ze[j] = -k.w_eig_inv(j) * (xe[j] + k.rc_eig(j));
      Vec& x = k.*out_x;
      Vec& z = k.*out_z;
      for (int r = 0; r < D; ++r) {
        double vx = 0, vz = 0;
        for (int j = 0; j < D; ++j) {
          vx += k.v_mat(r, j) * xe[j];
          vz += k.v_mat(r, j) * ze[j];
        }
        x(r) = vx;
        z(r) = vz;
      }
      k.*out_zb = k.bounded ? (x(0) - k.rhs_b) / k.h_b : 0.0;
    }
  };

  // A normal-force bound adds e0 e0^T / h_b to M, with 1/h_b large when it is active: a
  // second large term, oblique to the eigenbasis. With bounds each solve is therefore
  // refined against the residual of the full system; without, the eigenbasis solve is
  // accurate to rounding (residuals ~1e-15 relative on the paper's examples) and the
  // refinement would only cost.
  constexpr int kRefinements = 3;
  constexpr double kRefineTolerance = 1e-14;
  auto kkt_solve_refined = [&](Vec C::*out_x, Vec C::*out_z, double C::*out_zb, Vector6d& out_y,
                               bool xc_zero = false) {
    if (num_bounds == 0) {
      kkt_solve(out_x, out_z, out_zb, out_y, xc_zero);
      return;
    }
    for (int i = 0; i < m; ++i) {
      auto& k = cs[i];
      k.orig_x = k.rhs_x;
      k.orig_c = k.rhs_c;
      k.orig_b = k.rhs_b;
    }
    const Vector6d orig_y = rhs_y;
    double rhs_norm = std::max(1.0, orig_y.template lpNorm<Eigen::Infinity>());
    for (int i = 0; i < m; ++i) {
      const auto& k = cs[i];
      rhs_norm = std::max({rhs_norm, k.orig_x.template lpNorm<Eigen::Infinity>(),
                           k.orig_c.template lpNorm<Eigen::Infinity>(), std::abs(k.orig_b)});
    }
    kkt_solve(out_x, out_z, out_zb, out_y, xc_zero);
    for (int pass = 0; pass < kRefinements; ++pass) {
      rhs_y = orig_y;
      for (int i = 0; i < m; ++i) {
        auto& k = cs[i];
        const Vec& x = k.*out_x;
        // Residuals in the scaled variable: W^2 (condition 1/mu^2 near the optimum) never
        // appears, only W and W^-1.
        k.rhs_x = k.orig_x - (k.p.cwiseProduct(x) + k.E.transpose() * out_y -
                              k.winv_mat * k.*out_z);
        k.rhs_c = k.orig_c + x + k.w_mat * k.*out_z;
        if (k.bounded) {
          k.rhs_x(0) -= k.*out_zb;
          k.rhs_b = k.orig_b - (x(0) - k.h_b * k.*out_zb);
        }
        rhs_y.noalias() -= k.E * x;
      }
      double residual = rhs_y.template lpNorm<Eigen::Infinity>();
      for (int i = 0; i < m; ++i) {
        const auto& k = cs[i];
        residual = std::max({residual, k.rhs_x.template lpNorm<Eigen::Infinity>(),
                             k.rhs_c.template lpNorm<Eigen::Infinity>(), std::abs(k.rhs_b)});
      }
      // Early iterations are accurate to rounding already.
      if (residual <= kRefineTolerance * rhs_norm) break;
      Vector6d fix_y;
      kkt_solve(&C::fix_x, &C::fix_zs, &C::fix_zb, fix_y);
      out_y += fix_y;
      for (int i = 0; i < m; ++i) {
        auto& k = cs[i];
        k.*out_x += k.fix_x;
        k.*out_z += k.fix_zs;
        k.*out_zb += k.fix_zb;
      }
    }
  };

  // The system with right-hand side (0, b): the starting point (with W = I) and the
  // embedding's extra direction in every iteration.
  auto solve_for_b = [&](Vec C::*out_x, Vec C::*out_z, double C::*out_zb, Vector6d& out_y) {
    for (int i = 0; i < m; ++i) {
      auto& k = cs[i];
      k.rhs_x.setZero();
      k.rhs_c.setZero();
      k.rhs_b = k.ub;
    }
    rhs_y = b;
    kkt_solve_refined(out_x, out_z, out_zb, out_y, true);
  };

  // Starting point: the KKT solution with W = I (the least-squares point of E u = b),
  // s = -z, then both shifted into the interior by a multiple of the cone's identity.
  for (int i = 0; i < m; ++i) {
    cs[i].v_mat.setIdentity();
    cs[i].w_eig_inv.setOnes();
    cs[i].w_eig_inv2.setOnes();
    cs[i].w_mat.setIdentity();
    cs[i].winv_mat.setIdentity();
    cs[i].h_b = 1;
  }
  Vector6d y, y1, y2, dy;
  if (!factor()) {
    fail(ExactStatus::kDegenerateGrasp, "KKT system singular at the starting point");
    return;
  }
  solve_for_b(&C::x, &C::z, &C::zb, y);
  double shift_s = -std::numeric_limits<double>::infinity();
  double shift_z = shift_s;
  for (int i = 0; i < m; ++i) {
    auto& k = cs[i];
    k.s = -k.z;
    shift_s = std::max(shift_s, -detail::soc_min_eig<D>(k.s));
    shift_z = std::max(shift_z, -detail::soc_min_eig<D>(k.z));
    if (k.bounded) {
      k.sb = -k.zb;
      shift_s = std::max(shift_s, -k.sb);
      shift_z = std::max(shift_z, -k.zb);
    }
  }
  for (int i = 0; i < m; ++i) {
    auto& k = cs[i];
    if (shift_s >= 0) k.s(0) += 1.0 + shift_s;
    if (shift_z >= 0) k.z(0) += 1.0 + shift_z;
    if (!k.bounded) {
      k.sb = k.zb = 1;  // unused: kept finite
    } else {
      if (shift_s >= 0) k.sb += 1.0 + shift_s;
      if (shift_z >= 0) k.zb += 1.0 + shift_z;
    }
  }
  double tau = 1, kappa = 1;
  const double lw = params.warm_start;
  if (lw > 0 && warm_m_ == m && warm_model_ == problem.model) {
    y = lw * warm_y_ + (1 - lw) * y;
    for (int i = 0; i < m; ++i) {
      auto& k = cs[i];
      k.x = lw * k.wx + (1 - lw) * k.x;
      k.s = lw * k.ws + (1 - lw) * k.s;
      k.z = lw * k.wz + (1 - lw) * k.z;
      if (k.bounded) {
        k.sb = lw * k.wsb + (1 - lw) * k.sb;
        k.zb = lw * k.wzb + (1 - lw) * k.zb;
      }
    }
    kappa = 1 - lw;
  }
  warm_m_ = 0;

  const double tol_gap = params.gap_tolerance;
  const double tol_feas = params.feasibility_tolerance;
  for (int iter = 0;; ++iter) {
    r.iterations = iter;
    // Residuals of the embedding.
    Vector6d ry = -tau * b;
    double xPx = 0, btz = b.dot(y), sz = 0;
    double x_max = 0, s_max = 0, z_max = y.template lpNorm<Eigen::Infinity>(), px_max = 0;
    double ry_max = 0, rx_max = 0;
    for (int i = 0; i < m; ++i) {
      auto& k = cs[i];
      const Vec px = k.p.cwiseProduct(k.x);
      xPx += k.x.dot(px);
      ry.noalias() += k.E * k.x;
      k.rx = px + k.E.transpose() * y - k.z;
      k.rc = k.s - k.x;
      sz += k.s.dot(k.z);
      if (k.bounded) {
        k.rx(0) += k.zb;
        k.rb = k.x(0) + k.sb - k.ub * tau;
        btz += k.ub * k.zb;
        sz += k.sb * k.zb;
        ry_max = std::max(ry_max, std::abs(k.rb));
        s_max = std::max(s_max, std::abs(k.sb));
        z_max = std::max(z_max, std::abs(k.zb));
      } else {
        k.rb = 0;
      }
      ry_max = std::max(ry_max, k.rc.template lpNorm<Eigen::Infinity>());
      rx_max = std::max(rx_max, k.rx.template lpNorm<Eigen::Infinity>());
      x_max = std::max(x_max, k.x.template lpNorm<Eigen::Infinity>());
      s_max = std::max(s_max, k.s.template lpNorm<Eigen::Infinity>());
      z_max = std::max(z_max, k.z.template lpNorm<Eigen::Infinity>());
      px_max = std::max(px_max, px.template lpNorm<Eigen::Infinity>());
    }
    ry_max = std::max(ry_max, ry.template lpNorm<Eigen::Infinity>());
    const double rtau = btz + kappa + xPx / tau;
    if (!std::isfinite(rtau) || !std::isfinite(rx_max) || !std::isfinite(ry_max)) {
      fail(ExactStatus::kNotConverged, "numerical failure after %d iterations", iter);
      break;
    }

    // Stopping tests on the point divided by tau.
    const double pcost = 0.5 * xPx / (tau * tau);
    const double dcost = -pcost - btz / tau;
    const double gap_rel = std::abs(pcost - dcost) /
                           std::max({std::abs(pcost), std::abs(dcost), std::numeric_limits<double>::min()});
    r.gap = gap_rel;
    r.primal_residual = ry_max / tau / (1.0 + std::max({1.0, x_max / tau, s_max / tau}));
    r.dual_residual = rx_max / tau / (1.0 + std::max(px_max, z_max) / tau);
    if (r.primal_residual <= tol_feas && r.dual_residual <= tol_feas && gap_rel <= tol_gap) {
      r.status = ExactStatus::kOptimal;
      warm_y_ = y / tau;
      for (int i = 0; i < m; ++i) {
        auto& k = cs[i];
        k.wx = k.x / tau;
        k.ws = k.s / tau;
        k.wz = k.z / tau;
        k.wsb = k.sb / tau;
        k.wzb = k.zb / tau;
      }
      warm_m_ = m;
      warm_model_ = problem.model;
      break;
    }
    // Infeasibility: b^T z < 0 with E^T y + e0 zb in K for every contact (tau -> 0).
    if (btz < 0) {
      bool certified = true;
      for (int i = 0; i < m && certified; ++i) {
        auto& k = cs[i];
        Vec c = k.E.transpose() * y;
        if (k.bounded) c(0) += k.zb;
        certified = detail::soc_min_eig<D>(c) >= -tol_feas * -btz &&
                    (c - k.z).template lpNorm<Eigen::Infinity>() <= 1e-6 * -btz;
      }
      // Physical units: y . (f, m) with the moment rows scaled back by 1/L; normalised by
      // its largest entry first, so that neither a huge nor a tiny y over- or underflows.
      Vector6d cert = y;
      cert.tail<3>() *= inv_l;
      const double big = cert.template lpNorm<Eigen::Infinity>();
      double bound = 0;
      for (int i = 0; i < m; ++i)
        if (cs[i].bounded) bound += cs[i].ub * cs[i].zb;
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
    for (int i = 0; i < m && ok; ++i) {
      auto& k = cs[i];
      NtScaling<D> nt;
      ok = nt.compute(k.s, k.z);
      k.w_mat = nt.matrix();
      k.winv_mat = nt.inverse_matrix();
      k.lambda.noalias() = k.w_mat * k.z;
      k.lambda_det = nt.lambda_det;
      k.inv_lambda_det = nt.inv_lambda_det;
      k.inv_lambda0 = 1.0 / k.lambda(0);
      Vec w_eig;
      nt.eigen(k.v_mat, w_eig, k.w_eig_inv);
      k.w_eig_inv2 = k.w_eig_inv.cwiseAbs2();
      if (k.bounded) {
        k.h_b = k.sb / k.zb;
        k.lambda_b = std::sqrt(k.sb * k.zb);
      }
    }
    if (!ok) {
      fail(ExactStatus::kNotConverged, "numerical failure (cone interior) after %d iterations", iter);
      break;
    }
    if (!factor()) {
      fail(ExactStatus::kNotConverged, "numerical failure (KKT system) after %d iterations", iter);
      break;
    }
    solve_for_b(&C::x1, &C::zs1, &C::zb1, y1);
    const double inv_tau = 1.0 / tau;
    double denom = -kappa * inv_tau;
    for (int i = 0; i < m; ++i) {
      auto& k = cs[i];
      const Vec e = k.x1 - k.x * inv_tau;
      denom -= e.dot(k.p.cwiseProduct(e)) + k.zs1.squaredNorm();
      if (k.bounded) denom -= k.h_b * k.zb1 * k.zb1;
    }

    // Predictor (affine scaling), then corrector with centring sigma = (1 - a_aff)^3.
    double dtau = 0, dkappa = 0, alpha = 0, sigma = 0;
    for (int pass = 0; pass < 2; ++pass) {
      const bool affine = pass == 0;
      const double eta = affine ? 1.0 : 1.0 - sigma;
      const double target = affine ? 0.0 : sigma * mu;
      const double rtk = -tau * kappa + (affine ? 0.0 : target - dtau * dkappa);
      for (int i = 0; i < m; ++i) {
        auto& k = cs[i];
        // v = lambda \ r_s, r_s = -lambda o lambda (- ds~ o dz~ + sigma mu e).
        Vec v;
        if (affine) {
          v = -k.lambda;
        } else {
          Vec rs = -detail::jordan_product<D>(k.lambda, k.lambda) -
                   detail::jordan_product<D>(k.ds_scaled, k.dz_scaled);
          rs(0) += target;
          v = detail::jordan_divide<D>(k.lambda, k.inv_lambda_det, k.inv_lambda0, rs);
        }
        k.rhs_x = -eta * k.rx;
        k.rhs_c = -eta * k.rc - k.w_mat * v;
        k.kkt_v_saved = v;
        if (k.bounded) {
          const double rsb = -k.lambda_b * k.lambda_b +
                             (affine ? 0.0 : target - k.dsb_scaled * k.dzb_scaled);
          const double vb = rsb / k.lambda_b;
          k.rhs_b = -eta * k.rb - std::sqrt(k.h_b) * vb;
          k.vb_saved = vb;
        } else {
          k.rhs_b = 0;
        }
      }
      rhs_y = -eta * ry;
      kkt_solve_refined(&C::x2, &C::zs2, &C::zb2, y2);
      double num = -eta * rtau - rtk * inv_tau - b.dot(y2);
      for (int i = 0; i < m; ++i) {
        const auto& k = cs[i];
        num -= (2.0 * inv_tau) * k.p.cwiseProduct(k.x).dot(k.x2);
        if (k.bounded) num -= k.ub * k.zb2;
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
      for (int i = 0; i < m; ++i) {
        auto& k = cs[i];
        k.dz_scaled = k.zs2 + dtau * k.zs1;
        // In the scaled space (s = W lambda, z = W^-1 lambda): ds~ = v - W dz, and the
        // step to the boundary from the well-centred lambda, not from s and z, one of which
        // is close to the boundary near the optimum.
        k.ds_scaled = k.kkt_v_saved - k.dz_scaled;
        if (!affine) {  // the predictor's direction is used only in the scaled space
          k.dx = k.x2 + dtau * k.x1;
          k.dzc.noalias() = k.winv_mat * k.dz_scaled;
          k.dsc.noalias() = k.w_mat * k.ds_scaled;
        }
        step = std::min({step, detail::soc_max_step<D>(k.lambda, k.ds_scaled, kStepCap, k.lambda_det),
                         detail::soc_max_step<D>(k.lambda, k.dz_scaled, kStepCap, k.lambda_det)});
        if (k.bounded) {
          const double wb = std::sqrt(k.h_b);
          k.dzb = k.zb2 + dtau * k.zb1;
          k.dzb_scaled = wb * k.dzb;
          k.dsb_scaled = k.vb_saved - k.dzb_scaled;
          k.dsb = wb * k.dsb_scaled;
          if (k.dsb_scaled < 0) step = std::min(step, -k.lambda_b / k.dsb_scaled);
          if (k.dzb_scaled < 0) step = std::min(step, -k.lambda_b / k.dzb_scaled);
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
    for (int i = 0; i < m; ++i) {
      auto& k = cs[i];
      k.x += alpha * k.dx;
      k.s += alpha * k.dsc;
      k.z += alpha * k.dzc;
      if (k.bounded) {
        k.sb += alpha * k.dsb;
        k.zb += alpha * k.dzb;
      }
    }
    tau += alpha * dtau;
    kappa += alpha * dkappa;
  }

  // Forces of the last point (optimal, or the best the iterations reached).
  const double unscale = q_norm / tau;
  for (int i = 0; i < m; ++i) {
    const auto& k = cs[i];
    const Vec f = unscale * k.scale.cwiseProduct(k.x);
    r.forces.template segment<3>(D * i) = k.R * f.template head<3>();
    if constexpr (D == 4) r.forces(D * i + 3) = f(3);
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
