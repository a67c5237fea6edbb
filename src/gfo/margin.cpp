#include "handsim/gfo/margin.h"

#include <algorithm>
#include <vector>

namespace handsim::gfo {
namespace {

// The problem's contacts with a common friction coefficient mu.
class ScaledFriction {
 public:
  explicit ScaledFriction(const GraspProblem& p)
      : base_(p), contacts_(p.contacts.begin(), p.contacts.end()) {}
  GraspProblem at(double mu) {
    for (std::size_t i = 0; i < contacts_.size(); ++i) {
      const Contact& c = base_.contacts[i];
      contacts_[i].mu = mu;
      contacts_[i].mu_torsion = c.mu_torsion / c.mu * mu;
    }
    GraspProblem p = base_;
    p.contacts = contacts_;
    return p;
  }

 private:
  const GraspProblem& base_;
  std::vector<Contact> contacts_;
};

}  // namespace

MarginResult exact_friction_margin(const GraspProblem& problem, const MarginParams& params,
                                   ExactSolver& exact) {
  MarginResult r;
  ScaledFriction scaled(problem);
  // Feasibility is all that is asked: a loose gap suffices. An unconverged solve counts as
  // infeasible, so the margin found is never below a certified feasible mu. Each solve
  // starts from the last optimal one (0.9 of it): a quarter fewer iterations on Example 1.
  const ExactParams ep{.gap_tolerance = 1e-6,
                       .feasibility_tolerance = 1e-9,
                       .max_iterations = 60,
                       .warm_start = 0.9};
  auto feasible = [&](double mu) {
    ++r.exact_solves;
    const auto& s = exact.solve(scaled.at(mu), ep);
    r.exact_iterations += s.iterations;
    return s.status == ExactStatus::kOptimal;
  };
  if (feasible(params.mu_low)) {
    r.exact_found = true;
    r.mu_min_exact = params.mu_low;
    return r;
  }
  double lo = params.mu_low, hi = 1.0;
  while (!feasible(hi)) {
    lo = hi;
    hi *= 4.0;
    if (hi > params.mu_high) return r;
  }
  while (hi - lo > params.tolerance) {
    const double mid = 0.5 * (lo + hi);
    (feasible(mid) ? hi : lo) = mid;
  }
  r.exact_found = true;
  r.mu_min_exact = hi;
  return r;
}

MarginResult friction_margin(const GraspProblem& problem, const SigmaParams& sigma_params,
                             const MarginParams& params, ExactSolver& exact, SigmaSolver& sigma) {
  return sigma_friction_margin(problem, sigma_params, params,
                               exact_friction_margin(problem, params, exact), sigma);
}

MarginResult sigma_friction_margin(const GraspProblem& problem, const SigmaParams& sigma_params,
                                   const MarginParams& params, const MarginResult& exact_margin,
                                   SigmaSolver& sigma) {
  MarginResult r = exact_margin;
  if (!r.exact_found) return r;
  ScaledFriction scaled(problem);
  auto converges = [&](double mu) {
    ++r.sigma_solves;
    return sigma.solve(scaled.at(mu), sigma_params).converged();
  };
  // Scan upwards from the exact margin (below it nothing can converge), then bisect the
  // first step from failure to convergence.
  double file_mu = 0;
  for (const Contact& c : problem.contacts) file_mu = std::max(file_mu, c.mu);
  const double lo0 = r.mu_min_exact;
  r.sigma_scan_high = std::max({4.0 * lo0, 2.0 * file_mu, lo0 + 1.0});
  const int n = std::max(params.sigma_scan, 2);
  const double step = (r.sigma_scan_high - lo0) / n;
  int first = -1;
  for (int k = 0; k <= n; ++k) {
    const bool ok = converges(lo0 + k * step);
    if (ok && first < 0) first = k;
    if (!ok && first >= 0) r.sigma_monotone = false;
  }
  if (first < 0) return r;
  double hi = lo0 + first * step;
  double lo = first == 0 ? lo0 : hi - step;
  if (first > 0)
    while (hi - lo > params.tolerance) {
      const double mid = 0.5 * (lo + hi);
      (converges(mid) ? hi : lo) = mid;
    }
  r.sigma_found = true;
  r.mu_min_sigma = hi;
  return r;
}

}  // namespace handsim::gfo
