// The screwing task's hybrid position/force controller: an object-level pose loop gives
// the wrench Q (ObjectMotion), the force distribution spreads it over the contacts (the
// paper's sigma method, warm-started per finger, with the exact solver where the policy
// asks for it), and each finger in contact applies its force through J^T (finger
// commands); fingers out of contact are position-controlled. This file orders that work
// in each period and keeps each finger's mode moving (next_mode()); the units are in
// include/handsim/control/. Everything it knows of the object comes from its sensors and
// from ControlConfig::model, never from the scene.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "handsim/control/contact_placement.h"
#include "handsim/control/controller.h"
#include "handsim/control/finger_command.h"
#include "handsim/control/finger_state.h"
#include "handsim/control/force_distribution.h"
#include "handsim/control/gait_planner.h"
#include "handsim/control/grasp_model.h"
#include "handsim/control/grasp_monitor.h"
#include "handsim/control/object_motion.h"
#include "handsim/model/link_clearance.h"
#include "handsim/model/tolerances.h"

namespace handsim::control {

// Before the grasp the pre-grasp points follow the sensed object once it has moved this
// far from where they were planned for (m, rad): far above sensor noise, far below the
// clearance.
constexpr double kReplanDistance = 1e-3, kReplanAngle = 0.02;

ObjectBelief true_object_model(const model::ObjectModel& object) {
  return {object.mass, object.friction, model::object_inertia(object)};
}

namespace {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

// A config made in code without a model (mass 0) gets the truth, as the loader's
// default does.
ObjectBelief belief_of(const ControlConfig& config, const model::WorldModel& world) {
  return config.model.mass > 0 ? config.model : true_object_model(world.object);
}

class GraspController final : public Controller {
 public:
  // Throws std::invalid_argument with place_contacts()'s refusal (a finger that cannot
  // reach at any level, fingers crowding one side of a box, a finger without a spare joint
  // whose link would lie inside the object), or where a finger cannot reach its pre-grasp
  // point for the object where the scene puts it.
  GraspController(const ControlConfig& config, const model::WorldModel& world, ForceMethod* method);

  // grasp, lift, break, regrasp and turn: each finger's mode (next_mode()) and the
  // object's path.
  void on_event(const TimelineEvent& e) override;
  // One period, in the order of its work: the pre-grasp points follow the sensed object,
  // the approach paths advance, the object's target and wrench, the contacts in the
  // solve, the forces, the grasp monitor's word, each finger's command, the check of the
  // commanded forces, the phase.
  void update(double t, const model::Sensors& s, ControlOutput& out) override;

 private:
  // What the fingers touching the object are asked for, against the wrench planned and
  // their cones at the object's friction (not the planning margin's). Not while a finger
  // squeezes in (its force ramping from the closing force to the solver's): the forces do
  // not balance then by design, the support still carrying the object.
  void check_forces(double t, const model::Sensors& s, const gfo::Vector6d& Q,
                    ControlOutput& out) const;

  // Also advances the fingers that touched the object to kGrasping.
  ContactSet contacts_in_solve(double t, const model::Sensors& s, const gfo::Vector6d& Q);

  // 1 at the break, ramping to 0 over break_ramp; 0 at once when break_ramp is 0 (the
  // paper's abrupt break).
  double release_weight(int f, double t) const;

  // Finger f's command: force control (J^T F with feedback on the measured force, damped
  // relative to the object) while it closes in, grasps or releases; position control of
  // q_ref otherwise.
  void command_finger(int f, double t, const model::Sensors& s, const Matrix3d& R,
                      const ContactSet& set, bool solved, FingerCommand& cmd);

  // Where finger f grasps the object, with the object in orientation R: its chosen
  // contact (GraspConfig::contacts) or the one place_contacts() placed off the centre's
  // height, else model::ObjectGeometry::grasp_point() for the direction from the object
  // to the finger's first joint. After a regrasp: regrasp_contact() (a box turned under
  // the hand is met off its faces' centres).
  model::SurfacePoint grasp_point_of(int f, const Matrix3d& R) const;
  // The inward normal at finger f's grasp point: the direction it closes in along.
  Vector3d face_normal_in(int f, const Matrix3d& R) const;

