// Solves the paper's Example 1 with an installed gfo and checks the result: converged,
// W F = Q, every force in its cone, and the header's version equal to the package's.
#include <cstdio>
#include <cstring>

#include <handsim/gfo/grasp_matrix.h>
#include <handsim/gfo/sigma_solver.h>
#include <handsim/version.h>

int main() {
  using namespace handsim::gfo;
  const double mu = 0.6;
  const Contact contacts[] = {
      {{-0.5, -0.5, -1}, {0, 0, 1}, mu, 1.0},
      {{0, -1, -0.5}, {0, 1, 0}, mu, 1.0},
      {{1, -0.5, 0}, {-1, 0, 0}, mu, 1.0},
      {{-1, 0.5, 0.5}, {1, 0, 0}, mu, 1.0},
  };
  Vector6d Q;
  Q << 0, 0, 9.81, 0, 2, 0;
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
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d f = r.force(i);
    const Eigen::Vector3d n = contacts[i].n_W;
    const double fn = f.dot(n);
    in_cones = in_cones && fn > 0 && (f - fn * n).norm() <= mu * fn * (1 + 1e-9);
  }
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
