#include "handsim/gfo/exact_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>

#include "exact_stages.h"
#include "handsim/gfo/detail/small_cholesky.h"
#include "handsim/gfo/grasp_matrix.h"
#include "problem_check.h"
#include "workspace.h"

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

bool check_params(const ExactParams& params, char* message, std::size_t size) {
  if (!(params.gap_tolerance > 0 && params.gap_tolerance < 1))
    std::snprintf(message, size, "gap_tolerance must be in (0, 1), got %g", params.gap_tolerance);
  else if (!(params.feasibility_tolerance > 0 && params.feasibility_tolerance < 1))
    std::snprintf(message, size, "feasibility_tolerance must be in (0, 1), got %g",
                  params.feasibility_tolerance);
  else if (!(params.warm_start >= 0 && params.warm_start < 1))
    std::snprintf(message, size, "warm_start must be in [0, 1), got %g", params.warm_start);
  else if (params.max_iterations < 1)
    std::snprintf(message, size, "max_iterations must be >= 1, got %d", params.max_iterations);
  else
    return true;
  return false;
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
  detail::resize_workspace(r.forces, 0);
  detail::resize_workspace(r.ratios, 0);
  if (!check_params(params, r.message.data(), r.message.size())) {
    r.status = ExactStatus::kInvalidInput;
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
// The contacts are processed kLanes at a time, one per lane (see exact_pack.h); the
// stages are in exact_setup.cpp, exact_kkt.cpp and exact_iteration.cpp.
template <int MaxContacts>
template <int D>
void ExactSolverT<MaxContacts>::run(const GraspProblem& problem, const ExactParams& params,
                                    double inv_l, PerPack<detail::ExactPack<D>>& storage) {
  using detail::kLanes;
  const int m = static_cast<int>(problem.contacts.size());
  const detail::Packs<D> packs(storage.data(), static_cast<std::size_t>(detail::num_packs(m)));
  Result& r = result_;
  detail::resize_workspace(r.forces, D * m);
  r.forces.setZero();
  detail::resize_workspace(r.ratios, m);

  detail::Embedding e;
  if (!detail::load_problem<D>(std::span<const Contact>(contacts_.data(), m), problem.wrench_W,
                               inv_l, packs, e)) {
    // Nothing to balance: F = 0 is optimal and admissible.
    for (int i = 0; i < m; ++i) r.ratios(i) = kRatioNotPushing;
    r.status = ExactStatus::kOptimal;
    return;
  }
  detail::Schur schur;
  const bool warm = warm_m_ == m && warm_model_ == problem.model;
  if (!detail::start<D>(packs, e, schur, warm ? params.warm_start : 0.0, warm_y_)) {
    fail(ExactStatus::kDegenerateGrasp, "KKT system singular at the starting point");
    return;
  }
  warm_m_ = 0;

  for (int iter = 0;; ++iter) {
    r.iterations = iter;
    const detail::Residuals res = detail::residuals<D>(packs, e);
    if (!std::isfinite(res.rtau) || !std::isfinite(res.rx_max) || !std::isfinite(res.ry_max)) {
      fail(ExactStatus::kNotConverged, "numerical failure after %d iterations", iter);
      break;
    }
    if (converged(res, e, params)) {
      remember_optimum(packs, e, problem.model);
      break;
    }
    if (res.btz < 0 && certify_infeasible(packs, e, res.btz, problem.wrench_W, inv_l, params))
      return;
    if (iter >= params.max_iterations) {
      fail(ExactStatus::kNotConverged, "not converged within %d iterations (gap %.2g)", iter,
           r.gap);
      break;
    }
    if (!detail::scale_cones<D>(packs)) {
      fail(ExactStatus::kNotConverged, "numerical failure (cone interior) after %d iterations",
           iter);
      break;
    }
    if (!detail::factor_kkt<D>(packs, schur)) {
      fail(ExactStatus::kNotConverged, "numerical failure (KKT system) after %d iterations", iter);
      break;
    }
    if (!detail::step<D>(packs, e, schur, res)) {
      fail(ExactStatus::kNotConverged, "numerical failure (no step) after %d iterations", iter);
      break;
    }
  }
  write_forces(packs, e, problem.model);
}

// Stopping tests on the point divided by tau; sets the result's gap and residuals.
template <int MaxContacts>
bool ExactSolverT<MaxContacts>::converged(const detail::Residuals& res, const detail::Embedding& e,
                                          const ExactParams& params) {
  Result& r = result_;
  const double tau = e.tau;
  const double pcost = 0.5 * res.xPx / (tau * tau);
  const double dcost = -pcost - res.btz / tau;
  r.gap = std::abs(pcost - dcost) /
          std::max({std::abs(pcost), std::abs(dcost), std::numeric_limits<double>::min()});
  r.primal_residual = res.ry_max / tau / (1.0 + std::max({1.0, res.x_max / tau, res.s_max / tau}));
  r.dual_residual = res.rx_max / tau / (1.0 + std::max(res.px_max, res.z_max) / tau);
  return r.primal_residual <= params.feasibility_tolerance &&
         r.dual_residual <= params.feasibility_tolerance && r.gap <= params.gap_tolerance;
}

// The optimum, divided by tau, is the next solve's warm start.
template <int MaxContacts>
template <int D>
void ExactSolverT<MaxContacts>::remember_optimum(detail::Packs<D> packs, const detail::Embedding& e,
                                                 ContactModel model) {
  result_.status = ExactStatus::kOptimal;
  warm_y_ = e.y / e.tau;
  const double inv_tau = 1.0 / e.tau;
  for (detail::ExactPack<D>& pack : packs) {
    const detail::ConePoint<D>& point = pack.point;
    detail::ConePoint<D>& warm = pack.warm;
    for (int j = 0; j < D; ++j) {
      warm.x[j] = point.x[j] * inv_tau;
      warm.s[j] = point.s[j] * inv_tau;
      warm.z[j] = point.z[j] * inv_tau;
    }
    warm.sb = point.sb * inv_tau;
    warm.zb = point.zb * inv_tau;
  }
  warm_m_ = result_.num_contacts();
  warm_model_ = model;
}

// Infeasibility: b^T z < 0 with E^T y + e0 zb in K for every contact (tau -> 0). That
// alone is the proof (with zb >= 0, y . E u >= -sum zb ub for every admissible u), so it
// is accepted as soon as it holds, whether or not z has reached E^T y yet. True when the
// result is that certificate.
template <int MaxContacts>
template <int D>
bool ExactSolverT<MaxContacts>::certify_infeasible(detail::Packs<D> packs,
                                                   const detail::Embedding& e, double btz,
                                                   const Vector6d& wrench_W, double inv_l,
                                                   const ExactParams& params) {
  bool certified = true;
  double bound = 0;
  for (const detail::ExactPack<D>& pack : packs) {
    detail::Lane c[D];
    detail::pack_et_y<D>(pack.data, e.y, c);
    c[0] += pack.data.bounded * pack.point.zb;
    const detail::Lane min_eig = detail::soc_min_eig<D>(c);
    for (int l = 0; l < pack.data.count; ++l)
      certified = certified && min_eig(l) >= -params.feasibility_tolerance * -btz;
    bound += detail::lane_sum(pack.data.ub * pack.point.zb, pack.data.count);
  }
  // Physical units: y . (f, m) with the moment rows scaled back by 1/L; normalised by its
  // largest entry first, so that neither a huge nor a tiny y over- or underflows.
  Vector6d cert = e.y;
  cert.tail<3>() *= inv_l;
  const double big = cert.template lpNorm<Eigen::Infinity>();
  if (!certified || !std::isfinite(big) || !(big > 0)) return false;
  cert /= big;
  const double norm = cert.norm();
  cert /= norm;
  bound *= e.q_norm / (big * norm);
  // What is reported must prove it in the units it is given in; otherwise go on.
  if (!(std::isfinite(bound) && cert.allFinite() && cert.dot(wrench_W) < -bound)) return false;
  Result& r = result_;
  r.certificate = cert;
  r.certificate_bound = bound;
  if (r.certificate_bound > 0)
    fail(ExactStatus::kInfeasible,
         "no admissible forces apply the wrench: certificate y.Q = %.4g < -%.4g",
         r.certificate.dot(wrench_W), r.certificate_bound);
  else
    fail(ExactStatus::kInfeasible,
         "no forces in the cones apply the wrench: certificate y.Q = %.4g < 0",
         r.certificate.dot(wrench_W));
  detail::resize_workspace(r.forces, 0);  // there are none
  detail::resize_workspace(r.ratios, 0);
  r.norm = 0;
  return true;
}

// Forces of the last point (optimal, or the best the iterations reached), in world axes.
template <int MaxContacts>
template <int D>
void ExactSolverT<MaxContacts>::write_forces(detail::Packs<D> packs, const detail::Embedding& e,
                                             ContactModel model) {
  using detail::kLanes;
  Result& r = result_;
  const int m = r.num_contacts();
  const double unscale = e.q_norm / e.tau;
  for (int i = 0; i < m; ++i) {
    const detail::ExactPack<D>& pack = packs[i / kLanes];
    const int l = i % kLanes;
    double f[D];
    for (int j = 0; j < D; ++j) f[j] = unscale * pack.data.scale[j](l) * pack.point.x[j](l);
    const auto& R = pack.data.R;
    for (int a = 0; a < 3; ++a)
      r.forces(D * i + a) = R[a][0](l) * f[0] + R[a][1](l) * f[1] + R[a][2](l) * f[2];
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
    r.ratios(i) = friction_ratio(model, contacts_[i], r.forces.segment(D * i, D));
  r.norm = r.forces.norm();
}

template class ExactSolverT<kHandMaxContacts>;
template class ExactSolverT<Eigen::Dynamic>;

}  // namespace handsim::gfo
