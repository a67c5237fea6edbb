#include "handsim/gfo/sigma_solver.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "handsim/gfo/exact_solver.h"
#include "handsim/gfo/grasp_matrix.h"
#include "paper_examples.h"
#include "random_grasps.h"

namespace handsim::gfo {
namespace {

using testing::example1_contacts;
using testing::example1_wrench;
using testing::example2_contacts;
using testing::example2_wrench;
using testing::random_grasp;
using testing::RandomGrasp;

GraspProblem problem_of(ContactModel model, const std::vector<Contact>& c, const Vector6d& Q,
                        double mass = 1.0) {
  return GraspProblem{model, c, Q, mass};
}

// Published table of Example 1 (alpha 0.9, b 0.7): forces and ratios to 4 decimals.
template <class Solver>
void expect_published_example1() {
  const auto contacts = example1_contacts();
  const double published[4][4] = {{-0.0189, -0.9005, 1.5392, 0.5852},
                                  {0.7673, 3.4715, 1.2974, 0.4342},
                                  {-12.0835, 3.9651, 5.5229, 0.5627},
                                  {11.3351, -6.5361, 1.4505, 0.5906}};
  Solver solver;
  const auto& r = solver.solve(problem_of(ContactModel::kPoint, contacts, example1_wrench()),
                               {.alpha = 0.9, .dead_band = 0.7});
  ASSERT_EQ(r.status, SolveStatus::kConverged);
  EXPECT_EQ(r.iterations, 32);
  EXPECT_NEAR(r.norm, 19.57, 0.005);  // published to 2 decimals
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(r.force(i)(j), published[i][j], 1e-3) << i << j;
    EXPECT_NEAR(r.ratios(i), published[i][3], 1e-4) << i;
  }
}

TEST(SigmaSolver, Example1ReproducesThePublishedTable) {
  expect_published_example1<HandSigmaSolver>();  // fixed capacity: the hand's path
  expect_published_example1<SigmaSolver>();      // the general path
}

// The reference page: with the literal rule (b = 1) two contacts alternate forever.
TEST(SigmaSolver, Example1WithoutDeadBandHitsTheBoundInsteadOfLooping) {
  const auto contacts = example1_contacts();
  SigmaSolver solver;
  const auto& r = solver.solve(problem_of(ContactModel::kPoint, contacts, example1_wrench()),
                               {.alpha = 0.9, .dead_band = 1.0, .max_iterations = 500});
  EXPECT_EQ(r.status, SolveStatus::kNotConverged);
  EXPECT_EQ(r.iterations, 500);
  EXPECT_TRUE(r.forces.allFinite());
  EXPECT_TRUE(r.sigma.allFinite());
  EXPECT_NE(std::string(r.message.data()).find("500"), std::string::npos);
}

TEST(SigmaSolver, Example2SoftFingersConvergeInsideTheSoftCones) {
  const auto contacts = example2_contacts();
  const Vector6d Q = example2_wrench();
  for (double alpha : {0.5, 0.9, 0.95}) {
    HandSigmaSolver solver;
    const auto& r = solver.solve(problem_of(ContactModel::kSoft, contacts, Q), {.alpha = alpha});
    ASSERT_EQ(r.status, SolveStatus::kConverged) << alpha;
    ASSERT_EQ(r.forces.size(), 16);
    EXPECT_LT(equilibrium_error(ContactModel::kSoft, contacts, r.forces, Q), 1e-12);
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector4d f = r.force(i);
      const double fn = f.head<3>().dot(contacts[i].n_W);
      const double ft2 = (f.head<3>() - fn * contacts[i].n_W).squaredNorm();
      // The elliptic cone as the paper writes it.
      EXPECT_GT(fn, 0);
      EXPECT_LT(std::sqrt(ft2 / (0.5 * 0.5) + f(3) * f(3) / (0.5 * 0.5)), fn) << i;
    }
  }
}

// Warm start from the converged weights: the same forces in one evaluation.
TEST(SigmaSolver, WarmStartFromConvergedSigmaTakesOneEvaluation) {
  const auto contacts = example1_contacts();
  HandSigmaSolver solver;
  const auto p = problem_of(ContactModel::kPoint, contacts, example1_wrench());
  const Eigen::VectorXd cold = solver.solve(p, {}).forces;
  const auto& warm = solver.solve_warm(p, {});
  EXPECT_EQ(warm.iterations, 1);
  EXPECT_EQ(Eigen::VectorXd(warm.forces), cold);  // same sigma, same arithmetic
  std::vector<double> sigma(warm.sigma.data(), warm.sigma.data() + 4);
  SigmaSolver other;
  EXPECT_EQ(other.solve(p, {}, sigma).iterations, 1);
}

