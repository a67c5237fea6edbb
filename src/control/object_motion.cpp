#include "handsim/control/object_motion.h"

#include <cmath>

namespace handsim::control {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

Blend min_jerk(double t, double duration) {
  if (t <= 0) return {0, 0, 0};
  if (t >= duration) return {1, 0, 0};
  const double x = t / duration;
  const double x3 = x * x * x;
  return {x3 * (10 - 15 * x + 6 * x * x), x * x * (30 - 60 * x + 30 * x * x) / duration,
          x * (60 - 180 * x + 120 * x * x) / (duration * duration)};
}

ObjectMotion::ObjectMotion(const GraspConfig& grasp, const ObjectBelief& belief, double gravity,
                           double period, const Vector3d& p_start, double yaw_start)
    : grasp_(grasp),
      mass_(belief.mass),
      gravity_(gravity),
      period_(period),
      inertia_B_(belief.inertia),
      p_start_(p_start),
      yaw_start_(yaw_start) {}

void ObjectMotion::lift(double t) { lift_t_ = t; }

void ObjectMotion::turn(double t, double yaw, double duration) {
  turn_base_ += turn_amount_;
  turn_t0_ = t;
  turn_amount_ = yaw;
  turn_duration_ = duration;
}

bool ObjectMotion::follow_sensed_pose(const model::Sensors& s) {
  if (start_frozen_) return false;
  const Matrix3d R = s.q_WO.toRotationMatrix();
  p_start_ = s.p_WO;
  yaw_start_ = std::atan2(R(1, 0), R(0, 0));
  if (lift_t_ >= 0) start_frozen_ = true;
  return true;
}

ObjectTarget ObjectMotion::target(double t, const model::Sensors& s, bool integrate) {
  const Blend b = lift_t_ >= 0 ? min_jerk(t - lift_t_, grasp_.lift_duration) : Blend{0, 0, 0};
  const Vector3d dp = grasp_.target_position_W - p_start_;
  const Vector3d p_d = p_start_ + b.s * dp, v_d = b.ds * dp, a_d = b.dds * dp;
  const double dyaw = grasp_.target_yaw - grasp_.turns_total - yaw_start_;
  const Blend turn = turn_t0_ >= 0 ? min_jerk(t - turn_t0_, turn_duration_) : Blend{0, 0, 0};
  const double yaw_d = yaw_start_ + b.s * dyaw + turn_base_ + turn.s * turn_amount_;
  if (lift_t_ >= 0 && grasp_.ki > 0 && integrate) {
    const double cap = kIntegralShare * std::abs(gravity_) / grasp_.ki;
    integral_ = (integral_ + period_ * (p_d - s.p_WO)).cwiseMax(-cap).cwiseMin(cap);
  }
  const Vector3d w_d = Vector3d::UnitZ() * (b.ds * dyaw + turn.ds * turn_amount_),
                 dw_d = Vector3d::UnitZ() * (b.dds * dyaw + turn.dds * turn_amount_);
  ObjectTarget target;
  target.p_d = p_d;
  target.q_d = Quaterniond(Eigen::AngleAxisd(yaw_d, Vector3d::UnitZ()));
  target.R = s.q_WO.toRotationMatrix();
  const Matrix3d& R = target.R;
  const Eigen::AngleAxisd err(target.q_d.toRotationMatrix() * R.transpose());
  const Vector3d e_R = err.angle() * err.axis();
  const Matrix3d I_W = R * inertia_B_ * R.transpose();
  target.Q.head<3>() = mass_ * (a_d + grasp_.kv * (v_d - s.v_WO) + grasp_.kp * (p_d - s.p_WO) +
                                grasp_.ki * integral_) +
                       mass_ * gravity_ * Vector3d::UnitZ();
  target.Q.tail<3>() =
      I_W * (dw_d + grasp_.kw * (w_d - s.w_WO) + grasp_.kr * e_R) + s.w_WO.cross(I_W * s.w_WO);
  return target;
}

}  // namespace handsim::control
