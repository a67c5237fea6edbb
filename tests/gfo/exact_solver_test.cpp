#include "handsim/gfo/exact_solver.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "handsim/gfo/detail/soc.h"
#include "handsim/gfo/grasp_matrix.h"
#include "handsim/gfo/sigma_solver.h"
#include "paper_examples.h"
#include "random_grasps.h"

namespace handsim::gfo {
namespace {

using testing::random_grasp;
using testing::RandomGrasp;

GraspProblem problem_of(ContactModel model, const std::vector<Contact>& c, const Vector6d& Q) {
  return {model, c, Q, 1.0};
}

// Every contact's force is in its cone (to `tol` of f_n) and within its bound.
void expect_admissible(ContactModel model, const std::vector<Contact>& contacts,
                       const Eigen::VectorXd& F, double tol) {
  const int d = vars_per_contact(model);
  for (int i = 0; i < static_cast<int>(contacts.size()); ++i) {
    const Contact& c = contacts[i];
    const Eigen::Vector3d n = c.n_W.normalized();
    const double fn = F.segment<3>(d * i).dot(n);
    double t2 = (F.segment<3>(d * i) - fn * n).squaredNorm();
    if (d == 4) t2 += std::pow(F(d * i + 3) * c.mu / c.mu_torsion, 2);
    EXPECT_LE(std::sqrt(t2), c.mu * fn + tol * std::max(1.0, std::abs(fn))) << "contact " << i;
    EXPECT_LE(fn, c.max_normal_force * (1 + tol)) << "contact " << i;
  }
}

// The certificate proves infeasibility: y . Q < -bound, and y . (W F) >= -bound for every
// admissible F. Without bounds the second part is that g_i = W_i^T y lies in the dual cone
// of every contact: for PCWF ||g_t|| <= g_n / mu; for SFCE sqrt(mu^2 ||g_t||^2 + mut^2 g_m^2)
// <= g_n.
void expect_certificate(ContactModel model, const std::vector<Contact>& contacts, const Vector6d& Q,
                        const Vector6d& y, double bound) {
  EXPECT_NEAR(y.norm(), 1.0, 1e-12);
  EXPECT_LT(y.dot(Q), -bound);
  const Eigen::MatrixXd W = grasp_matrix(model, contacts);
  const Eigen::VectorXd g = W.transpose() * y;
  const int d = vars_per_contact(model);
  if (bound == 0) {
    for (int i = 0; i < static_cast<int>(contacts.size()); ++i) {
      const Contact& c = contacts[i];
      const Eigen::Vector3d n = c.n_W.normalized();
      const double gn = g.segment<3>(d * i).dot(n);
      double dual = c.mu * (g.segment<3>(d * i) - gn * n).norm();
      if (d == 4) dual = std::hypot(dual, c.mu_torsion * g(d * i + 3));
      EXPECT_LE(dual, gn + 1e-8) << "contact " << i;
    }
  }
  // And directly: random admissible forces never beat the bound.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd F(W.cols());
    for (int i = 0; i < static_cast<int>(contacts.size()); ++i) {
      const Contact& c = contacts[i];
      const Eigen::Vector3d n = c.n_W.normalized();
      const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
      const double fn = std::min(c.max_normal_force, 10.0) * u(rng);
      const double a = 2 * M_PI * u(rng), k = u(rng);
      F.segment<3>(d * i) = fn * n + k * c.mu * fn * (std::cos(a) * t1 + std::sin(a) * t2) *
                                         (d == 4 ? std::sqrt(0.5) : 1.0);
      if (d == 4) F(d * i + 3) = std::sqrt(0.5) * k * c.mu_torsion * fn;
    }
    EXPECT_GE(y.dot(W * F), -bound - 1e-9);
  }
}

TEST(ExactSolver, PaperExamplesReachTheOptimumOfTheOracle) {
  // Optima from CVXOPT (tools/grasp_oracle.py at 1e-8): 14.6539 and 13.4991, printed to
  // four decimals, hence the tolerance.
  HandExactSolver solver;
  const auto c1 = testing::example1_contacts();
  const auto& r1 = solver.solve(problem_of(ContactModel::kPoint, c1, testing::example1_wrench()));
  ASSERT_EQ(r1.status, ExactStatus::kOptimal) << r1.message.data();
  EXPECT_NEAR(r1.norm, 14.6539, 5e-5);
  EXPECT_LE(r1.gap, 1e-9);
  EXPECT_LT(equilibrium_error(ContactModel::kPoint, c1, r1.forces, testing::example1_wrench()),
            1e-9);
  expect_admissible(ContactModel::kPoint, c1, r1.forces, 1e-7);

  const auto c2 = testing::example2_contacts();
  const auto& r2 = solver.solve(problem_of(ContactModel::kSoft, c2, testing::example2_wrench()));
  ASSERT_EQ(r2.status, ExactStatus::kOptimal) << r2.message.data();
  EXPECT_NEAR(r2.norm, 13.4991, 5e-5);
  expect_admissible(ContactModel::kSoft, c2, r2.forces, 1e-7);
}

// Optimality without an oracle: no admissible step along the null space of W lowers F^T F.
TEST(ExactSolver, NoAdmissibleNullSpaceStepLowersTheNorm) {
  const auto c = testing::example1_contacts();
  const Vector6d Q = testing::example1_wrench();
  ExactSolver solver;
  const auto& r = solver.solve(problem_of(ContactModel::kPoint, c, Q));
  ASSERT_TRUE(r.optimal());
  const Eigen::VectorXd F = r.forces;
  const Eigen::MatrixXd W = grasp_matrix(ContactModel::kPoint, c);
  const Eigen::MatrixXd N = W.fullPivLu().kernel();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  int admissible = 0;
  for (int k = 0; k < 20000; ++k) {
    Eigen::VectorXd dir(N.cols());
    for (int j = 0; j < dir.size(); ++j) dir(j) = g(rng);
    const Eigen::VectorXd G = F + 1e-3 * N * dir;
    bool inside = true;
    for (int i = 0; i < 4; ++i)
      inside &= friction_ratio(ContactModel::kPoint, c[i], G.segment<3>(3 * i)) <= c[i].mu;
    if (!inside) continue;
    ++admissible;
    EXPECT_GE(G.norm(), F.norm() - 1e-9);
  }
  EXPECT_GT(admissible, 10);  // the check did test something
}

TEST(ExactSolver, ExactNeverWorseThanSigmaOnRandomGrasps) {
  std::mt19937_64 rng(11);
  for (ContactModel model : {ContactModel::kPoint, ContactModel::kSoft}) {
    int optimal = 0, compared = 0;
    for (int k = 0; k < 300; ++k) {
      const RandomGrasp g = random_grasp(rng, model);
      ExactSolver exact;
      SigmaSolver sigma;
      const auto p = problem_of(model, g.contacts, g.Q);
      const auto& e = exact.solve(p);
      ASSERT_EQ(e.status, ExactStatus::kOptimal) << k << ": " << e.message.data();
      ++optimal;
      EXPECT_LE(e.gap, 1e-9);
      EXPECT_LT(equilibrium_error(model, g.contacts, e.forces, g.Q), 1e-8) << k;
      expect_admissible(model, g.contacts, e.forces, 1e-6);
      const auto& s = sigma.solve(p, {.alpha = 0.9});
      if (s.converged()) {
        ++compared;
        EXPECT_GE(s.norm, e.norm * (1 - 1e-9)) << k;
      }
    }
    EXPECT_EQ(optimal, 300);
    EXPECT_GT(compared, 50);
  }
}

TEST(ExactSolver, TooLittleFrictionIsInfeasibleWithACertificate) {
  auto c = testing::example1_contacts();
  for (auto& contact : c) contact.mu = 0.2;
  const Vector6d Q = testing::example1_wrench();
  HandExactSolver solver;
  const auto& r = solver.solve(problem_of(ContactModel::kPoint, c, Q));
  ASSERT_EQ(r.status, ExactStatus::kInfeasible) << r.message.data();
  EXPECT_TRUE(r.forces.allFinite());
  EXPECT_EQ(r.certificate_bound, 0.0);
  expect_certificate(ContactModel::kPoint, c, Q, r.certificate, 0.0);
}

TEST(ExactSolver, SoftPinchCappedBelowTheLoadIsInfeasibleWithACertificate) {
  // Two soft fingers pinching a plate can carry at most mu (f_n1 + f_n2) = 1 N along z
  // with their normal forces capped at 1 N: 2 N is out of reach.
  std::vector<Contact> c = {{{-1, 0, 0}, {1, 0, 0}, 0.5, 0.01, 1.0},
                            {{1, 0, 0}, {-1, 0, 0}, 0.5, 0.01, 1.0}};
  const Vector6d Q = (Vector6d() << 0, 0, 2, 0, 0, 0).finished();
  ExactSolver solver;
  const auto& r = solver.solve(problem_of(ContactModel::kSoft, c, Q));
  ASSERT_EQ(r.status, ExactStatus::kInfeasible) << r.message.data();
  expect_certificate(ContactModel::kSoft, c, Q, r.certificate, r.certificate_bound);
  // 0.9 N is within reach.
  const Vector6d Q2 = (Vector6d() << 0, 0, 0.9, 0, 0, 0).finished();
  const auto& r2 = solver.solve(problem_of(ContactModel::kSoft, c, Q2));
  ASSERT_EQ(r2.status, ExactStatus::kOptimal) << r2.message.data();
  expect_admissible(ContactModel::kSoft, c, r2.forces, 1e-7);
}

TEST(ExactSolver, NormalForceBoundsAreHonouredOrProvedImpossible) {
  auto c = testing::example1_contacts();
  const Vector6d Q = testing::example1_wrench();
  ExactSolver solver;
  const Eigen::VectorXd free = solver.solve(problem_of(ContactModel::kPoint, c, Q)).forces;
  // Cap the most loaded contact below its free optimum: it must give way, others take more.
  // CVXOPT with the same bound (a linear inequality) finds 15.0516 at 0.95 of it.
  int most = 0;
  double fmax = 0;
  for (int i = 0; i < 4; ++i) {
    const double fn = free.segment<3>(3 * i).dot(c[i].n_W);
    if (fn > fmax) fmax = fn, most = i;
  }
  c[most].max_normal_force = 0.95 * fmax;
  const auto& r = solver.solve(problem_of(ContactModel::kPoint, c, Q));
  ASSERT_EQ(r.status, ExactStatus::kOptimal) << r.message.data();
  EXPECT_NEAR(r.force(most).head<3>().dot(c[most].n_W), 0.95 * fmax, 1e-6 * fmax);
  EXPECT_NEAR(r.norm, 15.0516, 5e-4);
  expect_admissible(ContactModel::kPoint, c, r.forces, 1e-7);

  // Every contact capped far below the weight: infeasible, and the bound enters the proof.
  for (auto& contact : c) contact.max_normal_force = 0.5;
  const auto& r2 = solver.solve(problem_of(ContactModel::kPoint, c, Q));
  ASSERT_EQ(r2.status, ExactStatus::kInfeasible) << r2.message.data();
  EXPECT_GT(r2.certificate_bound, 0.0);
  expect_certificate(ContactModel::kPoint, c, Q, r2.certificate, r2.certificate_bound);
}

// Bounds on three of five contacts, and an unbounded squeezing pair (opposite normals
// along x) beside them: infeasible, as CVXOPT's conelp also finds with 10% more friction
// or bounds of 0.9 N. Near the certificate the bounded contacts drop out of the 6 x 6
// Schur complement, which loses rank: the factorisation must be regularised there, or the
// solve ends not_converged.
TEST(ExactSolver, UnboundedSqueezeBesideBoundedContactsIsCertifiedInfeasible) {
  const double inf = std::numeric_limits<double>::infinity();
  const struct {
    Eigen::Vector3d p, n;
    double mu, fmax;
  } data[] = {
      {{0.015, 0.0127646911505092, -0.028895050635314133}, {-1, 0, 0}, 0.76578361694392982, 0.8},
      {{-0.015, 0.010159715706435308, 0.0026612862127143155}, {1, 0, 0}, 0.87637846622742666, inf},
      {{0.0045919548951101402, 0.015, 0.0075659692345586248}, {0, -1, 0}, 1.0286642458639046, 0.8},
      {{-0.011078810339836959, -0.015, -0.010749100008565007}, {0, 1, 0}, 0.65669514724247624, 0.8},
      {{0.015, -0.0073505342519709421, 0.021841702787541002}, {-1, 0, 0}, 1.1723592846535213, inf},
  };
  std::vector<Contact> c;
  for (const auto& d : data) c.push_back({d.p, d.n, d.mu, 0.005, d.fmax});
  Vector6d Q;
  Q << -3.1680220105413763, -3.0136275883309773, 0.46650758919839086, 0.0081645118004312778,
      0.0068571725131490666, -0.046655532197081719;
  ExactSolver solver;
  const auto& r = solver.solve(problem_of(ContactModel::kPoint, c, Q));
  ASSERT_EQ(r.status, ExactStatus::kInfeasible) << r.message.data();
  EXPECT_GT(r.certificate_bound, 0.0);
  expect_certificate(ContactModel::kPoint, c, Q, r.certificate, r.certificate_bound);
}

TEST(ExactSolver, ZeroWrenchDegenerateAndInvalidInputs) {
  auto c = testing::example1_contacts();
  ExactSolver solver;
  const auto& zero = solver.solve(problem_of(ContactModel::kPoint, c, Vector6d::Zero()));
  EXPECT_EQ(zero.status, ExactStatus::kOptimal);
  EXPECT_EQ(zero.norm, 0.0);

  std::vector<Contact> line = {
      {{0, 0, -1}, {0, 0, 1}, 1, 1}, {{0, 0, 0}, {0, 0, 1}, 1, 1}, {{0, 0, 1}, {0, 0, -1}, 1, 1}};
  EXPECT_EQ(solver.solve(problem_of(ContactModel::kPoint, line, testing::example1_wrench())).status,
            ExactStatus::kDegenerateGrasp);

  c[2].mu = std::nan("");
  const auto& bad = solver.solve(problem_of(ContactModel::kPoint, c, testing::example1_wrench()));
  EXPECT_EQ(bad.status, ExactStatus::kInvalidInput);
  EXPECT_STREQ(bad.message.data(), "contact 3: friction must be positive and finite, got nan");
  c[2].mu = 0.6;
  c[1].max_normal_force = 0;
  EXPECT_EQ(solver.solve(problem_of(ContactModel::kPoint, c, testing::example1_wrench())).status,
            ExactStatus::kInvalidInput);
  c[1].max_normal_force = INFINITY;
  EXPECT_EQ(solver
                .solve(problem_of(ContactModel::kPoint, c, testing::example1_wrench()),
                       {.gap_tolerance = 0})
                .status,
            ExactStatus::kInvalidInput);
  EXPECT_EQ(solver
                .solve(problem_of(ContactModel::kPoint, c, testing::example1_wrench()),
                       {.warm_start = 1.0})
                .status,
            ExactStatus::kInvalidInput);
  const auto& capped = solver.solve(problem_of(ContactModel::kPoint, c, testing::example1_wrench()),
                                    {.max_iterations = 2});
  EXPECT_EQ(capped.status, ExactStatus::kNotConverged);
  EXPECT_TRUE(capped.forces.allFinite());
}

// A warm start changes where the iterations begin, not where they end: over sequences of
// slowly changing wrenches on random grasps, the same status and optimum as a cold start,
// in fewer iterations in all; and a problem made infeasible after an optimal one is still
// proved so. The wrench drifts by the wrench of pure normal pushes, W N: Q + c W N =
// W (F + c N) stays strictly feasible (scaling only its force part can cross the
// feasibility boundary, where the two starts may legitimately end differently).
TEST(ExactSolver, WarmStartReachesTheSameOptimumInFewerIterations) {
  std::mt19937_64 rng(7);
  int cold_iterations = 0, warm_iterations = 0;
  for (const ContactModel model : {ContactModel::kPoint, ContactModel::kSoft}) {
    for (int g = 0; g < 20; ++g) {
      const RandomGrasp grasp = random_grasp(rng, model);
      HandExactSolver cold, warm;
      const int d = vars_per_contact(model);
      Eigen::VectorXd N = Eigen::VectorXd::Zero(d * static_cast<int>(grasp.contacts.size()));
      for (std::size_t i = 0; i < grasp.contacts.size(); ++i)
        N.segment<3>(d * i) = grasp.contacts[i].n_W;
      const Vector6d push = grasp_matrix(model, grasp.contacts) * N;
      for (int k = 0; k < 10; ++k) {
        const Vector6d Q = grasp.Q + 0.02 * k * push;  // the wrench drifts as a controller's would
        const auto& a = cold.solve(problem_of(model, grasp.contacts, Q));
        const auto& b = warm.solve(problem_of(model, grasp.contacts, Q), {.warm_start = 0.9});
        ASSERT_EQ(a.status, b.status) << "grasp " << g << " step " << k;
        if (a.optimal()) {
          EXPECT_NEAR(b.norm, a.norm, 1e-8 * a.norm) << "grasp " << g << " step " << k;
        }
        cold_iterations += a.iterations;
        warm_iterations += b.iterations;
      }
    }
  }
  EXPECT_LT(warm_iterations, 0.8 * cold_iterations) << warm_iterations << " vs " << cold_iterations;

  auto c = testing::example1_contacts();
  const Vector6d Q = testing::example1_wrench();
  HandExactSolver solver;
  ASSERT_TRUE(solver.solve(problem_of(ContactModel::kPoint, c, Q), {.warm_start = 0.9}).optimal());
  for (auto& contact : c) contact.mu = 0.2;
  const auto& r = solver.solve(problem_of(ContactModel::kPoint, c, Q), {.warm_start = 0.9});
  ASSERT_EQ(r.status, ExactStatus::kInfeasible) << r.message.data();
  expect_certificate(ContactModel::kPoint, c, Q, r.certificate, 0.0);
}

// From solver_fuzz: subnormal positions and friction next to a 5e25 moment, where the
// certificate's norm underflows. A certificate must be a unit vector that proves
// y.Q < -bound in the units it is reported in, never a zero vector.
TEST(ExactSolver, ExtremeMagnitudesGiveAValidCertificateOrNone) {
  std::vector<Contact> c(2);
  c[0] = {{0x0.000000000008dp-1022, 0x0.0000000000002p-1022, -0x0.000000002p-1022},
          {0x0.02e00007bp-1022, 0x1.fff8982898989p-912, 0x1.55d55555555d6p+342},
          0x0.3010000000155p-1022,
          0x1.f3f3f3f06p-12,
          0x1.03f3f3f2a3f3fp+5};
  c[1] = {{0x0.7d1404040404p-1022, 0x1.0404040404p+5, 0x1.040404040404p+5},
          {0x1.040404040404p+5, 0x1.000014040404p-1007, 0x1.040404040404p+5},
          0x1.040404040404p-491,
          0x1.a3a3a3a40404p-92,
          0x1.04040403a3a3ap+5};
  Vector6d Q;
  Q << 0x1.0404040404003p+5, 0x1.040404040404p+5, 0x1.040404040404p+5, 0x1.040404440404p+5,
      0x1.040404040404p-1019, 0x1.545454545p+85;
  auto check = [&](const auto& r) {
    if (r.status == ExactStatus::kInfeasible) {
      EXPECT_NEAR(r.certificate.norm(), 1.0, 1e-12);
      EXPECT_LT(r.certificate.dot(Q), -r.certificate_bound);
    } else {
      EXPECT_NE(r.status, ExactStatus::kOptimal) << "a wrench of 5e25 N m with these contacts";
    }
  };
  HandExactSolver hand;
  ExactSolver general;
  check(hand.solve(problem_of(ContactModel::kSoft, c, Q)));
  check(general.solve(problem_of(ContactModel::kSoft, c, Q)));
}

TEST(ExactSolver, ResultIsIndependentOfTheUnitOfLength) {
  auto c = testing::example1_contacts();
  Vector6d Q = testing::example1_wrench();
  ExactSolver a, b;
  const Eigen::VectorXd F = a.solve(problem_of(ContactModel::kPoint, c, Q)).forces;
  for (auto& contact : c) contact.p_OC_W *= 1000.0;
  Q.tail<3>() *= 1000.0;
  const auto& r = b.solve(problem_of(ContactModel::kPoint, c, Q));
  ASSERT_TRUE(r.optimal());
  EXPECT_LT((Eigen::VectorXd(r.forces) - F).norm(), 1e-7 * F.norm());
}

// The cone algebra under the solver.

template <int D>
using SocVector = Eigen::Matrix<double, D, 1>;

// Two standard normal D-vectors, drawn entry by entry in turn; then u is lifted into the
// cone's interior, u0 = |u1| + |N(0, 1)| + margin.
template <int D>
void random_point_and_vector(std::mt19937_64& rng, double margin, SocVector<D>& u,
                             SocVector<D>& v) {
  std::normal_distribution<double> g;
  for (int j = 0; j < D; ++j) u(j) = g(rng), v(j) = g(rng);
  u(0) = u.template tail<D - 1>().norm() + std::abs(g(rng)) + margin;
}

// The cone algebra works on kLanes cones at once. These tests put the vector under test in
// one lane and other interior points in the rest (`fill`, different per lane), so a lane
// that read another's data would show.
template <int D>
void to_lanes(const SocVector<D>& u, int lane, double fill, detail::Lane (&out)[D]) {
  for (int l = 0; l < detail::kLanes; ++l)
    for (int j = 0; j < D; ++j)
      out[j](l) = l == lane ? u(j) : (j == 0 ? 3.0 + l + fill : 0.5 * fill * (j - l));
}
template <int D>
SocVector<D> from_lane(const detail::Lane (&u)[D], int lane) {
  SocVector<D> v;
  for (int j = 0; j < D; ++j) v(j) = u[j](lane);
  return v;
}

// One lane of the scaling, with W and W^-1 as dense matrices built from eta and w by
// their definition, W = eta (2 w w^T - J).
template <int D>
struct LaneNt {
  detail::NtScaling<D> nt;
  int lane = 0;
  bool compute(const SocVector<D>& s, const SocVector<D>& z) {
    detail::Lane sl[D], zl[D];
    to_lanes<D>(s, lane, 0.25, sl);
    to_lanes<D>(z, lane, -0.5, zl);
    return nt.compute(sl, zl);
  }
  double eta() const { return nt.eta(lane); }
  double inv_eta() const { return nt.inv_eta(lane); }
  double lambda_det() const { return nt.lambda_det(lane); }
  Eigen::Matrix<double, D, D> matrix(bool inverse) const {
    SocVector<D> w = from_lane<D>(nt.w, lane);
    if (inverse) w.template tail<D - 1>() *= -1;
    Eigen::Matrix<double, D, D> m = 2.0 * w * w.transpose();
    m(0, 0) -= 1;
    m.diagonal().template tail<D - 1>().array() += 1;
    return (inverse ? inv_eta() : eta()) * m;
  }
  SocVector<D> apply(const SocVector<D>& v, bool inverse = false) const {
    detail::Lane vl[D], out[D];
    to_lanes<D>(v, lane, 1.0, vl);
    if (inverse)
      nt.apply_inverse(vl, out);
    else
      nt.apply(vl, out);
    return from_lane<D>(out, lane);
  }
  void eigen(Eigen::Matrix<double, D, D>& V, SocVector<D>& values, SocVector<D>& inv_values) const {
    detail::Lane Vl[D][D], vl[D], il[D];
    nt.eigen(Vl, il, &vl);
    for (int r = 0; r < D; ++r)
      for (int c = 0; c < D; ++c) V(r, c) = Vl[r][c](lane);
    values = from_lane<D>(vl, lane);
    inv_values = from_lane<D>(il, lane);
  }
};

template <int D>
double lane_min_eig(const SocVector<D>& u) {
  detail::Lane ul[D];
  to_lanes<D>(u, 0, 0.0, ul);
  return detail::soc_min_eig<D>(ul)(0);
}
template <int D>
double lane_det(const SocVector<D>& u) {
  detail::Lane ul[D];
  to_lanes<D>(u, 0, 0.0, ul);
  return detail::soc_det<D>(ul)(0);
}
template <int D>
double lane_max_step(const SocVector<D>& u, const SocVector<D>& du, double a_max, int lane = 0) {
  detail::Lane ul[D], dl[D];
  to_lanes<D>(u, lane, 0.0, ul);
  to_lanes<D>(du, lane, 2.0, dl);
  return detail::soc_max_step<D>(ul, dl, a_max)(lane);
}

TEST(SecondOrderCone, NesterovToddScalingMapsZToS) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g;
  for (int k = 0; k < 100; ++k) {
    SocVector<4> s, z;
    random_point_and_vector<4>(rng, 1e-3, s, z);
    z(0) = z.tail<3>().norm() + std::abs(g(rng)) + 1e-3;
    LaneNt<4> nt;
    nt.lane = k % detail::kLanes;
    ASSERT_TRUE(nt.compute(s, z));
    const Eigen::Matrix4d W = nt.matrix(false), Wi = nt.matrix(true);
    EXPECT_LT((W * Wi - Eigen::Matrix4d::Identity()).norm(), 1e-9);
    EXPECT_LT((W * W * z - s).norm(), 1e-9 * s.norm());
    EXPECT_LT((nt.apply(z) - W * z).norm(), 1e-12 * (W * z).norm());
    EXPECT_LT((nt.apply(z, true) - Wi * z).norm(), 1e-12 * (Wi * z).norm());
    EXPECT_LT((nt.apply(z) - nt.apply(s, true)).norm(), 1e-9 * s.norm());
    const SocVector<4> lambda = nt.apply(z);
    EXPECT_GT(lane_min_eig<4>(lambda), 0);
    EXPECT_NEAR(nt.lambda_det(), lane_det<4>(lambda), 1e-9 * nt.lambda_det());
    EXPECT_NEAR(nt.eta() * nt.inv_eta(), 1.0, 1e-15);
    detail::Lane ll[4], sl[4], r[4], back[4];
    to_lanes<4>(lambda, nt.lane, 0.0, ll);
    to_lanes<4>(s, nt.lane, 1.0, sl);
    detail::jordan_product<4>(ll, sl, r);
    detail::jordan_divide<4>(ll, 1.0 / detail::soc_det<4>(ll), 1.0 / ll[0], r, back);
    EXPECT_LT((from_lane<4>(back, nt.lane) - s).norm(), 1e-9 * s.norm());
  }
}

