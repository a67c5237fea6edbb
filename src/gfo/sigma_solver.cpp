#include "handsim/gfo/sigma_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "handsim/gfo/grasp_matrix.h"
#include "problem_check.h"
#include "workspace.h"

#include <Eigen/LU>

namespace handsim::gfo {

const char* to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged:
      return "converged";
    case SolveStatus::kNotConverged:
      return "not_converged";
    case SolveStatus::kWeightsAtBound:
      return "weights_at_bound";
    case SolveStatus::kDegenerateGrasp:
      return "degenerate_grasp";
    case SolveStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

bool check_params(const SigmaParams& params, char* message, std::size_t size) {
  if (!(params.alpha > 0 && params.alpha < 1))
    std::snprintf(message, size, "alpha must be in (0, 1), got %g", params.alpha);
  else if (!(params.dead_band > 0 && params.dead_band <= 1))
    std::snprintf(message, size, "dead_band must be in (0, 1], got %g", params.dead_band);
  else if (params.max_iterations < 1)
    std::snprintf(message, size, "max_iterations must be >= 1, got %d", params.max_iterations);
  else if (!(params.gravity > 0 && std::isfinite(params.gravity)))
    std::snprintf(message, size, "gravity must be positive and finite, got %g", params.gravity);
  else
    return true;
  return false;
}

template <int MaxContacts>
void SigmaSolverT<MaxContacts>::fail(SolveStatus status, const char* format, ...) {
  result_.status = status;
  std::va_list args;
  va_start(args, format);
  std::vsnprintf(result_.message.data(), result_.message.size(), format, args);
  va_end(args);
}

template <int MaxContacts>
const typename SigmaSolverT<MaxContacts>::Result& SigmaSolverT<MaxContacts>::solve(
    const GraspProblem& problem, const SigmaParams& params) {
  return run(problem, params, nullptr);
}

template <int MaxContacts>
const typename SigmaSolverT<MaxContacts>::Result& SigmaSolverT<MaxContacts>::solve(
    const GraspProblem& problem, const SigmaParams& params, std::span<const double> sigma0) {
  if (sigma0.size() != problem.contacts.size()) {
    result_.iterations = 0;
    clear_result();
    result_.norm = 0;
    fail(SolveStatus::kInvalidInput, "warm start has %zu weights for %zu contacts", sigma0.size(),
         problem.contacts.size());
    return result_;
  }
  return run(problem, params, sigma0.data());
}

template <int MaxContacts>
const typename SigmaSolverT<MaxContacts>::Result& SigmaSolverT<MaxContacts>::solve_warm(
    const GraspProblem& problem, const SigmaParams& params) {
  const bool have = result_.sigma.size() > 0 &&
                    result_.sigma.size() == static_cast<Eigen::Index>(problem.contacts.size());
  return run(problem, params, have ? result_.sigma.data() : nullptr);
}

template <int MaxContacts>
bool SigmaSolverT<MaxContacts>::validate(const GraspProblem& problem, const SigmaParams& params,
                                         const double* sigma0) {
  const int m = static_cast<int>(problem.contacts.size());
  if (!check_params(params, result_.message.data(), result_.message.size())) {
    result_.status = SolveStatus::kInvalidInput;
    return false;
  }
  if (!(problem.mass > 0 && std::isfinite(problem.mass))) {
    fail(SolveStatus::kInvalidInput, "mass must be positive and finite, got %g", problem.mass);
    return false;
  }
  if (!detail::check_problem(problem, MaxContacts == Eigen::Dynamic ? -1 : MaxContacts,
                             result_.message.data(), result_.message.size())) {
    result_.status = SolveStatus::kInvalidInput;
    return false;
  }
  if (sigma0 != nullptr)
    for (int i = 0; i < m; ++i)
      if (!(sigma0[i] > 0 && std::isfinite(sigma0[i]))) {
        fail(SolveStatus::kInvalidInput,
             "contact %d: warm-start sigma must be positive and finite, got %g", i + 1, sigma0[i]);
        return false;
      }
  return true;
}

// F(sigma) = W+ Q + 1/2 (I - W+ W) N sigma without forming W+: with A = W W^T and
// Y = A^-1 [Q, W N], block i of W^T y is y_f + y_m x s_i (+ n_i . y_m / L for SFCE), where
// s_i = r_i / L. A = [m I, -S; S, A_mm] with S = [sum s_i]x, so A y = b reduces to the 3x3
// Schur complement C = A_mm + S S / m:  C y_m = b_m - S b_f / m,  y_f = (b_f + S y_m) / m.
// W has full rank exactly when C is non-singular. Everything is then expressed in each
// contact's frame (n, t1, t2), where the cone test needs no projection.
template <int MaxContacts>
bool SigmaSolverT<MaxContacts>::build(const GraspProblem& problem, const SigmaParams& params) {
  const int m = num_contacts_;
  const bool soft = problem.model == ContactModel::kSoft;
  const int d = vars_per_contact(problem.model);
  const double l = grasp_length_scale(std::span<const Contact>(contacts_.data(), m));
  const double inv_l = 1.0 / l;
  const double inv_m = 1.0 / m;

  const detail::GramSchur gram = detail::gram_schur(problem.model, contacts_.data(), m, inv_l);
  if (!gram.full_rank) {
    fail(SolveStatus::kDegenerateGrasp,
         "grasp matrix is rank deficient (contacts collinear or coincident?)");
    return false;
  }
  const Eigen::Matrix3d& S = gram.S;
  // Positive definite and well conditioned now: an explicit inverse (cofactors) makes each
  // right-hand side a 3x3 product.
  const Eigen::Matrix3d C_inv = gram.C.inverse();
  auto solve_A = [&](Eigen::Ref<Eigen::Matrix<double, 6, 1>> y) {
    const Eigen::Vector3d b_f = y.head<3>();
    const Eigen::Vector3d y_m = C_inv * (y.tail<3>() - (S * b_f) * inv_m);
    y.head<3>() = (b_f + S * y_m) * inv_m;
    y.tail<3>() = y_m;
  };

  // Right-hand sides: Q (scaled moment), then W N column by column.
  detail::resize_workspace(rhs_, 6, m + 1);
  rhs_.col(0).template head<3>() = problem.wrench_W.template head<3>();
  rhs_.col(0).template tail<3>() = problem.wrench_W.template tail<3>() * inv_l;
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector3d& n = contacts_[i].n_W;
    rhs_.col(i + 1).template head<3>() = n;
    rhs_.col(i + 1).template tail<3>() = (contacts_[i].p_OC_W * inv_l).cross(n);
  }
  for (int j = 0; j <= m; ++j) solve_A(rhs_.col(j));

