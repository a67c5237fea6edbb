#include "handsim/control/force_distribution.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <utility>

namespace handsim::control {

using Eigen::Vector3d;

ForceDistribution::ForceDistribution(const GraspConfig& grasp, double mass, double friction,
                                     double gravity, ForceMethod* method,
                                     std::vector<FingerState>& fingers, GraspMonitor& monitor)
    : grasp_(grasp),
      mass_(mass),
      friction_(friction),
      gravity_(gravity),
      method_(method),
      fingers_(fingers),
      monitor_(monitor) {}

// The solve, once three fingers hold the object, by the policy of grasp_.solver. The
// friction margin is a preference: what cannot be solved with it is tried with the full
// coefficient. A result that did not converge is never applied: the fingers keep their
// last forces. True when solved_force() holds this period's forces.
bool ForceDistribution::distribute(ContactSet& set, double t, ControlOutput& out) {
  if (method_ != nullptr) {
    for (FingerState& fi : fingers_) {
      std::swap(fi.method_prev_W, fi.method_now_W);
      fi.method_now_W.setConstant(std::numeric_limits<double>::quiet_NaN());
    }
  }
  out.iterations = 0;
  out.exact_iterations = 0;
  out.solve_us = 0;
  out.solve_status = std::monostate{};
  out.forces_from = ForcesFrom::kNone;
  monitor_.check_fingers(fingers_, had_solution_);
  if (!set.enough()) return false;
  const auto t0 = std::chrono::steady_clock::now();
  join_forces(set, t, out);
  bool solved;
  if (method_ != nullptr) {
    solved = solve_by_method(set, out);
  } else if (grasp_.solver == SolverPolicy::kExact) {
    solved = solve_exact(set, out);
  } else if (grasp_.solver == SolverPolicy::kSigmaExact && exact_periods_left_ > 0 &&
             finger_bits(set) == contact_set_) {
    --exact_periods_left_;
    solved = solve_exact(set, out);
  } else {
    solved = solve_sigma(set, out);
  }
  out.solve_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  if (!solved) return false;
  had_solution_ = true;
  return true;
}

// A regrasping finger back in contact ramps its force in over squeeze_ramp, from the
// closing force to its share of the grasp with it: the sigma method's on every contact
// (solver_join_, its own warm start), or the exact solver's where that does not
// converge. The others then share Q less what it applies, so the object feels no step;
// at the ramp's end it joins their solve with the weight it ramped in with.
void ForceDistribution::join_forces(ContactSet& set, double t, ControlOutput& out) {
  if (set.joins == 0) return;
  ContactSet all = set;
  for (int j = 0; j < set.joins; ++j) {
    all.ids[all.m] = set.join_ids[j];
    all.contacts[all.m++] = set.join_contacts[j];
  }
  for (int i = 0; i < all.m; ++i) {
    const int f = all.ids[i];
    all.sigma0[i] = fingers_[f].sigma_join > 0 ? fingers_[f].sigma_join : fingers_[f].sigma;
    if (all.sigma0[i] <= 0) all.sigma0[i] = cold_weight(all, i);
  }
  std::array<Vector3d, gfo::kHandMaxContacts> target{};
  if (method_ != nullptr) {
    if (!ask_method(all, target))
      for (int i = 0; i < all.m; ++i) target[i] = grasp_.close_force * all.contacts[i].n_W;
  } else {
    join_targets(all, out, target);
  }
  for (int j = 0; j < set.joins; ++j) {
    const int f = set.join_ids[j];
    const gfo::Contact& c = set.join_contacts[j];
    const double k = std::min(1.0, (t - fingers_[f].contact_t) / grasp_.squeeze_ramp);
    const Vector3d F = (1 - k) * grasp_.close_force * c.n_W + k * target[set.m + j];
    fingers_[f].join_force_W = F;
    set.Q_rest.head<3>() -= F;
    set.Q_rest.tail<3>() -= c.p_OC_W.cross(F);
  }
}
// The forces of every contact, the joining ones included, by the sigma method (its own
// warm start), else the exact solver, else the closing force.
void ForceDistribution::join_targets(ContactSet& all, ControlOutput& out,
                                     std::array<Vector3d, gfo::kHandMaxContacts>& target) {
  const gfo::SigmaParams params{grasp_.alpha, grasp_.dead_band, grasp_.max_iterations, gravity_};
  const double floor = grasp_.sigma_min_normal_force;
  const auto& r = solver_join_.solve(floored(all, floor), params,
                                     std::span<const double>(all.sigma0.data(), all.m));
  out.iterations += r.iterations;
  if (r.status == gfo::SolveStatus::kConverged) {
    for (int i = 0; i < all.m; ++i) {
      fingers_[all.ids[i]].sigma_join = r.sigma(i);
      target[i] = r.force(i) + floor * all.contacts[i].n_W;
    }
  } else {
    const auto& e = exact_with_floor(all, grasp_.min_normal_force);
    out.exact_iterations += e.iterations;
    for (int i = 0; i < all.m; ++i)
      target[i] = e.optimal() ? Vector3d(e.force(i) + grasp_.min_normal_force * all.contacts[i].n_W)
                              : Vector3d(grasp_.close_force * all.contacts[i].n_W);
  }
}

// The caller's method in place of the solver (ForceMethod).
bool ForceDistribution::solve_by_method(const ContactSet& set, ControlOutput& out) {
  std::array<Vector3d, gfo::kHandMaxContacts> F{};
  const bool given = ask_method(set, F);
  out.solve_status = given ? UserStatus::kGiven : UserStatus::kNotGiven;
  if (!given) return false;
  for (int i = 0; i < set.m; ++i) solved_force_[i] = F[i];
  out.forces_from = ForcesFrom::kUser;
  return true;
}
// True when the method gave a finite force for every contact of `set`.
bool ForceDistribution::ask_method(const ContactSet& set,
                                   std::array<Vector3d, gfo::kHandMaxContacts>& F) {
  std::array<Vector3d, gfo::kHandMaxContacts> previous;
  for (int i = 0; i < set.m; ++i) previous[i] = fingers_[set.ids[i]].method_prev_W;
  const auto m = static_cast<std::size_t>(set.m);
  const ForceQuery query{problem_of(set), std::span<const int>(set.ids.data(), m),
                         std::span<const Vector3d>(previous.data(), m)};
  if (!method_->forces(query, std::span<Vector3d>(F.data(), m))) return false;
  for (int i = 0; i < set.m; ++i)
    if (!F[i].allFinite()) return false;
  for (int i = 0; i < set.m; ++i) fingers_[set.ids[i]].method_now_W = F[i];
  return true;
}
// Contact i's cold weight by the method's rule, M g / (mu_i m), m the contacts in the
// solve.
double ForceDistribution::cold_weight(const ContactSet& set, int i) const {
  return mass_ * gravity_ / (set.contacts[i].mu * set.m);
}
unsigned ForceDistribution::finger_bits(const ContactSet& set) {
  unsigned bits = 0;
  for (int i = 0; i < set.m; ++i) bits |= 1u << set.ids[i];
  return bits;
}

gfo::GraspProblem ForceDistribution::problem_of(const ContactSet& set) const {
  return {gfo::ContactModel::kPoint,
          std::span<const gfo::Contact>(set.contacts.data(), static_cast<std::size_t>(set.m)),
          set.Q_rest, mass_};
}
// The problem for the forces G_i beyond a floor of l along each normal: F_i = l n_i +
// G_i with G_i in the cone has f_n >= l and a friction ratio below mu. The G_i apply what
// the floor forces do not: Q - sum_i W_i l n_i.
gfo::GraspProblem ForceDistribution::floored(const ContactSet& set, double l) const {
  gfo::GraspProblem problem = problem_of(set);
  if (l == 0) return problem;  // the paper's method, every period of most runs
  for (int i = 0; i < set.m; ++i) {
    const Vector3d F = l * set.contacts[i].n_W;
    problem.wrench_W.head<3>() -= F;
    problem.wrench_W.tail<3>() -= set.contacts[i].p_OC_W.cross(F);
  }
  return problem;
}
void ForceDistribution::set_mu(ContactSet& set, double mu) const {
  for (int i = 0; i < set.m; ++i) set.contacts[i].mu = mu;
}

// The sigma method, warm-started per finger, at the planning mu; a contact set that
// fails with it keeps the full mu (policy sigma). Under sigma_exact, the exact solver
// takes a period the sigma method does not converge in.
bool ForceDistribution::solve_sigma(ContactSet& set, ControlOutput& out) {
  const int m = set.m;
  const gfo::SigmaParams params{grasp_.alpha, grasp_.dead_band, grasp_.max_iterations, gravity_};
  const double floor = grasp_.sigma_min_normal_force;
  const gfo::GraspProblem problem = floored(set, floor);
  const std::span<const double> sigma0(set.sigma0.data(), m);
  // A new contact set gets the margin again.
  const unsigned fingers = finger_bits(set);
  if (fingers != contact_set_) {
    contact_set_ = fingers;
    use_margin_ = grasp_.friction_margin < 1;
  }
  if (!use_margin_) set_mu(set, friction_);
  const auto* r = &solver_.solve(problem, params, sigma0);
  out.iterations = r->iterations;
  if (r->status != gfo::SolveStatus::kConverged && use_margin_ &&
      grasp_.solver == SolverPolicy::kSigma) {
    use_margin_ = false;
    set_mu(set, friction_);
    r = &solver_.solve(problem, params, sigma0);
    out.iterations += r->iterations;
  }
  out.solve_status = r->status;
  if (r->status == gfo::SolveStatus::kDegenerateGrasp) {
    monitor_.lose(LossReason::kDegenerate);
    return false;
  }
  if (r->status == gfo::SolveStatus::kConverged) {
    for (int i = 0; i < m; ++i) {
      fingers_[set.ids[i]].sigma = r->sigma(i);
      solved_force_[i] = r->force(i) + floor * set.contacts[i].n_W;
    }
    out.forces_from = ForcesFrom::kSigma;
    return true;
  }
  if (grasp_.solver == SolverPolicy::kSigmaExact) {
    exact_periods_left_ = kSigmaRetryPeriods;
    return solve_exact(set, out);
  }
  // The sigma method cannot tell a grasp it fails on from one that cannot hold: the
  // exact solver can. Once the grasp is lost it has nothing to add.
  if (had_solution_ && !monitor_.lost()) {
    set_mu(set, friction_);
    if (exact_.solve(problem_of(set)).status == gfo::ExactStatus::kInfeasible)
      monitor_.lose(LossReason::kInfeasible);
  }
  return false;
}

// The exact optimum with every normal force at least min_normal_force, at the planning
// mu, then at the full mu; infeasible at the full mu even without the floor, the grasp
// is lost.
bool ForceDistribution::solve_exact(ContactSet& set, ControlOutput& out) {
  const double floor = grasp_.min_normal_force;
  const double planning_mu = grasp_.friction_margin * friction_;
  for (const auto& [mu, l] :
       {std::pair{planning_mu, floor}, std::pair{friction_, floor}, std::pair{friction_, 0.0}}) {
    set_mu(set, mu);
    const auto& r = exact_with_floor(set, l);
    out.exact_iterations += r.iterations;
    out.solve_status = r.status;
    if (r.status == gfo::ExactStatus::kDegenerateGrasp) {
      monitor_.lose(LossReason::kDegenerate);
      return false;
    }
    if (r.optimal()) {
      for (int i = 0; i < set.m; ++i) solved_force_[i] = r.force(i) + l * set.contacts[i].n_W;
      out.forces_from = ForcesFrom::kExact;
      return true;
    }
    if (r.status != gfo::ExactStatus::kInfeasible) return false;  // not converged: hold
  }
  if (had_solution_) monitor_.lose(LossReason::kInfeasible);
  return false;
}

// Every normal force at least l: F_i = l n_i + G_i with G_i in the cone, the cone's
// apex moved l along the normal into the object, so that f_n >= l and the friction
// ratio stays below mu. The G_i are the smallest that apply what the floor forces do
// not: Q - sum_i W_i l n_i. Returns the solver's result for the G_i.
const gfo::HandExactSolver::Result& ForceDistribution::exact_with_floor(ContactSet& set, double l) {
  gfo::ExactParams params;
  params.warm_start = 0.5;
  return exact_.solve(floored(set, l), params);
}

}  // namespace handsim::control