// The eigenbasis the KKT solves use: V orthonormal, V diag(values) V^T = W, and the two
// extreme eigenvalues each other's inverse up to eta^2, also far from the cone's axis.
template <int D>
void check_nt_eigenbasis(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  for (int k = 0; k < 100; ++k) {
    SocVector<D> s, z;
    for (int j = 0; j < D; ++j) s(j) = g(rng), z(j) = g(rng);
    // Near the boundary, as at the optimum: W's condition number up to ~1e12.
    const double gap = std::pow(10.0, -12.0 * (k % 10) / 10.0);
    s(0) = s.template tail<D - 1>().norm() * (1 + gap);
    z(0) = z.template tail<D - 1>().norm() + std::abs(g(rng)) + 1e-3;
    LaneNt<D> nt;
    nt.lane = k % detail::kLanes;
    ASSERT_TRUE(nt.compute(s, z));
    Eigen::Matrix<double, D, D> V;
    SocVector<D> values, inv_values;
    nt.eigen(V, values, inv_values);
    EXPECT_LT((values.cwiseProduct(inv_values).array() - 1.0).abs().maxCoeff(), 1e-14);
    const Eigen::Matrix<double, D, D> W = nt.matrix(false);
    EXPECT_LT((V.transpose() * V - Eigen::Matrix<double, D, D>::Identity()).norm(), 1e-12);
    EXPECT_LT((V * values.asDiagonal() * V.transpose() - W).norm(), 1e-10 * W.norm()) << k;
    EXPECT_NEAR(values(0) * values(1), nt.eta() * nt.eta(), 1e-10 * nt.eta() * nt.eta());
    EXPECT_GT(values.minCoeff(), 0);
  }
}