  detail::resize_workspace(Fc0_, d * m);
  detail::resize_workspace(Pc_, d * m, m);
  detail::resize_workspace(mu2_, m);
  detail::resize_workspace(band2_, m);
  detail::resize_workspace(sigma_lo_, m);
  detail::resize_workspace(sigma_hi_, m);
  for (int i = 0; i < m; ++i) {
    const Contact& c = contacts_[i];
    Frame& fr = frames_[i];
    fr.t1 = c.n_W.unitOrthogonal();
    fr.t2 = c.n_W.cross(fr.t1);
    fr.torsion_scale = soft ? c.mu / c.mu_torsion : 0.0;
    mu2_(i) = c.mu * c.mu;
    band2_(i) = mu2_(i) * params.dead_band * params.dead_band;
    sigma_lo_(i) = kSigmaFloor * sigma_init_(i);
    sigma_hi_(i) = kSigmaCap * sigma_init_(i);
    const Eigen::Vector3d s = c.p_OC_W * inv_l;
    // Column 0 gives W+ Q; column j+1 gives W+ W N e_j.
    for (int j = 0; j <= m; ++j) {
      const Eigen::Vector3d y_f = rhs_.col(j).template head<3>();
      const Eigen::Vector3d y_m = rhs_.col(j).template tail<3>();
      const Eigen::Vector3d f = y_f + y_m.cross(s);
      const double moment = soft ? c.n_W.dot(y_m) * inv_l : 0.0;
      // Rows grouped by component (all f_n, all t1, all t2, all moments): the cone test
      // then works on whole arrays.
      double* out = j == 0 ? Fc0_.data() : &Pc_(0, j - 1);
      const double sign = j == 0 ? 1.0 : -0.5;
      out[i] = sign * c.n_W.dot(f);
      out[m + i] = sign * fr.t1.dot(f);
      out[2 * m + i] = sign * fr.t2.dot(f);
      if (soft) out[3 * m + i] = sign * moment * fr.torsion_scale;
    }
    Pc_(i, i) += 0.5;  // + 1/2 N: the normal component of contact i's own column
  }
  if (!Fc0_.allFinite() || !Pc_.allFinite()) {
    fail(SolveStatus::kDegenerateGrasp, "grasp matrix too ill-conditioned to invert");
    return false;
  }
  return true;
}

// Up to kMaxFixedContacts contacts (and within the solver's capacity) the loops get
// compile-time trip counts (unrolled, vectorised, copies on the stack); beyond, the same
// code runs with runtime sizes.
constexpr int kMaxFixedContacts = 8;

