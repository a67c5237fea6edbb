// Solves the paper's Example 1 with an installed gfo and checks the result: converged,
// W F = Q, every force in its cone, and the header's version equal to the package's.
#include <cstdio>
#include <cstring>
#include <vector>

#include <handsim/gfo/grasp_matrix.h>
#include <handsim/gfo/sigma_solver.h>
#include <handsim/version.h>

#include "../gfo/paper_examples.h"  // the paper's data; it uses the public API only

int main() {
  using namespace handsim::gfo;
  const std::vector<Contact> contacts = testing::example1_contacts();
  const Vector6d Q = testing::example1_wrench();
  HandSigmaSolver solver;
  const GraspProblem problem{ContactModel::kPoint, contacts, Q, /*mass=*/1.0};
  const auto& r = solver.solve(problem, SigmaParams{});
  if (!r.converged()) {
    std::fprintf(stderr, "consumer: not converged: %s\n", r.message.data());
    return 1;
  }
  const Eigen::MatrixXd W = grasp_matrix(ContactModel::kPoint, contacts);
  const double residual = (W * r.forces - Q).norm();
  bool in_cones = true;
  for (int i = 0; i < static_cast<int>(contacts.size()); ++i)
    in_cones = in_cones && inside_cone(ContactModel::kPoint, contacts[i], r.force(i));
  if (residual > 1e-9 || !in_cones) {
    std::fprintf(stderr, "consumer: |W F - Q| = %g, in cones: %d\n", residual, in_cones);
    return 1;
  }
  if (std::strcmp(HANDSIM_VERSION, PACKAGE_VERSION) != 0) {
    std::fprintf(stderr, "consumer: header version %s, package %s\n", HANDSIM_VERSION,
                 PACKAGE_VERSION);
    return 1;
  }
  std::printf("consumer: handsim %s, Example 1 in %d iterations, |W F - Q| = %.1e\n",
              HANDSIM_VERSION, r.iterations, residual);
  return 0;
}