TEST(SecondOrderCone, NesterovToddEigenbasisDiagonalisesW) {
  std::mt19937_64 rng(9);
  check_nt_eigenbasis<3>(rng);
  check_nt_eigenbasis<4>(rng);
  // On the axis (w1 = 0) any orthonormal basis will do: W = eta I.
  for (int lane = 0; lane < detail::kLanes; ++lane) {
    LaneNt<3> nt;
    nt.lane = lane;
    ASSERT_TRUE(nt.compute(SocVector<3>(2, 0, 0), SocVector<3>(0.5, 0, 0)));
    Eigen::Matrix3d V;
    SocVector<3> values, inv_values;
    nt.eigen(V, values, inv_values);
    EXPECT_LT((V * values.asDiagonal() * V.transpose() - nt.matrix(false)).norm(), 1e-14);
    // The soft model's 4-cone on its axis, and with w1 along the last axis, where the
    // orthogonal directions are chosen differently.
    LaneNt<4> nt4;
    nt4.lane = lane;
    Eigen::Matrix4d V4;
    SocVector<4> values4, inv_values4;
    for (const SocVector<4>& s4 : {SocVector<4>(2, 0, 0, 0), SocVector<4>(2, 0, 0, 1)}) {
      ASSERT_TRUE(nt4.compute(s4, SocVector<4>(0.5, 0, 0, 0)));
      nt4.eigen(V4, values4, inv_values4);
      EXPECT_LT((V4.transpose() * V4 - Eigen::Matrix4d::Identity()).norm(), 1e-14);
      EXPECT_LT((V4 * values4.asDiagonal() * V4.transpose() - nt4.matrix(false)).norm(), 1e-14);
    }
  }
}