template <int MaxContacts>
template <int D, int M>
void SigmaSolverT<MaxContacts>::iterate_from(int m, const SigmaParams& params) {
  if constexpr (M > kMaxFixedContacts || (MaxContacts != Eigen::Dynamic && M > MaxContacts)) {
    iterate_sized<D, Eigen::Dynamic>(params);
  } else {
    if (m == M)
      iterate_sized<D, M>(params);
    else
      iterate_from<D, M + 1>(m, params);
  }
}

template <int MaxContacts>
void SigmaSolverT<MaxContacts>::iterate(const GraspProblem& problem, const SigmaParams& params) {
  const int m = num_contacts_;
  detail::resize_workspace(Fc_, vars_per_contact(problem.model) * m);
  if (problem.model == ContactModel::kPoint)
    iterate_from<3, min_contacts(ContactModel::kPoint)>(m, params);
  else
    iterate_from<4, min_contacts(ContactModel::kSoft)>(m, params);
  finish(problem.model);
}

template <int MaxContacts>
template <int D, int M>
void SigmaSolverT<MaxContacts>::iterate_sized(const SigmaParams& params) {
  const int m = M == Eigen::Dynamic ? num_contacts_ : M;
  if constexpr (M == Eigen::Dynamic) {
    // Runtime sizes: the workspace itself (no copy, no allocation).
    using Map = Eigen::Map<Eigen::ArrayXd>;
    using CMap = Eigen::Map<const Eigen::ArrayXd>;
    Eigen::Map<Eigen::VectorXd> Fc(Fc_.data(), D * m);
    Map S(result_.sigma.data(), m);
    sigma_loop<D, M>(Eigen::Map<const Eigen::MatrixXd>(Pc_.data(), D * m, m),
                     Eigen::Map<const Eigen::VectorXd>(Fc0_.data(), D * m), Fc, S,
                     CMap(mu2_.data(), m), CMap(band2_.data(), m), CMap(sigma_lo_.data(), m),
                     CMap(sigma_hi_.data(), m), params);
  } else {
    // The hand's sizes: fixed-size copies on the stack, for unrolled SIMD code.
    using Arr = Eigen::Array<double, M, 1>;
    Eigen::Matrix<double, D * M, 1> Fc;
    Arr S = result_.sigma.array();
    sigma_loop<D, M>(Eigen::Matrix<double, D * M, M>(Pc_), Eigen::Matrix<double, D * M, 1>(Fc0_),
                     Fc, S, Arr(mu2_.array()), Arr(band2_.array()), Arr(sigma_lo_.array()),
                     Arr(sigma_hi_.array()), params);
    result_.sigma = S.matrix();
    Fc_ = Fc;
  }
}

// Steps 4-5 of the method: evaluate F(sigma), stop when every contact is inside its cone,
// else update every weight from that same F (Jacobi). Branch-free over the contacts: Fc
// holds all f_n, then all t1, all t2 (and all scaled moments), so each test is one array
// operation. In the contact frame, ratio < mu is t^2 < mu^2 f_n^2 with f_n > 0: no sqrt,
// no division, no projection.
template <int MaxContacts>
template <int D, int M, class MatP, class VecF0, class VecF, class ArrS, class ArrC>
void SigmaSolverT<MaxContacts>::sigma_loop(const MatP& Pc, const VecF0& Fc0, VecF& Fc, ArrS& S,
                                           const ArrC& mu2, const ArrC& band2, const ArrC& lo,
                                           const ArrC& hi, const SigmaParams& params) {
  const int m = static_cast<int>(S.size());
  const double alpha = params.alpha;
  const double inv_alpha = 1.0 / alpha;
  using Arr = Eigen::Array<double, M, 1, 0, M == Eigen::Dynamic ? MaxContacts : M, 1>;
  for (int k = 1;; ++k) {
    Fc = Fc0;
    for (int j = 0; j < m; ++j) Fc += S(j) * Pc.col(j);
    const auto fn = Fc.template segment<M>(0, m).array();
    Arr t2 = Fc.template segment<M>(m, m).array().square() +
             Fc.template segment<M>(2 * m, m).array().square();
    if constexpr (D == 4) t2 += Fc.template segment<M>(3 * m, m).array().square();
    const Arr fn2 = fn.square();
    const auto inside = (fn > 0.0) && (t2 < mu2 * fn2);  // false for NaN too
    result_.iterations = k;
    if (inside.all()) {
      if ((S >= hi).any()) {
        int j = 0;
        while (!(S(j) >= hi(j))) ++j;
        fail(SolveStatus::kWeightsAtBound,
             "inside the cones after %d evaluations only with contact %d's weight at its "
             "bound: the forces are far beyond the grasp's need (the exact solver gives the "
             "optimum)",
             k, j + 1);
        return;
      }
      result_.status = SolveStatus::kConverged;
      result_.message[0] = '\0';
      return;
    }
    if (k >= params.max_iterations) {
      fail(SolveStatus::kNotConverged, "not converged within %d evaluations", k);
      return;
    }
    const Arr up = (S * inv_alpha).min(hi);
    const Arr down = (S * alpha).max(lo);
    const Arr next = inside.select((t2 < band2 * fn2).select(down, S), up);
    if ((next == S).all()) {
      // F would not change any more: the same answer as running to the bound, sooner. The
      // method does not know whether the grasp is feasible (it stalls on feasible ones
      // too), so the message does not guess.
      fail(SolveStatus::kNotConverged,
           "weights stalled at their bounds after %d evaluations; whether any forces hold "
           "the grasp, the exact solver or the margin tells",
           k);
      return;
    }
    S = next;
  }
}

