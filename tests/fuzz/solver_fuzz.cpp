// libFuzzer target: the solver API on raw numbers (NaN, infinities, huge and tiny values,
// coincident contacts, zero normals all arise from the bytes). Same contract as the file
// target: a status, finite numbers when converged, the iteration bound kept; for both
// the sigma method and the exact solver.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "handsim/gfo/exact_solver.h"
#include "handsim/gfo/sigma_solver.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsim::gfo;
  auto next = [&](double fallback) {
    if (size < sizeof(double)) return fallback;
    double v;
    std::memcpy(&v, data, sizeof v);
    data += sizeof v;
    size -= sizeof v;
    return v;
  };
  if (size < 2) return 0;
  const ContactModel model = data[0] & 1 ? ContactModel::kSoft : ContactModel::kPoint;
  const int m = 1 + data[1] % 6;  // 1..6: below the minimum and above the hand's capacity
  data += 2;
  size -= 2;
  std::vector<Contact> contacts(m);
  for (auto& c : contacts) {
    c.p_OC_W = {next(0.01), next(0), next(0)};
    c.n_W = {next(1), next(0), next(0)};
    c.mu = next(1);
    c.mu_torsion = next(1);
    c.max_normal_force = next(INFINITY);
  }
  Vector6d Q;
  for (int i = 0; i < 6; ++i) Q(i) = next(0);
  SigmaParams params{next(0.9), next(0.7), 2000, next(9.81)};
  GraspProblem p{model, contacts, Q, next(0.1)};
  HandSigmaSolver hand;
  SigmaSolver general;
  auto check = [&](const auto& r) {
    if (r.iterations > params.max_iterations) std::abort();
    if (r.status == SolveStatus::kConverged &&
        (!r.forces.allFinite() || !r.sigma.allFinite() || !r.ratios.allFinite()))
      std::abort();
  };
  check(hand.solve(p, params));
  check(general.solve(p, params));
  // The exact solver: a status; finite forces and gap when optimal; a unit certificate
  // against Q when infeasible.
  HandExactSolver exact_hand;
  ExactSolver exact_general;
  auto check_exact = [&](const auto& r) {
    if (r.iterations > ExactParams{}.max_iterations) std::abort();
    if (r.status == ExactStatus::kOptimal && (!r.forces.allFinite() || !std::isfinite(r.gap)))
      std::abort();
    if (r.status == ExactStatus::kInfeasible &&
        !(std::abs(r.certificate.norm() - 1) < 1e-9 && r.certificate.dot(Q) < 0))
      std::abort();
  };
  check_exact(exact_hand.solve(p));
  check_exact(exact_general.solve(p));
  return 0;
}