// A length unit change (m -> mm) must not change the answer nor the rank decision.
TEST(SigmaSolver, ResultIsIndependentOfTheUnitOfLength) {
  auto contacts = example1_contacts();
  Vector6d Q = example1_wrench();
  SigmaSolver a;
  const Eigen::VectorXd F_m = a.solve(problem_of(ContactModel::kPoint, contacts, Q), {}).forces;
  for (auto& c : contacts) c.p_OC_W *= 1000.0;
  Q.tail<3>() *= 1000.0;
  SigmaSolver b;
  const auto& r = b.solve(problem_of(ContactModel::kPoint, contacts, Q), {});
  ASSERT_EQ(r.status, SolveStatus::kConverged);
  EXPECT_EQ(r.iterations, 32);
  EXPECT_LT((Eigen::VectorXd(r.forces) - F_m).norm(), 1e-9 * F_m.norm());
}

TEST(SigmaSolver, RandomGraspsSatisfyEquilibriumConesBoundsAndWarmStart) {
  std::mt19937_64 rng(20051);
  constexpr int kTrials = 500;
  for (ContactModel model : {ContactModel::kPoint, ContactModel::kSoft}) {
    int converged = 0;
    for (int trial = 0; trial < kTrials; ++trial) {
      const RandomGrasp g = random_grasp(rng, model);
      HandSigmaSolver solver;
      const GraspProblem p{g.model, g.contacts, g.Q, 0.1};
      const SigmaParams params{.alpha = 0.95, .max_iterations = 2000};
      const auto& r = solver.solve(p, params);
      ASSERT_LE(r.iterations, params.max_iterations);
      ASSERT_GE(r.iterations, 1);
      ASSERT_TRUE(r.forces.allFinite());
      ASSERT_TRUE(r.sigma.allFinite());
      ASSERT_TRUE(r.ratios.allFinite());
      ASSERT_TRUE(std::isfinite(r.norm));
      if (r.status != SolveStatus::kConverged) {
        ASSERT_TRUE(r.status == SolveStatus::kNotConverged ||
                    r.status == SolveStatus::kWeightsAtBound)
            << r.message.data();
        continue;
      }
      ++converged;
      EXPECT_LT(equilibrium_error(model, g.contacts, r.forces, g.Q), 1e-9);
      for (int i = 0; i < r.num_contacts(); ++i) {
        EXPECT_TRUE(inside_cone(model, g.contacts[i], r.force(i)));
        EXPECT_DOUBLE_EQ(friction_ratio(model, g.contacts[i], r.force(i)), r.ratios(i));
      }
      const Eigen::VectorXd F = r.forces;
      const auto& w = solver.solve_warm(p, params);
      EXPECT_EQ(w.iterations, 1);
      EXPECT_EQ(Eigen::VectorXd(w.forces), F);
    }
    // The method has no convergence guarantee, and every grasp here is feasible. Seen:
    // ~90% of point grasps converge, only ~45% of soft ones (their torsional coefficient
    // is realistic, mu x 5 mm, and min F^T F loads torsion first). The floors only make
    // sure the properties above were checked on many results.
    std::printf("%s: %d of %d feasible random grasps converged\n", to_string(model), converged,
                kTrials);
    EXPECT_GT(converged, model == ContactModel::kPoint ? kTrials * 3 / 4 : kTrials / 4);
  }
}

// The method's weights are capped (kSigmaCap): on some grasps every force gets inside its
// cone only once a weight reaches the cap, at forces 1e5-1e8 times the optimum. That is
// not a converged grasp: it has a status of its own, and a converged result is never more
// than 100 times the exact optimum. 2,000 random 4-contact point grasps at mu 0.8.
TEST(SigmaSolver, AResultOnlyInsideTheConesAtTheWeightCapIsNotConverged) {
  std::mt19937_64 rng(2026);
  int converged = 0, at_bound = 0;
  double worst = 0;  // sigma's norm over the exact optimum's, converged results
  for (int trial = 0; trial < 2000; ++trial) {
    RandomGrasp g = random_grasp(rng, ContactModel::kPoint, 4, 4);
    for (Contact& c : g.contacts) c.mu = 0.8;
    const GraspProblem p{g.model, g.contacts, g.Q, 0.1};
    HandSigmaSolver sigma;
    const auto& r = sigma.solve(p, {});
    if (r.status == SolveStatus::kWeightsAtBound) {
      ++at_bound;
      EXPECT_NE(std::string(r.message.data()).find("bound"), std::string::npos);
      EXPECT_TRUE(r.forces.allFinite());
      // What policy sigma_exact then applies instead.
      HandExactSolver exact;
      const auto& e = exact.solve(p);
      std::printf("trial %d at the weight bound: sigma %.3g N, exact %s %.3g N\n", trial, r.norm,
                  to_string(e.status), e.norm);
      continue;
    }
    if (r.status != SolveStatus::kConverged) continue;
    ++converged;
    HandExactSolver exact;
    const auto& e = exact.solve(p);
    if (!e.optimal()) continue;
    worst = std::max(worst, r.norm / e.norm);
    EXPECT_LT(r.norm, 100 * e.norm)
        << "trial " << trial << ": " << r.norm << " N against " << e.norm << " N";
  }
  std::printf("of 2000: %d converged (worst %.3g x the optimum), %d at the weight bound\n",
              converged, worst, at_bound);
  EXPECT_GT(converged, 1000);
}

