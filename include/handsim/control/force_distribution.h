// Who gives the fingers their forces, every control period, by the policy of
// GraspConfig::solver (or a caller's ForceMethod in its place):
//   sigma        the paper's sigma method, warm-started per finger, at the planning mu
//                (friction_margin x mu); a contact set it fails on keeps the full mu;
//   exact        the exact optimum with every normal force at least min_normal_force, at
//                the planning mu, then at the full mu, then without the floor;
//   sigma_exact  the sigma method; where it does not converge, the exact solver, for the
//                next kSigmaRetryPeriods periods of the same contact set too.
// A result that did not converge is never applied: the fingers keep their last forces.
// A regrasping finger back in contact ramps its force in over squeeze_ramp, from the
// closing force to its share of the grasp with it, the others sharing the rest so that
// the object feels no step. What cannot hold (collinear contacts, a grasp the exact
// solver proves infeasible) is reported to the GraspMonitor.
#pragma once

#include <array>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "handsim/control/controller.h"
#include "handsim/control/finger_state.h"
#include "handsim/control/grasp_monitor.h"
#include "handsim/gfo/exact_solver.h"
#include "handsim/gfo/sigma_solver.h"

namespace handsim::control {

// sigma_exact: after the sigma method fails to converge, the exact solver serves the same
// contact set for this many periods before the sigma method is tried again, rather than
// spend the whole evaluation budget every period on a grasp it cannot solve.
inline constexpr int kSigmaRetryPeriods = 10;

// The contacts of this period's solve, their starting weights, and the wrench they
// must apply.
struct ContactSet {
  int m = 0;
  std::array<int, gfo::kHandMaxContacts> ids{};  // finger of each contact
  std::array<gfo::Contact, gfo::kHandMaxContacts> contacts{};
  std::array<double, gfo::kHandMaxContacts> sigma0{};
  gfo::Vector6d Q_rest;  // Q minus what releasing and joining fingers apply
  // Regrasping fingers whose force still ramps in: out of the solve, their forces
  // prescribed (join_forces()).
  int joins = 0;
  std::array<int, gfo::kHandMaxContacts> join_ids{};
  std::array<gfo::Contact, gfo::kHandMaxContacts> join_contacts{};
  bool enough() const { return m >= gfo::min_contacts(gfo::ContactModel::kPoint); }
};

// Finger f regrasped and touched the object less than squeeze_ramp ago: its force still
// ramps in, out of the solve.
inline bool joining(const FingerState& f, double t, double squeeze_ramp) {
  return f.has_regrasped && f.mode == FingerMode::kGrasping && t - f.contact_t < squeeze_ramp;
}

class ForceDistribution {
 public:
  // `fingers` and `monitor` are the controller's, and outlive this: the fingers' weights
  // and forces are read and written here, losses reported there.
  ForceDistribution(const GraspConfig& grasp, double mass, double friction, double gravity,
                    ForceMethod* method, std::vector<FingerState>& fingers, GraspMonitor& monitor);
  // This period's forces for `set`, once three fingers hold the object; fills the
  // solver fields of `out`. True when solved_force() holds them.
  bool distribute(ContactSet& set, double t, ControlOutput& out);
  // Contact i's force of the last solve that succeeded, on the object, N.
  const Eigen::Vector3d& solved_force(int i) const { return solved_force_[i]; }
  // The forces have been solved for at least once.
  bool had_solution() const { return had_solution_; }
  // Contact i's cold weight by the method's rule, M g / (mu_i m), m the contacts in the
  // solve.
  double cold_weight(const ContactSet& set, int i) const;

 private:
  void join_forces(ContactSet& set, double t, ControlOutput& out);
  void join_targets(ContactSet& all, ControlOutput& out,
                    std::array<Eigen::Vector3d, gfo::kHandMaxContacts>& target);
  bool solve_by_method(const ContactSet& set, ControlOutput& out);
  bool ask_method(const ContactSet& set, std::array<Eigen::Vector3d, gfo::kHandMaxContacts>& F);
  static unsigned finger_bits(const ContactSet& set);
  gfo::GraspProblem problem_of(const ContactSet& set) const;
  gfo::GraspProblem floored(const ContactSet& set, double l) const;
  void set_mu(ContactSet& set, double mu) const;
  bool solve_sigma(ContactSet& set, ControlOutput& out);
  bool solve_exact(ContactSet& set, ControlOutput& out);
  const gfo::HandExactSolver::Result& exact_with_floor(ContactSet& set, double l);

  GraspConfig grasp_;
  double mass_, friction_, gravity_;  // the belief's mass and friction
  ForceMethod* method_;               // the caller's, in place of the solvers, or null
  std::vector<FingerState>& fingers_;
  GraspMonitor& monitor_;
  std::array<Eigen::Vector3d, gfo::kHandMaxContacts> solved_force_{};
  gfo::HandSigmaSolver solver_;
  gfo::HandSigmaSolver solver_join_;  // join_forces()' solver, with its own warm start
  gfo::HandExactSolver exact_;        // the exact policy's solver, and the judge of infeasibility
  bool had_solution_ = false;
  unsigned contact_set_ = 0;    // bit f: finger f in the solve
  bool use_margin_ = true;      // plan with friction_margin x mu for this contact set
  int exact_periods_left_ = 0;  // sigma_exact: periods before the sigma method is retried
};

}  // namespace handsim::control