  // A regrasping finger's move, once its force has ramped out: out along the normal of
  // the contact it left by `withdraw`, around the object's vertical axis to the same
  // distance off its new contact, then in to `clearance` off it (the pre-grasp point),
  // each leg a minimum-jerk third of move_duration. The new contact is regrasp_contact()'s
  // for the sensed pose (the object holds still between turns) and the tips on it now.
  void start_move(int f, double t, const model::Sensors& s);

  // Sets finger f's joint targets on its move at t; true once the move has ended.
  bool follow_move(int f, double t);

  // Pre-grasp: the tip `clearance` off its grasp point along the outward normal, for the
  // object at the path's start (ObjectMotion): approach_to_W and its joints goal_q.
  // Returns the first finger that cannot reach its point (its goal is left as it was), or
  // -1.
  int approach_targets();

  // Until the lift, the path starts at the sensed pose (ObjectMotion); before the grasp
  // the pre-grasp points follow it.
  void follow_sensed_pose(const model::Sensors& s);

  // While they approach, the fingers' joint targets follow their tips' minimum-jerk lines
  // from where they started (approach_from_W) to the pre-grasp points (approach_to_W,
  // which follow the sensed object), with the joint rates of the line's velocity, so that
  // no finger sweeps through the object on its way, as a step of the joint targets can.
  void follow_approach_path(double t);

  // Finger f's joint targets for its tip at p_W moving at v_W: inverse kinematics from the
  // last targets (off p_W only where it is out of reach: then the nearest pose), and the
  // joint rates of v_W there.
  void aim(int f, const Vector3d& p_W, const Vector3d& v_W);
  // The same on the straight line from a_W to b_W at blend b.
  void aim_along(int f, const Vector3d& a_W, const Vector3d& b_W, const Blend& b);

  // A broken finger, ramped out, backs off its face by `withdraw` and holds there.
  void withdraw(int f, const model::FingerSensors& fs, const Matrix3d& R);

  // The task's phase at t, from the fingers' modes, the object's path and the monitor.
  Phase phase_at(double t) const;