// Every size of the general solver's loops, fixed (up to 8 contacts) and runtime (beyond):
// a converged result balances the wrench inside every cone.
TEST(SigmaSolver, GraspsOfThreeToTwelveContactsBalanceInsideTheCones) {
  std::mt19937_64 rng(11);
  for (const ContactModel model : {ContactModel::kPoint, ContactModel::kSoft}) {
    for (int m = min_contacts(model); m <= 12; ++m) {
      int converged = 0;
      for (int trial = 0; trial < 40; ++trial) {
        const RandomGrasp g = random_grasp(rng, model, m, m);
        SigmaSolver solver;
        const auto& r =
            solver.solve({g.model, g.contacts, g.Q, 0.1}, {.alpha = 0.95, .max_iterations = 2000});
        ASSERT_EQ(r.num_contacts(), m);
        if (r.status != SolveStatus::kConverged) continue;
        ++converged;
        EXPECT_LT(equilibrium_error(model, g.contacts, r.forces, g.Q), 1e-9) << m;
        for (int i = 0; i < m; ++i) EXPECT_TRUE(inside_cone(model, g.contacts[i], r.force(i)));
      }
      EXPECT_GT(converged, 0) << to_string(model) << ", " << m << " contacts";
    }
  }
}

// A grasp that cannot hold: three fingers under the box can only push it up, and the
// wrench asks them to pull it down.
TEST(SigmaSolver, InfeasibleGraspStopsWithFiniteNumbers) {
  std::vector<Contact> c = {
      {{0.01, 0, -0.03}, {0, 0, 1}, 0.5, 1},
      {{-0.01, 0.01, -0.03}, {0, 0, 1}, 0.5, 1},
      {{-0.01, -0.01, -0.03}, {0, 0, 1}, 0.5, 1},
  };
  Vector6d Q = Vector6d::Zero();
  Q(2) = -0.98;
  SigmaSolver solver;
  const auto& r = solver.solve({ContactModel::kPoint, c, Q, 0.1}, {.max_iterations = 100000});
  EXPECT_EQ(r.status, SolveStatus::kNotConverged);
  EXPECT_LT(r.iterations, 100000);  // stalls at the weight cap long before the bound
  EXPECT_NE(std::string(r.message.data()).find("stalled"), std::string::npos);
  // Only the exact solver or the margin can say infeasible; the sigma method stalls on
  // feasible grasps too.
  EXPECT_EQ(std::string(r.message.data()).find("infeasible"), std::string::npos)
      << r.message.data();
  EXPECT_NE(std::string(r.message.data()).find("exact solver"), std::string::npos);
  EXPECT_TRUE(r.forces.allFinite());
  EXPECT_TRUE(r.sigma.allFinite());
  EXPECT_TRUE(r.ratios.allFinite());
}

// Weights of 1e299 give forces whose squares overflow: a status, never NaN.
TEST(SigmaSolver, ForcesBeyondADoubleAreAStatusNotNan) {
  const std::vector<Contact> c = testing::example1_contacts();
  for (const auto& [gravity, wrench_scale] : {std::pair{1e300, 1.0}, std::pair{9.81, 1e300}}) {
    SigmaSolver solver;
    const GraspProblem p{ContactModel::kPoint, c, testing::example1_wrench() * wrench_scale, 1.0};
    const auto& r = solver.solve(p, {.gravity = gravity});
    EXPECT_EQ(r.status, SolveStatus::kInvalidInput) << gravity;
    EXPECT_NE(std::string(r.message.data()).find("overflow"), std::string::npos)
        << r.message.data();
    EXPECT_EQ(r.norm, 0);
    EXPECT_EQ(r.forces.size(), 0);
    // The next solve is a cold start, as after any failed solve.
    EXPECT_TRUE(solver.solve_warm({ContactModel::kPoint, c, testing::example1_wrench(), 1.0}, {})
                    .converged());
  }
}