TEST(SecondOrderCone, ScalingFailsWhenAPointLeavesTheInterior) {
  // The same pair in every lane but one, where s is on the boundary.
  detail::Lane s[3], z[3];
  for (int l = 0; l < detail::kLanes; ++l) {
    s[0](l) = 2, s[1](l) = 1, s[2](l) = 0;
    z[0](l) = 1, z[1](l) = 0, z[2](l) = 0.5;
  }
  detail::NtScaling<3> nt;
  EXPECT_TRUE(nt.compute(s, z));
  s[1](detail::kLanes - 1) = 2;
  EXPECT_FALSE(nt.compute(s, z));
}

TEST(SecondOrderCone, MaxStepStopsOnTheBoundary) {
  const SocVector<3> u(1.0, 0.2, 0.0);
  const SocVector<3> d(-1.0, 1.0, 0.5);
  const double a = lane_max_step<3>(u, d, 1e9);
  EXPECT_NEAR(lane_min_eig<3>(SocVector<3>(u + a * d)), 0.0, 1e-12);
  EXPECT_GT(lane_min_eig<3>(SocVector<3>(u + 0.999 * a * d)), 0.0);
  // A direction into the cone never reaches its boundary.
  EXPECT_EQ(lane_max_step<3>(u, SocVector<3>(1, 0, 0), 5.0), 5.0);
  // A bound short of the boundary is the answer; one beyond it is not.
  EXPECT_EQ(lane_max_step<3>(u, d, 0.5 * a), 0.5 * a);
  EXPECT_NEAR(lane_max_step<3>(u, d, 2 * a), a, 1e-15);
  // Random directions, in every lane: the same root with or without a finite bound.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  for (int k = 0; k < 1000; ++k) {
    SocVector<4> v, dv;
    random_point_and_vector<4>(rng, 1e-6, v, dv);
    const int lane = k % detail::kLanes;
    const double free = lane_max_step<4>(v, dv, std::numeric_limits<double>::infinity(), lane);
    const double bound = std::abs(g(rng)) * (std::isfinite(free) ? free : 1.0) * 2;
    EXPECT_NEAR(lane_max_step<4>(v, dv, bound, lane), std::min(free, bound),
                1e-9 * std::min(free, bound))
        << k;
  }
}

}  // namespace
}  // namespace handsim::gfo
