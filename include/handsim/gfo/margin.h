// Feasibility margin of a grasp in friction: the smallest common friction coefficient with
// which the contacts can still apply the wrench (exactly, from the exact solver), and the
// smallest with which the sigma method still converges. Both found by bisection on mu.
//
// Every contact gets the same mu; an SFCE contact keeps its ratio mut / mu (the effective
// radius of its contact patch), so its torsional coefficient scales with mu.
#pragma once

#include "handsim/gfo/contact.h"
#include "handsim/gfo/exact_solver.h"
#include "handsim/gfo/sigma_solver.h"

namespace handsim::gfo {

struct MarginParams {
  double tolerance = 1e-5;  // width of the final bracket on mu (a tenth of the 1e-4 asked)
  double mu_low = 1e-6;     // below this the margin is reported as mu_low ("frictionless")
  double mu_high = 1e3;     // above this no margin is reported
  int sigma_scan = 200;     // grid points scanned for the sigma method before bisecting
};

struct MarginResult {
  // Exact: feasible for every mu >= mu_min_exact (feasibility is monotone in mu).
  bool exact_found = false;  // false: infeasible even at mu_high
  double mu_min_exact = 0;
  int exact_solves = 0;
  int exact_iterations = 0;  // interior-point iterations of those solves
  // Sigma method (file's alpha and dead band): converges at mu_min_sigma, not just below.
  // Convergence need not be monotone in mu: `sigma_monotone` is false when the scan found
  // a larger mu at which it fails.
  bool sigma_found = false;
  double mu_min_sigma = 0;
  bool sigma_monotone = true;
  double sigma_scan_high = 0;  // the scan covered [mu_min_exact, sigma_scan_high]
  int sigma_solves = 0;
};

// `problem.contacts` gives positions, normals and the mut/mu ratios; their mu is replaced.
// The solver objects are the caller's, so that their workspaces are reused.
MarginResult friction_margin(const GraspProblem& problem, const SigmaParams& sigma_params,
                             const MarginParams& params, ExactSolver& exact, SigmaSolver& sigma);

// The two parts: the exact search alone (e.g. to time it), then the sigma method's search
// above the exact margin found.
MarginResult exact_friction_margin(const GraspProblem& problem, const MarginParams& params,
                                   ExactSolver& exact);
MarginResult sigma_friction_margin(const GraspProblem& problem, const SigmaParams& sigma_params,
                                   const MarginParams& params, const MarginResult& exact_margin,
                                   SigmaSolver& sigma);

}  // namespace handsim::gfo