TEST(SigmaSolver, CollinearContactsAreADegenerateGrasp) {
  std::vector<Contact> c = {
      {{-0.01, 0, 0}, {1, 0, 0}, 1, 1},
      {{0.0, 0, 0}, {0, 1, 0}, 1, 1},
      {{0.01, 0, 0}, {-1, 0, 0}, 1, 1},
  };
  SigmaSolver solver;
  const auto& r = solver.solve({ContactModel::kPoint, c, Vector6d::Zero(), 0.1}, {});
  EXPECT_EQ(r.status, SolveStatus::kDegenerateGrasp);
  EXPECT_EQ(r.forces.size(), 0);
  const GraspAnalysis a = analyze_grasp(ContactModel::kPoint, c);
  EXPECT_EQ(a.rank, 5);
}

TEST(SigmaSolver, NonUnitNormalsAreNormalised) {
  auto contacts = example1_contacts();
  for (auto& c : contacts) c.n_W *= 3.0;
  SigmaSolver solver;
  const auto& r = solver.solve(problem_of(ContactModel::kPoint, contacts, example1_wrench()), {});
  EXPECT_EQ(r.iterations, 32);
  EXPECT_NEAR(r.norm, 19.57, 0.005);
}

struct BadCase {
  const char* name;
  void (*mutate)(GraspProblem&, SigmaParams&, std::vector<Contact>&);
  const char* expected;  // part of the message
};

TEST(SigmaSolver, InvalidInputsNameTheContactAndField) {
  const BadCase cases[] = {
      {"alpha 0", [](GraspProblem&, SigmaParams& s, std::vector<Contact>&) { s.alpha = 0; },
       "alpha"},
      {"alpha 1", [](GraspProblem&, SigmaParams& s, std::vector<Contact>&) { s.alpha = 1; },
       "alpha"},
      {"b 0", [](GraspProblem&, SigmaParams& s, std::vector<Contact>&) { s.dead_band = 0; },
       "dead_band"},
      {"b > 1", [](GraspProblem&, SigmaParams& s, std::vector<Contact>&) { s.dead_band = 1.5; },
       "dead_band"},
      {"iterations",
       [](GraspProblem&, SigmaParams& s, std::vector<Contact>&) { s.max_iterations = 0; },
       "max_iterations"},
      {"mass", [](GraspProblem& p, SigmaParams&, std::vector<Contact>&) { p.mass = -1; }, "mass"},
      {"wrench nan",
       [](GraspProblem& p, SigmaParams&, std::vector<Contact>&) { p.wrench_W(4) = std::nan(""); },
       "wrench"},
      {"zero normal",
       [](GraspProblem&, SigmaParams&, std::vector<Contact>& c) { c[2].n_W.setZero(); },
       "contact 3: normal is zero"},
      {"nan normal",
       [](GraspProblem&, SigmaParams&, std::vector<Contact>& c) { c[1].n_W(0) = std::nan(""); },
       "contact 2: normal"},
      {"inf position",
       [](GraspProblem&, SigmaParams&, std::vector<Contact>& c) {
         c[0].p_OC_W(2) = std::numeric_limits<double>::infinity();
       },
       "contact 1: position"},
      {"mu 0", [](GraspProblem&, SigmaParams&, std::vector<Contact>& c) { c[3].mu = 0; },
       "contact 4: friction"},
      {"mu < 0", [](GraspProblem&, SigmaParams&, std::vector<Contact>& c) { c[3].mu = -0.5; },
       "contact 4: friction"},
      {"too few", [](GraspProblem&, SigmaParams&, std::vector<Contact>& c) { c.resize(2); },
       "needs at least 3"},
  };
  for (const BadCase& bad : cases) {
    std::vector<Contact> contacts = example1_contacts();
    GraspProblem p = problem_of(ContactModel::kPoint, contacts, example1_wrench());
    SigmaParams s;
    bad.mutate(p, s, contacts);
    p.contacts = contacts;
    SigmaSolver solver;
    const auto& r = solver.solve(p, s);
    EXPECT_EQ(r.status, SolveStatus::kInvalidInput) << bad.name;
    EXPECT_NE(std::string(r.message.data()).find(bad.expected), std::string::npos)
        << bad.name << ": " << r.message.data();
    EXPECT_EQ(r.forces.size(), 0) << bad.name;
  }
}

