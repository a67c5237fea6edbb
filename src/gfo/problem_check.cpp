#include "problem_check.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "handsim/gfo/grasp_matrix.h"

namespace handsim::gfo::detail {
namespace {

bool fail(char* message, std::size_t size, const char* format, ...) {
  std::va_list args;
  va_start(args, format);
  std::vsnprintf(message, size, format, args);
  va_end(args);
  return false;
}

}  // namespace

bool check_problem(const GraspProblem& problem, int capacity, char* msg, std::size_t size) {
  const int m = static_cast<int>(problem.contacts.size());
  if (!problem.wrench_W.allFinite()) return fail(msg, size, "wrench has a non-finite component");
  if (m < min_contacts(problem.model))
    return fail(msg, size, "%d contact(s): the %s model needs at least %d", m,
                to_string(problem.model), min_contacts(problem.model));
  if (capacity >= 0 && m > capacity)
    return fail(msg, size, "%d contacts exceed this solver's capacity of %d", m, capacity);
  for (int i = 0; i < m; ++i) {
    const Contact& c = problem.contacts[i];
    const int k = i + 1;
    if (!c.p_OC_W.allFinite()) return fail(msg, size, "contact %d: position is not finite", k);
    if (!c.n_W.allFinite()) return fail(msg, size, "contact %d: normal is not finite", k);
    // Below this a normal carries no direction that survives normalisation.
    constexpr double kMinNormalNorm = 1e-9;
    if (!(c.n_W.norm() > kMinNormalNorm)) return fail(msg, size, "contact %d: normal is zero", k);
    if (!(c.mu > 0 && std::isfinite(c.mu)))
      return fail(msg, size, "contact %d: friction must be positive and finite, got %g", k, c.mu);
    if (problem.model == ContactModel::kSoft && !(c.mu_torsion > 0 && std::isfinite(c.mu_torsion)))
      return fail(msg, size, "contact %d: torsional_friction must be positive and finite, got %g",
                  k, c.mu_torsion);
    if (!(c.max_normal_force > 0))  // +inf (no bound) passes, NaN does not
      return fail(msg, size, "contact %d: max_normal_force must be positive, got %g", k,
                  c.max_normal_force);
  }
  return true;
}

GramSchur gram_schur(ContactModel model, const Contact* contacts, int m, double inv_l) {
  const bool soft = model == ContactModel::kSoft;
  // A_mm = sum_i [s_i]x [s_i]x^T (+ n_i n_i^T / L^2 for SFCE) = sum_i |s_i|^2 I - s_i s_i^T.
  Eigen::Vector3d sum_s = Eigen::Vector3d::Zero();
  Eigen::Matrix3d A_mm = Eigen::Matrix3d::Zero();
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector3d s = contacts[i].p_OC_W * inv_l;
    sum_s += s;
    A_mm.diagonal().array() += s.squaredNorm();
    A_mm.noalias() -= s * s.transpose();
    if (soft) A_mm.noalias() += (inv_l * inv_l) * contacts[i].n_W * contacts[i].n_W.transpose();
  }
  GramSchur g;
  g.S << 0, -sum_s.z(), sum_s.y(), sum_s.z(), 0, -sum_s.x(), -sum_s.y(), sum_s.x(), 0;
  g.C = A_mm + (g.S * g.S) / m;
  g.chol.factor(g.C);
  // The smallest pivot of C estimates lambda_min(W W^T); trace(W W^T) = 3 m + tr(A_mm)
  // bounds lambda_max. Their ratio against kRankTolerance^2 is the (sigma_min/sigma_max)^2
  // test of analyze_grasp(), up to a small factor.
  const double trace_A = 3.0 * m + A_mm.trace();
  g.full_rank = g.chol.last_pivot() > kRankTolerance * kRankTolerance * trace_A;
  return g;
}

}  // namespace handsim::gfo::detail
