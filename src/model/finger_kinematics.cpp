#include "handsim/model/finger_kinematics.h"

#include <algorithm>

#include <Eigen/LU>

namespace handsim::model {

FingerKinematics::FingerKinematics(const FingerModel& model) : model_(model) {
  for (auto& j : model_.joints) j.axis.normalize();
  base_ = Eigen::Translation3d(model_.base_W) * Eigen::AngleAxisd(model_.yaw, Vector3::UnitZ());
}

// Product of exponentials: joint j rotates everything after it about its axis through its
// anchor (both given at zero angles), so link k's pose is the product of the first k+1.
Eigen::Isometry3d FingerKinematics::link_pose(const JointVector& q, int k) const {
  Eigen::Isometry3d T = base_;
  for (int j = 0; j <= k; ++j) {
    const JointModel& jm = model_.joints[j];
    T = T * Eigen::Translation3d(jm.anchor) * Eigen::AngleAxisd(q(j), jm.axis) *
        Eigen::Translation3d(-jm.anchor);
  }
  return T;
}

Vector3 FingerKinematics::tip_W(const JointVector& q) const {
  return link_pose(q, dof() - 1) * model_.tip_F;
}

namespace {
// Jacobian of a point fixed to link k: column j <= k is w_j x (p - a_j), columns after k
// are zero.
PointJacobian point_jacobian(const FingerKinematics& kin, const JointVector& q, int k,
                             const Vector3& p_W) {
  PointJacobian J = PointJacobian::Zero(3, kin.dof());
  for (int j = 0; j <= k; ++j) {
    // Joint j's axis and anchor move with the links before it.
    const Eigen::Isometry3d before = kin.link_pose(q, j - 1);  // j = 0: the base
    const JointModel& jm = kin.model().joints[j];
    const Vector3 w = before.linear() * jm.axis;
    const Vector3 a = before * jm.anchor;
    J.col(j) = w.cross(p_W - a);
  }
  return J;
}
}  // namespace

PointJacobian FingerKinematics::tip_jacobian(const JointVector& q) const {
  return point_jacobian(*this, q, dof() - 1, tip_W(q));
}

PointJacobian FingerKinematics::jacobian_at(const JointVector& q, const Vector3& p_W) const {
  return point_jacobian(*this, q, dof() - 1, p_W);
}

PointJacobian FingerKinematics::jacobian_at(const JointVector& q, const Vector3& p_W, int k) const {
  return point_jacobian(*this, q, k, p_W);
}

JointVector FingerKinematics::gravity_torques(const JointVector& q, double g) const {
  JointVector tau = JointVector::Zero(dof());
  for (int k = 0; k < dof(); ++k) {
    const LinkModel& l = model_.links[k];
    const Eigen::Isometry3d T = link_pose(q, k);
    const Vector3 up_force(0, 0, l.mass * g);  // what must hold link k up
    tau += point_jacobian(*this, q, k, T * l.centre_of_mass()).transpose() * up_force;
  }
  const Vector3 tip_force(0, 0, model_.tip_mass * g);
  tau += tip_jacobian(q).transpose() * tip_force;
  return tau;
}

namespace {
// m^2: damping of the least-squares steps and rates, keeping them bounded near singular
// poses (a stretched finger).
constexpr double kDamping2 = 1e-6;

JointVector damped_solve(const PointJacobian& J, const Vector3& v) {
  return J.transpose() * (J * J.transpose() + kDamping2 * Matrix3::Identity()).inverse() * v;
}
}  // namespace

JointVector FingerKinematics::rates_for(const JointVector& q, const Vector3& v_W) const {
  return damped_solve(tip_jacobian(q), v_W);
}

bool FingerKinematics::inverse(const Vector3& target_W, const JointVector& q_start, JointVector& q,
                               double tolerance) const {
  constexpr int kMaxSteps = 200;
  q = q_start;
  for (int step = 0; step < kMaxSteps; ++step) {
    const Vector3 e = target_W - tip_W(q);
    if (e.norm() < tolerance) return true;
    q += damped_solve(tip_jacobian(q), e);
    for (int j = 0; j < dof(); ++j)
      q(j) = std::clamp(q(j), model_.joints[j].lower, model_.joints[j].upper);
  }
  return (target_W - tip_W(q)).norm() < tolerance;
}

}  // namespace handsim::model
