// The force distribution on hand-made contact sets (gfo only, no YAML): each policy's
// forces apply the wrench inside their cones, sigma_exact's retry window, a caller's
// method that gives nothing, and the losses it reports.
#include <cmath>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "handsim/control/force_distribution.h"

namespace handsim::control {
namespace {

using Eigen::Vector3d;

constexpr double kMass = 0.1, kG = 9.81, kMu = 1.0;

// The paper's box held at mid-height by four fingertips, one per vertical face, the
// wrench its weight; the contacts at the planning mu, as the controller gives them.
struct Box {
  std::vector<FingerState> fingers = std::vector<FingerState>(4);
  GraspMonitor monitor;
  ContactSet set;
  Box() {
    const Vector3d p[4] = {{0.015, 0, 0}, {0, 0.015, 0}, {-0.015, 0, 0}, {0, -0.015, 0}};
    for (int i = 0; i < 4; ++i) {
      fingers[i].mode = FingerMode::kGrasping;
      set.ids[i] = i;
      set.contacts[i] = {p[i], -p[i].normalized(), GraspConfig{}.friction_margin * kMu, 1.0};
    }
    set.m = 4;
    set.Q_rest << 0, 0, kMass * kG, 0, 0, 0;
  }
  ForceDistribution distribution(const GraspConfig& g, ForceMethod* method = nullptr) {
    return ForceDistribution(g, kMass, kMu, kG, method, fingers, monitor);
  }
  void cold(const ForceDistribution& d) {
    for (int i = 0; i < set.m; ++i) set.sigma0[i] = d.cold_weight(set, i);
  }
  // By `policy`, with one evaluation for the sigma method: it cannot converge.
  ForceDistribution starved(SolverPolicy policy) {
    GraspConfig g;
    g.solver = policy;
    g.max_iterations = 1;
    ForceDistribution d = distribution(g);
    cold(d);
    return d;
  }
};

// sum_i F_i and sum_i p_i x F_i against the wrench.
double residual(const ContactSet& set, const ForceDistribution& d) {
  gfo::Vector6d w = gfo::Vector6d::Zero();
  for (int i = 0; i < set.m; ++i) {
    w.head<3>() += d.solved_force(i);
    w.tail<3>() += set.contacts[i].p_OC_W.cross(d.solved_force(i));
  }
  return (w - set.Q_rest).norm();
}

// The largest tangential force over mu times the normal force, at mu = mu_plan.
double worst_ratio(const ContactSet& set, const ForceDistribution& d, double mu_plan) {
  double worst = 0;
  for (int i = 0; i < set.m; ++i) {
    const Vector3d& F = d.solved_force(i);
    const double fn = F.dot(set.contacts[i].n_W);
    worst = std::max(worst, (F - fn * set.contacts[i].n_W).norm() / (mu_plan * fn));
  }
  return worst;
}

TEST(ForceDistribution, EachPolicysForcesApplyTheWrenchInsideThePlanningCones) {
  for (SolverPolicy policy :
       {SolverPolicy::kSigma, SolverPolicy::kExact, SolverPolicy::kSigmaExact}) {
    SCOPED_TRACE(to_string(policy));
    Box box;
    GraspConfig g;
    g.solver = policy;
    ForceDistribution d = box.distribution(g);
    box.cold(d);
    ControlOutput out;
    ASSERT_TRUE(d.distribute(box.set, 0, out));
    EXPECT_TRUE(d.had_solution());
    EXPECT_LT(residual(box.set, d), 1e-9);
    EXPECT_LE(worst_ratio(box.set, d, g.friction_margin * kMu), 1 + 1e-9);
    EXPECT_EQ(out.forces_from,
              policy == SolverPolicy::kExact ? ForcesFrom::kExact : ForcesFrom::kSigma);
    if (policy == SolverPolicy::kExact) {
      EXPECT_GT(out.exact_iterations, 0);
      for (int i = 0; i < 4; ++i)
        EXPECT_GE(d.solved_force(i).dot(box.set.contacts[i].n_W), g.min_normal_force - 1e-9);
    } else {
      EXPECT_GT(out.iterations, 0);
      for (const FingerState& f : box.fingers) EXPECT_GT(f.sigma, 0);  // the warm starts
    }
    EXPECT_FALSE(box.monitor.lost());
  }
}

// Where the sigma method runs out of evaluations, the exact solver serves that period and
// the next kSigmaRetryPeriods of the same contact set; then the sigma method is tried again.
TEST(ForceDistribution, SigmaExactGivesTheExactSolverARetryWindow) {
  Box box;
  ForceDistribution d = box.starved(SolverPolicy::kSigmaExact);
  ControlOutput out;
  ASSERT_TRUE(d.distribute(box.set, 0, out));
  EXPECT_EQ(out.forces_from, ForcesFrom::kExact);
  EXPECT_GT(out.iterations, 0);  // the sigma method ran, and failed
  for (int k = 0; k < kSigmaRetryPeriods; ++k) {
    ASSERT_TRUE(d.distribute(box.set, 0.01 * (k + 1), out));
    EXPECT_EQ(out.forces_from, ForcesFrom::kExact) << k;
    EXPECT_EQ(out.iterations, 0) << k;  // not tried
  }
  ASSERT_TRUE(d.distribute(box.set, 1, out));
  EXPECT_GT(out.iterations, 0);  // tried again
}

// The sigma policy alone: what the sigma method cannot solve with the margin it tries at
// the full mu in the same period; what it cannot solve at all is not applied.
TEST(ForceDistribution, SigmaAloneHoldsTheLastForcesWhenItDoesNotConverge) {
  Box box;
  ForceDistribution d = box.starved(SolverPolicy::kSigma);
  ControlOutput out;
  EXPECT_FALSE(d.distribute(box.set, 0, out));
  EXPECT_EQ(out.forces_from, ForcesFrom::kNone);
  EXPECT_EQ(out.iterations, 2);  // the margin, then the full mu
  EXPECT_FALSE(d.had_solution());
}

struct Nothing : ForceMethod {
  bool nan = false;
  bool forces(const ForceQuery&, std::span<Vector3d> out) override {
    for (Vector3d& F : out) F.setConstant(nan ? std::nan("") : 1.0);
    return !nan;
  }
};

TEST(ForceDistribution, AMethodThatGivesNoFiniteForceIsNotApplied) {
  Box box;
  Nothing method;
  method.nan = true;
  ForceDistribution d = box.distribution(GraspConfig{}, &method);
  box.cold(d);
  ControlOutput out;
  EXPECT_FALSE(d.distribute(box.set, 0, out));
  EXPECT_EQ(out.solve_status, SolveWord{UserStatus::kNotGiven});
  EXPECT_EQ(out.forces_from, ForcesFrom::kNone);
  method.nan = false;
  EXPECT_TRUE(d.distribute(box.set, 0.01, out));
  EXPECT_EQ(out.solve_status, SolveWord{UserStatus::kGiven});
  EXPECT_EQ(out.forces_from, ForcesFrom::kUser);
  EXPECT_EQ(d.solved_force(2), Vector3d(1, 1, 1));
}

TEST(ForceDistribution, TwoContactsAreNoSolveAndCollinearOnesLoseTheGrasp) {
  Box two;
  two.set.m = 2;
  GraspConfig g;
  ForceDistribution d2 = two.distribution(g);
  ControlOutput out;
  EXPECT_FALSE(d2.distribute(two.set, 0, out));
  EXPECT_EQ(out.iterations + out.exact_iterations, 0);

  Box line;  // three contacts on one line through the centre
  line.set.m = 3;
  line.set.contacts[1] = {Vector3d(0, 0, 0.01), Vector3d(0, 0, -1), kMu, 1.0};
  line.set.contacts[2] = {Vector3d(0, 0, -0.01), Vector3d(0, 0, 1), kMu, 1.0};
  line.set.contacts[0] = {Vector3d(0, 0, 0.02), Vector3d(0, 0, -1), kMu, 1.0};
  for (SolverPolicy policy : {SolverPolicy::kSigma, SolverPolicy::kExact}) {
    Box b = line;
    g.solver = policy;
    ForceDistribution d = b.distribution(g);
    b.cold(d);
    EXPECT_FALSE(d.distribute(b.set, 0, out)) << to_string(policy);
    EXPECT_EQ(b.monitor.reason(), LossReason::kDegenerate) << to_string(policy);
  }
}

}  // namespace
}  // namespace handsim::control
