// The object's planned motion and the wrench that follows it, every control period:
//   Q_f = M (a_d + kv (v_d - v) + kp (p_d - p) + ki int(p_d - p) + g e_z)  [N]
//   Q_m = I_W (dw_d + kw (w_d - w) + kr e_R) + w x I_W w                   [N m]
// with (p_d, R_d) a minimum-jerk path from the pose at `lift` to the target (the lift
// turning the object by what the turn events leave of the target yaw), then each turn
// event's minimum-jerk turn about the vertical; e_R the rotation vector of R_d R^T, I_W
// the object's inertia in world axes, M and I from the controller's belief. The integral
// runs from the lift on, its acceleration capped at kIntegralShare x gravity. Until the
// lift the path starts at the sensed pose; at the lift that start is frozen.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "handsim/control/controller.h"
#include "handsim/gfo/contact.h"
#include "handsim/model/sensors.h"

namespace handsim::control {

// Minimum-jerk blend s(tau), tau = t / duration in [0, 1], with its first two time
// derivatives: 0 before, 1 after.
struct Blend {
  double s, ds, dds;
};
Blend min_jerk(double t, double duration);

// The object's desired pose at t and the wrench Q the fingers must apply to follow it.
struct ObjectTarget {
  Eigen::Vector3d p_d;
  Eigen::Quaterniond q_d;
  Eigen::Matrix3d R;  // the object's sensed orientation
  gfo::Vector6d Q;
};

class ObjectMotion {
 public:
  // `p_start`, `yaw_start`: the pose the path starts from until the sensors say more.
  ObjectMotion(const GraspConfig& grasp, const ObjectBelief& belief, double gravity, double period,
               const Eigen::Vector3d& p_start, double yaw_start);
  void lift(double t);
  // A turn event: the turn before it has ended (the loader checks).
  void turn(double t, double yaw, double duration);
  // The path's start follows the sensed pose until the lift; false once it is frozen.
  bool follow_sensed_pose(const model::Sensors& s);
  // The target at t for the sensed state; `integrate`: the position error accumulates
  // this period (not once the grasp is lost).
  ObjectTarget target(double t, const model::Sensors& s, bool integrate);

  const Eigen::Vector3d& p_start() const { return p_start_; }
  double yaw_start() const { return yaw_start_; }
  bool lifted() const { return lift_t_ >= 0; }
  bool lifting(double t) const { return lifted() && t - lift_t_ < grasp_.lift_duration; }
  bool turning(double t) const { return turn_t0_ >= 0 && t - turn_t0_ < turn_duration_; }

 private:
  GraspConfig grasp_;
  double mass_, gravity_, period_;
  Eigen::Matrix3d inertia_B_;
  Eigen::Vector3d p_start_;
  double yaw_start_;
  bool start_frozen_ = false;
  double lift_t_ = -1;
  // The turn events: the sum of those before the current one (rad), and the current one.
  double turn_base_ = 0, turn_t0_ = -1, turn_amount_ = 0, turn_duration_ = 1;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();  // m s: of the position error
};

}  // namespace handsim::control