TEST(SigmaSolver, SoftModelChecksTorsionalFrictionAndAllowsTwoContacts) {
  auto contacts = example2_contacts();
  contacts[1].mu_torsion = 0;
  SigmaSolver solver;
  const auto& r = solver.solve(problem_of(ContactModel::kSoft, contacts, example2_wrench()), {});
  EXPECT_EQ(r.status, SolveStatus::kInvalidInput);
  EXPECT_NE(std::string(r.message.data()).find("contact 2: torsional_friction"), std::string::npos);
  // Two opposed soft fingers can balance any wrench: torsion supplies the moment about
  // the line joining them.
  std::vector<Contact> pinch = {{{0.015, 0, 0}, {-1, 0, 0}, 1.0, 0.01},
                                {{-0.015, 0, 0}, {1, 0, 0}, 1.0, 0.01}};
  Vector6d Q = Vector6d::Zero();
  Q(2) = 0.98;
  const auto& r2 = solver.solve(problem_of(ContactModel::kSoft, pinch, Q, 0.1), {});
  EXPECT_EQ(r2.status, SolveStatus::kConverged) << r2.message.data();
}

TEST(SigmaSolver, HandSolverRejectsMoreContactsThanItsCapacity) {
  std::vector<Contact> c(6, Contact{{0.01, 0, 0}, {-1, 0, 0}, 1, 1});
  HandSigmaSolver solver;
  const auto& r = solver.solve({ContactModel::kPoint, c, Vector6d::Zero(), 0.1}, {});
  EXPECT_EQ(r.status, SolveStatus::kInvalidInput);
  EXPECT_NE(std::string(r.message.data()).find("capacity"), std::string::npos);
}

TEST(SigmaSolver, WarmStartValidatesItsWeights) {
  const auto contacts = example1_contacts();
  const auto p = problem_of(ContactModel::kPoint, contacts, example1_wrench());
  SigmaSolver solver;
  const std::vector<double> three = {1, 1, 1};
  EXPECT_EQ(solver.solve(p, {}, three).status, SolveStatus::kInvalidInput);
  const std::vector<double> bad = {1, 1, -1, 1};
  const auto& r = solver.solve(p, {}, bad);
  EXPECT_EQ(r.status, SolveStatus::kInvalidInput);
  EXPECT_NE(std::string(r.message.data()).find("contact 3: warm-start sigma"), std::string::npos);
}

}  // namespace
}  // namespace handsim::gfo

namespace handsim::gfo {
namespace {

// Three contacts whose middle one leaves the line of the others by `offset` (m).
std::vector<Contact> nearly_collinear(double offset) {
  return {{{-0.015, 0, 0}, {1, 0, 0}, 1, 1},
          {{0, 0.015, offset}, {0, -1, 0}, 1, 1},
          {{0.015, 0, 0}, {-1, 0, 0}, 1, 1}};
}

// The solver's rank test (pivots of a Schur complement) and analyze_grasp's (singular
// values) may differ near the threshold only: far from it they must agree.
TEST(SigmaSolver, RankTestAgreesWithTheSingularValues) {
  Vector6d Q = Vector6d::Zero();
  Q(2) = 0.98;
  for (double offset : {1e-2, 1e-3, 1e-4, 1e-9, 1e-11, 0.0}) {
    const auto c = nearly_collinear(offset);
    const GraspAnalysis a = analyze_grasp(ContactModel::kPoint, c);
    const double ratio = a.singular_values(5) / a.singular_values(0);
    SigmaSolver solver;
    const auto& r = solver.solve({ContactModel::kPoint, c, Q, 0.1}, {});
    if (ratio > 10 * kRankTolerance) {
      EXPECT_EQ(a.rank, 6) << offset;
      EXPECT_NE(r.status, SolveStatus::kDegenerateGrasp) << offset;
    } else if (ratio < 0.1 * kRankTolerance) {
      EXPECT_LT(a.rank, 6) << offset;
      EXPECT_EQ(r.status, SolveStatus::kDegenerateGrasp) << offset;
    }
    // Scaling lengths must not move the decision.
    auto mm = c;
    for (auto& k : mm) k.p_OC_W *= 1000;
    SigmaSolver solver_mm;
    Vector6d Q_mm = Q;
    EXPECT_EQ(solver_mm.solve({ContactModel::kPoint, mm, Q_mm, 0.1}, {}).status ==
                  SolveStatus::kDegenerateGrasp,
              r.status == SolveStatus::kDegenerateGrasp)
        << offset;
  }
}

}  // namespace
}  // namespace handsim::gfo
