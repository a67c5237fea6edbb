#include "handsim/control/finger_command.h"

#include <Eigen/LU>

#include "handsim/model/tolerances.h"

namespace handsim::control {

using Eigen::Matrix3d;
using Eigen::Vector3d;

void force_command(const model::FingerKinematics& kin, const model::FingerSensors& fs,
                   const model::Sensors& s, const Vector3d& F_d,
                   const model::JointVector& gravity_q, const model::JointVector& posture_q,
                   double force_gain, FingerCommand& cmd) {
  const int n = kin.dof();
  const Vector3d F_cmd = F_d + force_gain * (F_d - (fs.in_contact ? fs.force_W : F_d));
  const model::PointJacobian J =
      fs.in_contact ? kin.jacobian_at(fs.q, fs.contact_point_W) : kin.tip_jacobian(fs.q);
  cmd.tau_ff = J.transpose() * F_cmd + gravity_q;
  cmd.kp = 0;
  cmd.q_ref = fs.q;
  // Damp relative to the object: a finger in contact moves with its contact point, and
  // plain joint damping would eat part of the force it must apply.
  const Vector3d v_point = fs.in_contact
                               ? Vector3d(s.v_WO + s.w_WO.cross(fs.contact_point_W - s.p_WO))
                               : Vector3d::Zero();
  const Eigen::FullPivLU<Matrix3d> jjt(n > 3 ? Matrix3d(J * J.transpose()) : Matrix3d::Zero());
  if (n == 3) {
    // Square: solved as it is (J J^T would square its condition number).
    const Eigen::FullPivLU<Matrix3d> lu(J);
    cmd.qd_ref = lu.isInvertible() ? model::JointVector(lu.solve(v_point))
                                   : model::JointVector(model::JointVector::Zero(n));
  } else if (n > 3 && jjt.isInvertible()) {
    // The rates toward the posture, projected onto those that do not move the contact
    // point (N = I - J^T (J J^T)^-1 J), join the rates that follow it: they push nothing
    // at the contact, and the damping the servo solves stably carries them.
    model::JointVector toward = kPostureRate * (posture_q - fs.q);
    if (fs.in_contact) {
      // grad c = (d tip / dq - d anchor / dq)^T n / |d|: the anchor and the tip are both
      // points of the last link, and |d| does not change as it turns.
      const int last = n - 1;
      const Vector3d anchor =
          kin.link_pose(fs.q, last) * kin.model().joints[static_cast<std::size_t>(last)].anchor;
      const Vector3d d = kin.tip_W(fs.q) - anchor;
      const double c = d.normalized().dot(fs.normal_W);
      if (d.norm() > model::kLengthTolerance && c < kLeanCos) {
        const model::PointJacobian dd = kin.tip_jacobian(fs.q) - kin.jacobian_at(fs.q, anchor);
        toward += kClearanceRate * (kLeanCos - c) * (dd.transpose() * fs.normal_W) / d.norm();
      }
    }
    cmd.qd_ref =
        J.transpose() * jjt.solve(v_point) + (toward - J.transpose() * jjt.solve(J * toward));
  } else {  // fewer than three joints, or a redundant finger at a singular pose
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, model::kMaxJointsPerFinger,
                        model::kMaxJointsPerFinger>
        jtj = J.transpose() * J;
    const Eigen::FullPivLU<decltype(jtj)::PlainObject> lu(jtj);
    cmd.qd_ref = lu.isInvertible() ? model::JointVector(lu.solve(J.transpose() * v_point))
                                   : model::JointVector(model::JointVector::Zero(n));
  }
  cmd.has_desired_force = true;
  cmd.desired_force_W = F_d;
}

void position_command(const model::JointVector& gravity_q, const model::JointVector& q_ref,
                      const model::JointVector& qd_ref, double kp, FingerCommand& cmd) {
  cmd.tau_ff = gravity_q;
  cmd.kp = kp;
  cmd.q_ref = q_ref;
  cmd.qd_ref = qd_ref;
}

void closing_command(const model::FingerKinematics& kin, const model::FingerSensors& fs,
                     const model::JointVector& gravity_q, const Vector3d& v_tip_W,
                     FingerCommand& cmd) {
  cmd.tau_ff = gravity_q;
  cmd.kp = 0;
  cmd.q_ref = fs.q;
  cmd.qd_ref = kin.rates_for(fs.q, v_tip_W);
}

}  // namespace handsim::control
