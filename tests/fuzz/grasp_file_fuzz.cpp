// libFuzzer target: any bytes as a grasp file, then both solvers on what loads. Must end
// in a LoadError or a result with a status: never a crash or a hang, never a converged
// (optimal) result with a non-finite number in it, never an infeasible one without a
// unit certificate.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "handsim/gfo/exact_solver.h"
#include "handsim/gfo/grasp_matrix.h"
#include "handsim/gfo/sigma_solver.h"
#include "handsim/scenario/grasp_file.h"
#include "handsim/scenario/load_error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsim;
  scenario::GraspFile g;
  try {
    g = scenario::parse_grasp_file(std::string(reinterpret_cast<const char*>(data), size),
                                   "fuzz.yaml");
  } catch (const scenario::LoadError&) {
    return 0;
  }
  g.solver.max_iterations = std::min(g.solver.max_iterations, 5000);  // bound the work per input
  gfo::SigmaSolver solver;
  const auto& r = solver.solve(g.problem(), g.solver);
  if (r.status == gfo::SolveStatus::kConverged) {
    if (!r.forces.allFinite() || !r.sigma.allFinite() || !r.ratios.allFinite() ||
        !std::isfinite(r.norm))
      std::abort();
    for (int i = 0; i < r.num_contacts(); ++i)
      if (!(r.ratios(i) < g.contacts[i].mu)) std::abort();  // converged means inside every cone
  }
  if (r.iterations > g.solver.max_iterations) std::abort();

  gfo::ExactSolver exact;
  const auto& e = exact.solve(g.problem());
  if (e.status == gfo::ExactStatus::kOptimal) {
    if (!e.forces.allFinite() || !std::isfinite(e.norm) || !std::isfinite(e.gap)) std::abort();
    if (e.gap > 1e-10) std::abort();
  }
  if (e.status == gfo::ExactStatus::kInfeasible &&
      !(std::abs(e.certificate.norm() - 1) < 1e-9 && e.certificate.dot(g.wrench) < 0))
    std::abort();
  if (e.iterations > gfo::ExactParams{}.max_iterations) std::abort();
  return 0;
}
