#include "handsim/control/finger_command.h"

#include <algorithm>

#include <Eigen/LU>

#include "handsim/model/tolerances.h"

namespace handsim::control {

using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {
// The last link's joint anchor and the tip's centre: both points of the last link.
Vector3d last_anchor(const model::FingerKinematics& kin, const model::JointVector& q) {
  const int last = kin.dof() - 1;
  return kin.link_pose(q, last) * kin.model().joints[static_cast<std::size_t>(last)].anchor;
}
// Joint rates in priority order: the contact point's velocity v_point (J qd = v_point);
// then each joint within kLimitMargin of a limit at its rate from limit_rates() (`limits`,
// non-zero for those), a task of its own so that nothing below pushes it on into the
// limit (a joint held at its limit takes part of the torque meant for the contact); then
// `toward`, projected onto the rates that leave both still. Without the limits' rows
// where they and J are not independent.
model::JointVector limited_rates(const model::PointJacobian& J, const Vector3d& v_point,
                                 const model::JointVector& limits,
                                 const model::JointVector& toward) {
  constexpr int kMax = model::kMaxJointsPerFinger;
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMax, kMax>;
  using Goal = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMax, 1>;
  const int n = static_cast<int>(J.cols());
  int m = 3;
  for (int k = 0; k < n; ++k) m += limits(k) != 0 && m < n;
  Rows A = Rows::Zero(m, n);
  Goal b(m);
  A.topRows<3>() = J;
  b.head<3>() = v_point;
  for (int k = 0, row = 3; k < n && row < m; ++k)
    if (limits(k) != 0) {
      A(row, k) = 1;
      b(row++) = limits(k);
    }
  Eigen::FullPivLU<Rows> aat(Rows(A * A.transpose()));
  if (!aat.isInvertible()) {  // J alone: force_command() has checked it
    A = J;
    b = v_point;
    aat.compute(Rows(A * A.transpose()));
  }
  const Goal w = aat.solve(Goal(b - A * toward));
  model::JointVector qd = toward;
  qd += A.transpose() * w;
  return qd;
}

}  // namespace

double lean_cos(const model::FingerKinematics& kin, const model::JointVector& q,
                const Vector3d& inward_W) {
  const Vector3d d = kin.tip_W(q) - last_anchor(kin, q);
  return d.norm() > model::kLengthTolerance ? d.normalized().dot(inward_W) : 1.0;
}

model::JointVector lean_rates(const model::FingerKinematics& kin, const model::JointVector& q,
                              const Vector3d& inward_W, double scale) {
  // grad c = (d tip / dq - d anchor / dq)^T n / |d|: the anchor and the tip are both
  // points of the last link, and |d| does not change as it turns.
  const Vector3d anchor = last_anchor(kin, q);
  const double length = (kin.tip_W(q) - anchor).norm();
  model::JointVector grad = model::JointVector::Zero(kin.dof());
  if (length <= model::kLengthTolerance) return grad;
  const model::PointJacobian dd = kin.tip_jacobian(q) - kin.jacobian_at(q, anchor);
  grad += scale * (dd.transpose() * inward_W) / length;
  return grad;
}

model::JointVector gap_rates(const model::FingerKinematics& kin, const model::JointVector& q,
                             const model::LinkClearance& gap) {
  model::JointVector rates = model::JointVector::Zero(kin.dof());
  if (!(gap.gap < kLinkMargin) || gap.link < 0) return rates;
  rates += kin.jacobian_at(q, gap.point_W, gap.link).transpose() * gap.away_W;  // m/rad
  const double g2 = rates.squaredNorm();  // the gap's gradient, squared
  if (g2 <= model::kLengthRounding) return model::JointVector::Zero(kin.dof());
  rates *= kClearanceRate * (kLinkMargin - gap.gap) / g2;
  return rates;
}

model::JointVector limit_rates(const model::FingerKinematics& kin, const model::JointVector& q) {
  model::JointVector rates = model::JointVector::Zero(kin.dof());
  for (int k = 0; k < kin.dof(); ++k) {
    const model::JointModel& j = kin.model().joints[static_cast<std::size_t>(k)];
    const double margin = std::min(kLimitMargin, 0.5 * (j.upper - j.lower));
    if (q(k) - j.lower < margin) rates(k) += kClearanceRate * (margin - (q(k) - j.lower));
    if (j.upper - q(k) < margin) rates(k) -= kClearanceRate * (margin - (j.upper - q(k)));
  }
  return rates;
}

void force_command(const model::FingerKinematics& kin, const model::FingerSensors& fs,
                   const model::Sensors& s, const Vector3d& F_d,
                   const model::JointVector& gravity_q, const model::JointVector& posture_q,
                   const model::LinkClearance& gap, double force_gain, FingerCommand& cmd) {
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
    // Clearance first: the posture's pull fades out below the margin (kPostureFade).
    const double pull = std::clamp((gap.gap - kLinkMargin + kPostureFade) / kPostureFade, 0.0, 1.0);
    model::JointVector toward = kPostureRate * pull * (posture_q - fs.q);
    if (fs.in_contact) {
      const double c = lean_cos(kin, fs.q, fs.normal_W);
      if (c < kLeanCos)
        toward += lean_rates(kin, fs.q, fs.normal_W, kClearanceRate * (kLeanCos - c));
    }
    toward += gap_rates(kin, fs.q, gap);
    // With no joint near a limit, limited_rates() would give the same rates, rounded
    // another way: this is the form the behaviour lock holds.
    const model::JointVector limits = limit_rates(kin, fs.q);
    if ((limits.array() == 0).all())
      cmd.qd_ref =
          J.transpose() * jjt.solve(v_point) + (toward - J.transpose() * jjt.solve(J * toward));
    else
      cmd.qd_ref = limited_rates(J, v_point, limits, toward);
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