template <int MaxContacts>
void SigmaSolverT<MaxContacts>::finish(ContactModel model) {
  const int m = num_contacts_;
  const int d = vars_per_contact(model);
  auto& F = result_.forces;
  detail::resize_workspace(F, d * m);
  detail::resize_workspace(result_.ratios, m);
  for (int i = 0; i < m; ++i) {
    const Contact& c = contacts_[i];
    const Frame& fr = frames_[i];
    const double* f = Fc_.data() + i;  // component k of contact i at k m + i
    F.template segment<3>(d * i) = f[0] * c.n_W + f[m] * fr.t1 + f[2 * m] * fr.t2;
    if (d == 4) F(d * i + 3) = f[3 * m] / fr.torsion_scale;
    result_.ratios(i) = friction_ratio(model, c, F.segment(d * i, d));
  }
  result_.norm = F.norm();
}

template <int MaxContacts>
void SigmaSolverT<MaxContacts>::clear_result() {
  detail::resize_workspace(result_.forces, 0);
  detail::resize_workspace(result_.sigma, 0);
  detail::resize_workspace(result_.ratios, 0);
}

template <int MaxContacts>
const typename SigmaSolverT<MaxContacts>::Result& SigmaSolverT<MaxContacts>::run(
    const GraspProblem& problem, const SigmaParams& params, const double* sigma0) {
  result_.iterations = 0;
  result_.norm = 0;
  result_.message[0] = '\0';
  if (!validate(problem, params, sigma0)) {
    clear_result();
    return result_;
  }
  try {
    if (!size_and_build(problem, params, sigma0)) {
      clear_result();
      return result_;
    }
    iterate(problem, params);
  } catch (...) {
    // An allocation of the general solver's workspace threw (std::bad_alloc): what it
    // holds is valid but of mixed sizes, and the result's weights are no warm start.
    num_contacts_ = 0;
    clear_result();
    fail(SolveStatus::kInvalidInput, "out of memory for %zu contacts", problem.contacts.size());
    throw;
  }
  if (!std::isfinite(result_.norm)) {
    clear_result();
    result_.norm = 0;
    fail(SolveStatus::kInvalidInput,
         "the forces overflow a double: the wrench, mass or gravity is too large");
  }
  return result_;
}

// Sizes the workspace for the problem's contacts, sets the starting weights and builds
// F(sigma); false for a degenerate grasp.
template <int MaxContacts>
bool SigmaSolverT<MaxContacts>::size_and_build(const GraspProblem& problem,
                                               const SigmaParams& params, const double* sigma0) {
  const int m = static_cast<int>(problem.contacts.size());
  num_contacts_ = m;
  // sigma0 may point into result_.sigma (solve_warm): copy it before anything is written.
  detail::resize_workspace(sigma_start_, m);
  for (int i = 0; i < m; ++i) sigma_start_(i) = sigma0 == nullptr ? 0.0 : sigma0[i];
  if constexpr (MaxContacts == Eigen::Dynamic) contacts_.resize(m);
  detail::resize_workspace(sigma_init_, m);
  detail::resize_workspace(result_.sigma, m);
  for (int i = 0; i < m; ++i) {
    Contact c = problem.contacts[i];
    c.n_W.normalize();
    contacts_[i] = c;
    sigma_init_(i) = problem.mass * params.gravity / (c.mu * m);
    result_.sigma(i) = sigma0 == nullptr ? sigma_init_(i)
                                         : std::clamp(sigma_start_(i), kSigmaFloor * sigma_init_(i),
                                                      kSigmaCap * sigma_init_(i));
  }

  if constexpr (MaxContacts == Eigen::Dynamic) frames_.resize(m);
  return build(problem, params);
}

template class SigmaSolverT<kHandMaxContacts>;
template class SigmaSolverT<Eigen::Dynamic>;

}  // namespace handsim::gfo
