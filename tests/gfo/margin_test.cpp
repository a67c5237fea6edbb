// The friction margin against the figures that CVXOPT confirms for the paper's examples
// (docs/benchmarks.md): Example 1 is feasible down to mu 0.5043 and the sigma method
// converges down to 0.5252; Example 2 squeezes, so any friction will do.
#include "handsim/gfo/margin.h"

#include <gtest/gtest.h>

#include "handsim/gfo/exact_solver.h"
#include "paper_examples.h"

namespace handsim::gfo {
namespace {

TEST(Margin, Example1MatchesTheExactAndSigmaMargins) {
  const auto contacts = testing::example1_contacts();
  const GraspProblem p{ContactModel::kPoint, contacts, testing::example1_wrench(), 1.0};
  ExactSolver exact;
  SigmaSolver sigma;
  const MarginResult r =
      friction_margin(p, SigmaParams{.alpha = 0.9, .dead_band = 0.7}, MarginParams{}, exact, sigma);
  ASSERT_TRUE(r.exact_found);
  ASSERT_TRUE(r.sigma_found);
  EXPECT_NEAR(r.mu_min_exact, 0.5043, 5e-4);
  EXPECT_NEAR(r.mu_min_sigma, 0.5252, 5e-4);
  EXPECT_GE(r.mu_min_sigma, r.mu_min_exact);

  // The margin is a boundary: feasible just above it, infeasible just below.
  auto at = [&](double mu) {
    auto c = contacts;
    for (auto& ci : c) ci.mu = mu;
    ExactSolver s;
    return s.solve({ContactModel::kPoint, c, testing::example1_wrench(), 1.0}).status;
  };
  EXPECT_EQ(at(r.mu_min_exact + 1e-4), ExactStatus::kOptimal);
  EXPECT_EQ(at(r.mu_min_exact - 1e-4), ExactStatus::kInfeasible);
}

TEST(Margin, Example2SqueezesAtAnyFriction) {
  const auto contacts = testing::example2_contacts();
  const GraspProblem p{ContactModel::kSoft, contacts, testing::example2_wrench(), 1.0};
  ExactSolver exact;
  const MarginParams params;
  const MarginResult r = exact_friction_margin(p, params, exact);
  ASSERT_TRUE(r.exact_found);
  EXPECT_EQ(r.mu_min_exact, params.mu_low);
}

}  // namespace
}  // namespace handsim::gfo