  ControlConfig config_;
  GraspConfig grasp_;
  model::WorldModel world_;
  model::ObjectGeometry geometry_;
  std::vector<model::FingerKinematics> kinematics_;
  std::vector<Vector3d> root_W_;      // per finger: its first joint's anchor, world
  std::vector<FingerState> fingers_;  // one per finger
  // per finger: its first contact, chosen (GraspConfig::contacts) or placed
  // (place_contacts()), object frame; none: grasp_point()'s
  std::vector<std::optional<model::SurfacePoint>> chosen_;
  double approach_t0_ = -1;          // s: the first period's time
  std::vector<Occupant> occupants_;  // start_move()'s, reserved: no allocation
  GraspMonitor monitor_;
  ObjectMotion motion_;
  ForceDistribution forces_;  // over fingers_ and monitor_
  double mass_, friction_;    // the model's (ControlConfig::model)
  Vector3d planned_p_;        // the pose the pre-grasp points were planned for
  double planned_yaw_ = 0;
  int unreachable_ = -1;  // a finger that cannot reach its pre-grasp point, or -1
  bool grasping_ = false;
};

GraspController::GraspController(const ControlConfig& config, const model::WorldModel& world,
                                 ForceMethod* method)
    : config_(config),
      grasp_(config.grasp),
      world_(world),
      geometry_(world.object),
      // The scene's pose only checks that the fingers can reach an object placed as
      // the file says; from the first period on the plan follows the sensed pose.
      motion_(config.grasp, belief_of(config, world), world.physics.gravity, config.period,
              world.object.position_W, world.object.yaw),
      forces_(config.grasp, belief_of(config, world).mass, belief_of(config, world).friction,
              world.physics.gravity, method, fingers_, monitor_) {
  for (const auto& f : world.fingers) kinematics_.emplace_back(f);
  const int n = static_cast<int>(world.fingers.size());
  fingers_.resize(n);
  occupants_.reserve(n);
  const Vector3d none = Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  for (int f = 0; f < n; ++f) {
    FingerState& fi = fingers_[f];
    fi.q_ref = world.fingers[f].initial_joints;
    fi.qd_ref.setZero(kinematics_[f].dof());
    fi.goal_q = fi.q_ref;
    fi.approach_from_W = kinematics_[f].tip_W(fi.q_ref);
    fi.approach_to_W = fi.approach_from_W;
    fi.method_prev_W = none;
    fi.method_now_W = none;
    root_W_.push_back(finger_root_W(world.fingers[f], kinematics_[f]));
    chosen_.push_back(chosen_contact(grasp_, geometry_, f));
  }
  // The fingers without a chosen contact: placed where they reach and clear the object.
  const PlacedContacts placed = place_contacts(config_, world_, geometry_);
  if (!placed.refusal.empty()) throw std::invalid_argument("grasp: " + placed.refusal);
  for (int f = 0; f < n; ++f)
    if (placed.points[f]) chosen_[f] = placed.points[f];
  const ObjectBelief model = belief_of(config, world);
  mass_ = model.mass;
  friction_ = model.friction;
  if (const int f = approach_targets(); f >= 0) {
    char clearance[32];
    std::snprintf(clearance, sizeof clearance, "%g", grasp_.clearance);
    throw std::invalid_argument("grasp: finger " + world_.fingers[f].name +
                                " cannot reach its pre-grasp point (clearance " + clearance +
                                " m off its face)");
  }
}

void GraspController::on_event(const TimelineEvent& e) {
  if (e.event == Event::kGrasp) {
    grasping_ = true;
    if (unreachable_ >= 0) monitor_.lose(LossReason::kUnreachable);
    for (FingerState& fi : fingers_)
      fi.mode = next_mode(fi.mode, FingerTrigger::kGraspEvent, fi.release_is_regrasp);
  } else if (e.event == Event::kLift) {
    motion_.lift(e.time);
  } else if ((e.event == Event::kBreak || e.event == Event::kRegrasp) && e.finger >= 0) {
    FingerState& fi = fingers_[e.finger];
    const bool regrasp = e.event == Event::kRegrasp;
    const FingerMode to =
        next_mode(fi.mode, regrasp ? FingerTrigger::kRegraspEvent : FingerTrigger::kBreakEvent,
                  fi.release_is_regrasp);
    // A regrasp of a finger that does not hold the object (yet) is a no-op.
    if (regrasp && to == fi.mode) return;
    fi.mode = to;
    fi.release_t = e.time;
    fi.release_is_regrasp = regrasp;
  } else if (e.event == Event::kTurn) {
    motion_.turn(e.time, e.yaw, e.duration);
  }
}

void GraspController::update(double t, const model::Sensors& s, ControlOutput& out) {
  follow_sensed_pose(s);
  follow_approach_path(t);
  const ObjectTarget target = motion_.target(t, s, !monitor_.lost());
  ContactSet set = contacts_in_solve(t, s, target.Q);
  const bool solved = forces_.distribute(set, t, out);
  out.loss = monitor_.reason();
  const int n = static_cast<int>(kinematics_.size());
  if (monitor_.begin_stop()) {
    // A lost grasp is a safe stop: every finger holds where it is, under position
    // control, rather than push on contacts that no longer hold anything.
    for (int f = 0; f < n; ++f) fingers_[f].q_ref = s.fingers[f].q;
  }
  for (int f = 0; f < n; ++f) command_finger(f, t, s, target.R, set, solved, out.fingers[f]);
  check_forces(t, s, target.Q, out);
  out.phase = phase_at(t);
  out.has_desired_pose = true;
  out.p_des_W = target.p_d;
  out.q_des_W = target.q_d;
}

void GraspController::check_forces(double t, const model::Sensors& s, const gfo::Vector6d& Q,
                                   ControlOutput& out) const {
  ControlOutput::ForceCheck& c = out.force_check;
  c = {};
  for (int f = 0; f < static_cast<int>(out.fingers.size()); ++f)
    if (fingers_[f].mode == FingerMode::kGrasping && fingers_[f].contact_t >= 0 &&
        t - fingers_[f].contact_t < grasp_.squeeze_ramp - model::kTimeTolerance &&
        !joining(fingers_[f], t, grasp_.squeeze_ramp))
      return;
  gfo::Vector6d sum = gfo::Vector6d::Zero();
  for (int f = 0; f < static_cast<int>(out.fingers.size()); ++f) {
    const FingerCommand& cmd = out.fingers[f];
    const model::FingerSensors& fs = s.fingers[f];
    if (!cmd.has_desired_force || !fs.in_contact) continue;
    c.checked = true;
    const Vector3d& F = cmd.desired_force_W;
    sum.head<3>() += F;
    sum.tail<3>() += (fs.contact_point_W - s.p_WO).cross(F);
    const double fn = F.dot(fs.normal_W);
    const double ft = (F - fn * fs.normal_W).norm();
    c.cone_excess = std::max(c.cone_excess, ft - friction_ * fn);
    const model::FingerModel& fm = world_.fingers[f];
    for (int k = 0; k < kinematics_[f].dof(); ++k)
      if (std::abs(cmd.tau_ff(k)) > fm.joints[k].torque_limit) {
        ++c.torque_limited;
        break;
      }
  }
  if (!c.checked) return;
  c.residual_force = (sum.head<3>() - Q.head<3>()).norm();
  c.residual_moment = (sum.tail<3>() - Q.tail<3>()).norm();
}

ContactSet GraspController::contacts_in_solve(double t, const model::Sensors& s,
                                              const gfo::Vector6d& Q) {
  ContactSet set;
  set.Q_rest = Q;
  const int n = static_cast<int>(kinematics_.size());
  for (int f = 0; f < n; ++f) {
    const model::FingerSensors& fs = s.fingers[f];
    fingers_[f].periods_apart = fs.in_contact ? 0 : fingers_[f].periods_apart + 1;
    const FingerMode touched =
        next_mode(fingers_[f].mode, FingerTrigger::kTouched, fingers_[f].release_is_regrasp);
    if (fs.in_contact && touched != fingers_[f].mode) {
      fingers_[f].mode = touched;
      fingers_[f].contact_t = t;
    }
    if (fingers_[f].mode == FingerMode::kReleasing) {
      const Vector3d F = release_weight(f, t) * fingers_[f].last_force_W;
      set.Q_rest.head<3>() -= F;
      set.Q_rest.tail<3>() -= (fs.contact_point_W - s.p_WO).cross(F);
    }
    if (fingers_[f].mode != FingerMode::kGrasping || !fs.in_contact) continue;
    fingers_[f].last_normal_out_W = -fs.normal_W;
    const double mu = grasp_.friction_margin * friction_;  // the planning mu
    const gfo::Contact contact{fs.contact_point_W - s.p_WO, fs.normal_W.normalized(), mu, 1.0};
    if (joining(fingers_[f], t, grasp_.squeeze_ramp) && set.m + set.joins < gfo::kHandMaxContacts) {
      set.join_ids[set.joins] = f;
      set.join_contacts[set.joins++] = contact;
      continue;
    }
    if (fingers_[f].has_regrasped && fingers_[f].sigma == 0)
      fingers_[f].sigma = fingers_[f].sigma_join;  // the weight it ramped in with
    if (set.m + set.joins < gfo::kHandMaxContacts) {
      const int i = set.m++;
      set.ids[i] = f;
      set.contacts[i] = contact;
      set.sigma0[i] =
          grasp_.warm_start && fingers_[f].sigma > 0 ? fingers_[f].sigma : 0.0;  // 0: cold, below
    }
  }
  for (int i = 0; i < set.m; ++i)
    if (set.sigma0[i] == 0.0) set.sigma0[i] = forces_.cold_weight(set, i);
  return set;
}

double GraspController::release_weight(int f, double t) const {
  if (grasp_.break_ramp <= 0) return 0;
  return std::max(0.0, 1.0 - (t - fingers_[f].release_t) / grasp_.break_ramp);
}

void GraspController::command_finger(int f, double t, const model::Sensors& s, const Matrix3d& R,
                                     const ContactSet& set, bool solved, FingerCommand& cmd) {
  const model::FingerSensors& fs = s.fingers[f];
  const model::JointVector gq = kinematics_[f].gravity_torques(fs.q, world_.physics.gravity);
  cmd.sigma = fingers_[f].sigma;
  cmd.kd = config_.joint_kd;
  cmd.has_desired_force = false;
  cmd.desired_force_W.setZero();
  Vector3d F_d = Vector3d::Zero();
  bool force_control = false;
  switch (monitor_.stopped() ? FingerMode::kWithdrawn : fingers_[f].mode) {
    case FingerMode::kApproach:
    case FingerMode::kWithdrawn:
      break;
    case FingerMode::kClosing:
      // Close in along the face's inward normal at close_speed until the simulator
      // reports contact: a velocity command through the joints' damping, so that the tip
      // meets the face moving along its normal and nothing pushes it along the face.
      closing_command(kinematics_[f], fs, gq, grasp_.close_speed * face_normal_in(f, R), cmd);
      return;
    case FingerMode::kGrasping: {
      F_d = grasp_.close_force * (fs.in_contact ? fs.normal_W : face_normal_in(f, R));
      if (fs.in_contact && joining(fingers_[f], t, grasp_.squeeze_ramp)) {
        F_d = fingers_[f].join_force_W;  // join_forces()
        force_control = true;
        fingers_[f].last_force_W = F_d;
        break;
      }
      if (!solved && set.enough() && forces_.had_solution())
        F_d = fingers_[f].last_force_W;  // the solver failed this period: hold the last forces
      if (solved) {
        for (int i = 0; i < set.m; ++i)
          if (set.ids[i] == f) {
            // Ramp from the closing force to the solver's over squeeze_ramp.
            const double k = std::min(1.0, (t - fingers_[f].contact_t) / grasp_.squeeze_ramp);
            F_d = (1 - k) * F_d + k * forces_.solved_force(i);
          }
      }
      force_control = true;
      fingers_[f].last_force_W = F_d;
      break;
    }
    case FingerMode::kReleasing: {
      const double k = release_weight(f, t);
      F_d = k * fingers_[f].last_force_W;
      force_control = k > 0;
      if (force_control) break;
      // Ramped out: a regrasping finger moves to its new contact, a broken one backs off.
      if (next_mode(FingerMode::kReleasing, FingerTrigger::kRampedOut,
                    fingers_[f].release_is_regrasp) == FingerMode::kMoving)
        start_move(f, t, s);
      else
        withdraw(f, fs, R);
      break;
    }
    case FingerMode::kMoving:
      if (follow_move(f, t)) {
        // At the new pre-grasp point: it closes in from this period on.
        fingers_[f].mode = next_mode(FingerMode::kMoving, FingerTrigger::kMoveEnded,
                                     fingers_[f].release_is_regrasp);
        closing_command(kinematics_[f], fs, gq, grasp_.close_speed * face_normal_in(f, R), cmd);
        return;
      }
      break;
  }
  if (!force_control) {
    const bool on_path =
        fingers_[f].mode == FingerMode::kApproach || fingers_[f].mode == FingerMode::kMoving;
    const int n = kinematics_[f].dof();
    position_command(gq, fingers_[f].q_ref,
                     on_path && !monitor_.stopped()
                         ? fingers_[f].qd_ref
                         : model::JointVector(model::JointVector::Zero(n)),
                     config_.joint_kp, cmd);
    return;
  }
  // R is the sensed orientation (ObjectTarget::R).
  const model::LinkClearance gap =
      kinematics_[f].dof() > 3 ? model::link_clearance(kinematics_[f], fs.q, geometry_, s.p_WO, R)
                               : model::LinkClearance{};
  force_command(kinematics_[f], fs, s, F_d, gq, fingers_[f].goal_q, gap, grasp_.force_gain, cmd);
}

model::SurfacePoint GraspController::grasp_point_of(int f, const Matrix3d& R) const {
  if (fingers_[f].has_regrasped) return fingers_[f].regrasp_O;
  if (chosen_[f]) return *chosen_[f];
  return geometry_.grasp_point(R.transpose() * (root_W_[f] - motion_.p_start()));
}

Vector3d GraspController::face_normal_in(int f, const Matrix3d& R) const {
  return -(R * grasp_point_of(f, R).normal_O);
}

void GraspController::start_move(int f, double t, const model::Sensors& s) {
  const Matrix3d R = s.q_WO.toRotationMatrix();
  // Clear of the tips on the object now (regrasp_contact()).
  std::vector<Occupant>& others = occupants_;
  others.clear();
  for (std::size_t j = 0; j < kinematics_.size(); ++j)
    if (static_cast<int>(j) != f && s.fingers[j].in_contact)
      others.push_back(
          {R.transpose() * (s.fingers[j].contact_point_W - s.p_WO), world_.fingers[j].tip_radius});
  bool fits;
  fingers_[f].regrasp_O = regrasp_contact(geometry_, R, root_W_[f] - motion_.p_start(), grasp_,
                                          world_.fingers[f].tip_radius, others, fits);
  fingers_[f].has_regrasped = true;
  const model::SurfacePoint sp = fingers_[f].regrasp_O;
  const Vector3d point = s.p_WO + R * sp.point_O, normal = R * sp.normal_O;
  const double r = world_.fingers[f].tip_radius;
  FingerMove& m = fingers_[f].move;
  m.t0 = t;
  m.center_W = s.p_WO;
  m.via[0] = kinematics_[f].tip_W(s.fingers[f].q);
  m.via[1] = m.via[0] + fingers_[f].last_normal_out_W * grasp_.withdraw;
  m.via[2] = point + normal * (r + grasp_.withdraw);
  m.via[3] = point + normal * (r + grasp_.clearance);
  fingers_[f].sigma = 0;  // it joins the solve again with the weight it ramps in with
  fingers_[f].sigma_join = 0;
  fingers_[f].mode =
      next_mode(fingers_[f].mode, FingerTrigger::kRampedOut, fingers_[f].release_is_regrasp);
  follow_move(f, t);  // this period's joint targets: where the tip is
}

bool GraspController::follow_move(int f, double t) {
  const FingerMove& m = fingers_[f].move;
  const double third = grasp_.gait.move_duration / 3;
  const double since = t - m.t0;
  const int leg = std::min(2, static_cast<int>(since / third));
  if (since >= 3 * third) {
    aim(f, m.via[3], Vector3d::Zero());
    return true;
  }
  const Blend b = min_jerk(since - leg * third, third);
  if (leg != 1) {  // straight out, straight in
    aim_along(f, m.via[leg], m.via[leg + 1], b);
    return false;
  }
  Vector3d d_ds;
  const Vector3d p = around_axis(m.center_W, m.via[1], m.via[2], b.s, &d_ds);
  aim(f, p, b.ds * d_ds);
  return false;
}

int GraspController::approach_targets() {
  int unreachable = -1;
  const Vector3d& p_start = motion_.p_start();
  const Matrix3d R = yaw_rotation(motion_.yaw_start());
  for (std::size_t f = 0; f < kinematics_.size(); ++f) {
    const model::SurfacePoint sp = grasp_point_of(static_cast<int>(f), R);
    const Vector3d target = p_start + R * sp.point_O +
                            R * sp.normal_O * (world_.fingers[f].tip_radius + grasp_.clearance);
    model::JointVector q;
    if (kinematics_[f].inverse(target, fingers_[f].goal_q, q, kIkTolerance)) {
      fingers_[f].goal_q =
          clear_of_object(kinematics_[f], geometry_, target - R * sp.normal_O * grasp_.clearance,
                          target, q, p_start, R);
      fingers_[f].approach_to_W = target;
    } else if (unreachable < 0) {
      unreachable = static_cast<int>(f);
    }
  }
  planned_p_ = p_start;
  planned_yaw_ = motion_.yaw_start();
  return unreachable;
}

void GraspController::follow_sensed_pose(const model::Sensors& s) {
  if (!motion_.follow_sensed_pose(s) || grasping_) return;
  const double dyaw = std::remainder(motion_.yaw_start() - planned_yaw_, 2 * M_PI);
  if ((motion_.p_start() - planned_p_).norm() > kReplanDistance || std::abs(dyaw) > kReplanAngle)
    unreachable_ = approach_targets();
}

void GraspController::follow_approach_path(double t) {
  if (approach_t0_ < 0) approach_t0_ = t;
  const Blend b = min_jerk(t - approach_t0_, grasp_.approach_duration);
  const Matrix3d R = yaw_rotation(motion_.yaw_start());  // the object the path is planned for
  for (std::size_t f = 0; f < kinematics_.size(); ++f) {
    if (fingers_[f].mode != FingerMode::kApproach) continue;
    fingers_[f].qd_ref.setZero(kinematics_[f].dof());
    if (b.s >= 1 || grasp_.approach_duration <= 0) {
      fingers_[f].q_ref = fingers_[f].goal_q;
      continue;
    }
    // A redundant finger's posture moves with the path, from its initial joints to its
    // pre-grasp posture (its inverse kinematics starts from the blend), rather than
    // arriving in another one and jumping at the end.
    if (kinematics_[f].dof() > 3) {
      const model::JointVector& q0 = world_.fingers[f].initial_joints;
      fingers_[f].q_ref = q0 + b.s * (fingers_[f].goal_q - q0);
    }
    aim_along(f, fingers_[f].approach_from_W, fingers_[f].approach_to_W, b);
    // On its way past the object, a redundant finger's links clear it.
    fingers_[f].q_ref =
        clear_along(kinematics_[f], geometry_,
                    fingers_[f].approach_from_W +
                        b.s * (fingers_[f].approach_to_W - fingers_[f].approach_from_W),
                    fingers_[f].q_ref, motion_.p_start(), R);
  }
}

void GraspController::aim(int f, const Vector3d& p_W, const Vector3d& v_W) {
  model::JointVector q;
  kinematics_[f].inverse(p_W, fingers_[f].q_ref, q, kIkTolerance);
  fingers_[f].q_ref = q;
  fingers_[f].qd_ref = kinematics_[f].rates_for(q, v_W);
}

void GraspController::aim_along(int f, const Vector3d& a_W, const Vector3d& b_W, const Blend& b) {
  const Vector3d line = b_W - a_W;
  aim(f, a_W + b.s * line, b.ds * line);
}

void GraspController::withdraw(int f, const model::FingerSensors& fs, const Matrix3d& R) {
  if (fingers_[f].mode == FingerMode::kWithdrawn) return;
  const Vector3d tip = kinematics_[f].tip_W(fs.q);
  const Vector3d target = tip - face_normal_in(f, R) * grasp_.withdraw;
  model::JointVector q;
  kinematics_[f].inverse(target, fs.q, q, kIkTolerance);
  fingers_[f].q_ref = q;
  fingers_[f].mode =
      next_mode(fingers_[f].mode, FingerTrigger::kRampedOut, fingers_[f].release_is_regrasp);
}

Phase GraspController::phase_at(double t) const {
  if (monitor_.lost()) return Phase::kLost;
  for (std::size_t f = 0; f < fingers_.size(); ++f)
    if (!fingers_[f].release_is_regrasp &&
        (fingers_[f].mode == FingerMode::kReleasing || fingers_[f].mode == FingerMode::kWithdrawn))
      return Phase::kBroken;
  for (std::size_t f = 0; f < fingers_.size(); ++f)
    if (fingers_[f].release_is_regrasp && fingers_[f].mode != FingerMode::kGrasping)
      return Phase::kRegrasp;
  if (motion_.turning(t)) return Phase::kTurn;
  if (motion_.lifted()) return motion_.lifting(t) ? Phase::kLift : Phase::kHold;
  if (grasping_) return Phase::kGrasp;
  return Phase::kApproach;
}

}  // namespace

std::unique_ptr<Controller> make_grasp_controller(const ControlConfig& config,
                                                  const model::WorldModel& world,
                                                  ForceMethod* method) {
  return std::make_unique<GraspController>(config, world, method);
}

}  // namespace handsim::control
