// The controller interface the scenario runner calls once per control period, the
// settings and scripted events it receives, and the controllers: `hold` (every finger
// holds its pose), `press` (a finger pushes the object with a commanded force through
// J^T F, the others hold) and `grasp` (the screwing task's hybrid position/force
// controller, grasp_controller.cpp).
#pragma once

#include <array>
#include <memory>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "handsim/gfo/contact.h"
#include "handsim/gfo/exact_solver.h"
#include "handsim/gfo/sigma_solver.h"
#include "handsim/model/finger_kinematics.h"
#include "handsim/model/hand_model.h"
#include "handsim/model/sensors.h"

namespace handsim::control {

// The words of the scenario files and the log for each enum below, indexed by its value:
// parsed once at load, written back by to_string().
enum class ControllerKind { kHold, kPress, kGrasp };
inline constexpr std::array<const char*, 3> kControllerNames = {"hold", "press", "grasp"};

// press and release drive the press controller; grasp, lift, break, turn and regrasp
// the grasp controller. push is a disturbance the world applies to the object:
// controllers never receive it, and see it only through their sensors.
enum class Event { kPress, kRelease, kGrasp, kLift, kBreak, kPush, kTurn, kRegrasp };
inline constexpr std::array<const char*, 8> kEventNames = {"press", "release", "grasp", "lift",
                                                           "break", "push",    "turn",  "regrasp"};
// Whether an event names a finger (press, release, break, regrasp) or concerns the whole
// hand.
constexpr bool event_has_finger(Event e) {
  return e == Event::kPress || e == Event::kRelease || e == Event::kBreak || e == Event::kRegrasp;
}

// What the controller is doing, for the log and the colour of the frames' time bar.
// kLost: the contacts left cannot hold the object (ControlOutput::grasp_lost()).
enum class Phase { kHold, kPress, kApproach, kGrasp, kLift, kBroken, kLost, kTurn, kRegrasp };
inline constexpr std::array<const char*, 9> kPhaseNames = {
    "hold", "press", "approach", "grasp", "lift", "broken", "lost", "turn", "regrasp"};

inline const char* to_string(ControllerKind k) { return kControllerNames[static_cast<int>(k)]; }
inline const char* to_string(Event e) { return kEventNames[static_cast<int>(e)]; }
inline const char* to_string(Phase p) { return kPhaseNames[static_cast<int>(p)]; }

// A scripted event: at `time`, `event` happens (to `finger`, 0-based, where it applies).
struct TimelineEvent {
  double time = 0;  // s
  Event event = Event::kGrasp;
  int finger = -1;  // -1 where the event concerns the whole hand
  // push: `force` (world axes, N) at `point` (object frame, m) for `duration` s.
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d point_O = Eigen::Vector3d::Zero();
  double duration = 0.1;
  // turn: the object's desired yaw changes by `yaw` (rad, about the vertical) along a
  // minimum-jerk path of `duration` s, the fingers holding it.
  double yaw = 0;
};

// Finger gaiting: turns of the object, each followed by a regrasp of every finger, one
// at a time, planned by plan_gait() (gait_planner.h) from GraspConfig::target_yaw.
struct GaitConfig {
  bool plan = false;           // plan the turn and regrasp events when the scene loads
  double max_step = M_PI / 8;  // rad: the largest turn made on one grasp
  double turn_duration = 1.0;  // s: each turn's minimum-jerk path
  // s: a regrasping finger's move from the face it left to its new contact's pre-grasp
  // point (out along the old normal, around the object, in along the new one).
  double move_duration = 0.45;
  double settle = 0.15;  // s: after each turn and each regrasp, before the next event
};

// Which solver distributes the wrench over the contacts (GraspConfig::solver).
//   sigma        the paper's sigma method alone (planning mu, then the full mu);
//   exact        the exact solver every period;
//   sigma_exact  the sigma method, and the exact solver in a period where it does not
//                converge within max_iterations.
enum class SolverPolicy { kSigma, kExact, kSigmaExact };
inline constexpr std::array<const char*, 3> kSolverPolicyNames = {"sigma", "exact", "sigma_exact"};
// Which solver produced a period's forces (ControlOutput::solver).
// kUser: a ForceMethod of the caller's.
enum class ForcesFrom { kNone, kSigma, kExact, kUser };
inline constexpr std::array<const char*, 4> kForcesFromNames = {"", "sigma", "exact", "user"};
inline const char* to_string(SolverPolicy p) { return kSolverPolicyNames[static_cast<int>(p)]; }
inline const char* to_string(ForcesFrom f) { return kForcesFromNames[static_cast<int>(f)]; }

// What a caller's ForceMethod said (force_distribution.h): forces given, or none.
enum class UserStatus { kGiven, kNotGiven };
inline constexpr std::array<const char*, 2> kUserStatusNames = {"given", "not_given"};
// The last solver's status in a period (ControlOutput::solve_status): none ran, the
// sigma method's, the exact solver's, or a caller's method's. The log's `solve_status`
// column is its word (to_string()): "" for none, else the solver's own.
using SolveWord = std::variant<std::monostate, gfo::SolveStatus, gfo::ExactStatus, UserStatus>;
inline const char* to_string(const SolveWord& word) {
  struct Word {
    const char* operator()(std::monostate) const { return ""; }
    const char* operator()(gfo::SolveStatus s) const { return gfo::to_string(s); }
    const char* operator()(gfo::ExactStatus s) const { return gfo::to_string(s); }
    const char* operator()(UserStatus s) const { return kUserStatusNames[static_cast<int>(s)]; }
  };
  return std::visit(Word{}, word);
}

// Why a grasp was lost (ControlOutput::loss; grasp_monitor.h decides).
enum class LossReason { kNone, kUnreachable, kFewGrasping, kFewTouching, kDegenerate, kInfeasible };
// The log's and summary.json's words, indexed by LossReason.
inline constexpr std::array<const char*, 6> kLossReasonTexts = {
    "",
    "a finger cannot reach its pre-grasp point at the sensed pose",
    "fewer than three fingers grasp the object",
    "fewer than three fingertips touch the object",
    "the contacts left are collinear or coincident",
    "no contact forces within the friction cones hold the object (exact solver)"};
inline const char* to_string(LossReason r) { return kLossReasonTexts[static_cast<int>(r)]; }

// The grasp controller of the screwing task (controller: grasp). Its law, every period:
//   object:  the wrench Q that follows the object's path (object_motion.h);
//   forces:  F_d from the solver (`solver`) on the sensed contacts with friction_margin x
//            mu, ramped in over squeeze_ramp after first contact, out over break_ramp;
//   fingers: tau = J_c^T (F_d + Kf (F_d - F_meas)) + g(q)                        [N m]
//            with J_c the Jacobian at the contact point and g(q) gravity compensation;
//            out of contact a joint PD (joint_kp, joint_kd) to inverse-kinematics targets,
//            along a minimum-jerk straight line from the start to the pre-grasp point;
//            closing in, the joint rates of close_speed along the face's inward normal.
// A contact chosen in the scene (GraspConfig::contacts).
struct ContactChoice {
  int finger = -1;  // 0-based
  // m, object frame: a point of the surface (the loader allows kOnSurface off it; the
  // controller grasps at the surface point nearest it).
  Eigen::Vector3d point_O = Eigen::Vector3d::Zero();
};

struct GraspConfig {
  double clearance = 0.01;  // m: fingertip surface off its face before the grasp
  // s: each fingertip moves from where it starts to its pre-grasp point along a straight
  // line in this time (minimum jerk); 0 steps the joint targets there at once.
  double approach_duration = 0.3;
  double close_speed = 0.1;   // m/s: a fingertip closes in along the face normal
  double close_force = 0.1;   // N: along the normal at first contact, then ramped
  double squeeze_ramp = 0.1;  // s: from first contact to the solver's forces
  Eigen::Vector3d target_position_W = Eigen::Vector3d(0, 0, 0.08);
  double target_yaw = M_PI / 8;  // rad, about z
  double lift_duration = 1.5;    // s: minimum-jerk path from the pose at `lift`
  double kp = 400, kv = 40;      // 1/s^2, 1/s: object position loop
  // 1/s^3: its integral, from the lift on, so that a wrong model mass leaves no lasting
  // error; its acceleration is capped at kIntegralShare x gravity (anti-windup).
  double ki = 0;
  double kr = 400, kw = 40;  // 1/s^2, 1/s: object orientation loop
  // Kf: F_cmd = F_d + Kf (F_d - F_meas). Off by default: in this simulator J^T F_d alone
  // tracks the forces as well, and feedback doubles the error of a noisy force sensor
  // (docs/robustness.md).
  double force_gain = 0;
  double break_ramp = 0.05;  // s: the broken finger's force ramps out (0: at once)
  double withdraw = 0.02;    // m: then it backs off this far along the face normal
  // The solver plans with friction_margin x mu: forces it accepts right at the cone's edge
  // would leave the contacts no room for force-tracking error.
  double friction_margin = 0.8;
  double alpha = 0.95;  // sigma method
  double dead_band = 0.7;
  int max_iterations = 2000;
  bool warm_start = true;  // false: weights re-initialised every period
  SolverPolicy solver = SolverPolicy::kSigmaExact;
  // N: the exact solver plans every normal force at least this large, so that no contact
  // is planned to go slack (ForceDistribution, force_distribution.h).
  double min_normal_force = 0.1;
  // N: the same floor for the sigma method's forces (0: the paper's method as published).
  // A contact a grasp leaves lightly loaded (one whose opposite finger is regrasping)
  // otherwise tracks its force as a large fraction of itself and slides.
  double sigma_min_normal_force = 0;
  // The first grasp's contacts chosen by hand, at most one per finger. A finger without
  // one grasps where grasp_point() says (auto); a regrasp chooses its own
  // (regrasp_contact()).
  std::vector<ContactChoice> contacts;
  GaitConfig gait;
  // rad: the sum of the timeline's turn events (the loader's): the lift turns the object
  // by the rest of target_yaw.
  double turns_total = 0;
};

// What the controller believes about the object: by default the truth (the scene's
// object), set apart from it to study a wrong model. A mass of 0 (a config made in code
// without one) stands for the truth in all three.
struct ObjectBelief {
  double mass = 0;                                    // kg
  double friction = 1;                                // Coulomb coefficient at the fingertips
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // kg m^2, about the centre, object axes
};
// The belief that is the truth for `object`: its mass, friction and inertia
// (model::object_inertia()).
ObjectBelief true_object_model(const model::ObjectModel& object);

// The share of gravity the object loop's integral may add or take away: enough for a
// model mass half the truth's, or half again as large.
inline constexpr double kIntegralShare = 0.5;

struct ControlConfig {
  double period = 0.01;  // s, a whole number of physics steps
  ControllerKind controller = ControllerKind::kHold;
  double joint_kp = 0.5;    // N m/rad, joint position servo
  double joint_kd = 0.005;  // N m s/rad, joint damping (also while pressing)
  // press: from its `press` event, a finger pushes the object with this force (world, N),
  // ramped in over `force_ramp` s; `release` ramps it out and the finger holds again.
  Eigen::Vector3d press_force_W = Eigen::Vector3d::Zero();
  double force_ramp = 0.1;  // s
  GraspConfig grasp;
  ObjectBelief model;  // the grasp controller's; the loader fills in the truth by default
};

// What a controller returns for one period, per finger: held over the period, while the
// finger servo (sim::World::set_servo()) closes the joint loop at every physics step. The
// joint vectors have one entry per joint of the finger; a controller fills all three.
struct FingerCommand {
  model::JointVector tau_ff;  // feed-forward torques, N m (one per joint)
  model::JointVector q_ref;   // joint reference, rad
  model::JointVector qd_ref;  // rad/s: damping acts on qd - qd_ref
  double kp = 0;              // N m/rad on q_ref - q (0 while force-controlled)
  double kd = 0;              // N m s/rad on qd_ref - qd
  bool has_desired_force = false;
  Eigen::Vector3d desired_force_W = Eigen::Vector3d::Zero();  // on the object, N
  double sigma = 0;                                           // the grasp-force weight, 0 if none
};

struct ControlOutput {
  Phase phase = Phase::kHold;
  bool has_desired_pose = false;
  Eigen::Vector3d p_des_W = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_des_W = Eigen::Quaterniond::Identity();
  int iterations = 0;        // sigma-method evaluations this period
  int exact_iterations = 0;  // exact-solver interior-point iterations this period
  SolveWord solve_status;    // the last solver's status this period; none if none ran
  ForcesFrom forces_from = ForcesFrom::kNone;  // kNone: no solve, or the last forces held
  double solve_us = 0;  // time of the grasp-force solve (timing: not deterministic)
  // Once set, for the rest of the run: the contacts left cannot hold the object (fewer
  // than three fingers grasp it, or their grasp is degenerate or infeasible), and why.
  LossReason loss = LossReason::kNone;
  bool grasp_lost() const { return loss != LossReason::kNone; }
  // The period's commanded forces on the object checked, whoever gave them (sigma, exact,
  // a user's method, or the last forces held): `checked` when a grasp's forces were
  // commanded to fingers touching the object, and no finger was squeezing in.
  struct ForceCheck {
    bool checked = false;
    double residual_force = 0;   // N: |sum F - Q's force| against the planned wrench Q
    double residual_moment = 0;  // N m: |sum (p - p_O) x F - Q's moment|
    double cone_excess = 0;      // N: the worst contact's |f_t| - mu f_n at the true mu; 0 inside
    int torque_limited = 0;      // fingers whose commanded torque exceeds a joint's limit
  } force_check;
  std::vector<FingerCommand> fingers;
};

class Controller {
 public:
  virtual ~Controller() = default;
  // A timeline event, delivered before update() of the period in which it falls.
  virtual void on_event(const TimelineEvent& event) = 0;
  // Once per control period at time t, with the sensors averaged over the period that
  // just ended; fills `out` (already sized). Must not allocate.
  virtual void update(double t, const model::Sensors& sensors, ControlOutput& out) = 0;
};

// What a grasp-force method is asked each period the grasp controller distributes the
// wrench: the contacts of the solve, at the planning friction (friction_margin x mu),
// the wrench they must apply, and what the method gave the same fingers last period.
struct ForceQuery {
  gfo::GraspProblem problem;     // point contacts, positions relative to the object's centre
  std::span<const int> fingers;  // the finger of each contact, 0-based
  // Per contact: the method's force for that finger in the period before, NaN where it
  // gave that finger none (a contact just made).
  std::span<const Eigen::Vector3d> previous;
};

// A grasp-force method of the caller's, in place of the grasp controller's solver
// (GraspConfig::solver); everything else in the controller stays. Called once per period
// with contacts to solve, twice while a regrasped finger's force ramps in (once with every
// contact for the force it ramps to, once without it for the others' share).
class ForceMethod {
 public:
  virtual ~ForceMethod() = default;
  // Writes one force per contact (world axes, N, on the object). False, or a force that
  // is not finite: no forces this period, and the fingers hold their last ones, as after
  // a solve that failed.
  virtual bool forces(const ForceQuery& query, std::span<Eigen::Vector3d> out) = 0;
};

// The controller of config.controller. `method`, when given, must outlive the controller;
// only the grasp controller uses it.
std::unique_ptr<Controller> make_controller(const ControlConfig& config,
                                            const model::WorldModel& world,
                                            ForceMethod* method = nullptr);

}  // namespace handsim::control
