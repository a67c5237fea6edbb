// The library example of README.md, compiled and run so that it stays true.
#include <gtest/gtest.h>

// --- README example begins ---
#include <handsim/gfo/sigma_solver.h>

using namespace handsim::gfo;

double grip_three_fingers() {
  // Three fingertips on a 3 x 3 x 6 cm box, positions relative to its centre of mass.
  const Contact contacts[] = {
      {{0.015, 0.0, 0.0}, {-1, 0, 0}, /*mu=*/1.0},
      {{-0.015, 0.005, 0.0}, {1, 0, 0}, 1.0},
      {{-0.015, -0.005, 0.0}, {1, 0, 0}, 1.0},
  };
  Vector6d Q;                    // what the fingers must apply: hold 0.1 kg against gravity
  Q << 0, 0, 0.981, 0, 0, 0;
  HandSigmaSolver solver;        // keep it across control periods: no allocation per solve
  const GraspProblem problem{ContactModel::kPoint, contacts, Q, /*mass=*/0.1};
  const SigmaParams params{.alpha = 0.95};
  const auto& r = solver.solve(problem, params);          // cold: sigma_i = M g / (mu m)
  if (!r.converged()) return -1;                          // r.message says why
  const auto& next = solver.solve_warm(problem, params);  // next period: warm start
  return next.force(0).x();      // N, world frame, applied by finger 1 to the box
}
// --- README example ends ---

TEST(ReadmeExample, RunsAndSqueezes) {
  const double fx = grip_three_fingers();
  EXPECT_LT(fx, 0);  // finger 1 pushes along its inward normal -x
}
