// Finger commands on a finger built in code (tests/support/paper_hand.h): the force law's
// torques, the damping that follows the contact point, and a redundant finger's
// null-space rates that leave the contact point still.
#include <gtest/gtest.h>

#include "handsim/control/finger_command.h"
#include "paper_hand.h"

namespace handsim::control {
namespace {

using Eigen::Vector3d;

// The finger at its initial joints, touching at its tip's surface point along -x, the
// object at the origin moving at v and turning at w.
struct Touch {
  model::FingerModel fm;
  model::FingerKinematics kin;
  model::FingerSensors fs;
  model::Sensors s;
  explicit Touch(bool redundant) : fm(testing::paper_finger(0, redundant)), kin(fm) {
    fs.q = fm.initial_joints;
    fs.in_contact = true;
    fs.contact_point_W = kin.tip_W(fs.q) + Vector3d(-fm.tip_radius, 0, 0);
    fs.normal_W = Vector3d(1, 0, 0);
    fs.force_W = Vector3d(0.05, 0, 0.3);  // measured, on the object
    s.v_WO = Vector3d(0.01, -0.02, 0.03);
    s.w_WO = Vector3d(0.1, 0.2, -0.3);
  }
  Vector3d point_velocity() const { return s.v_WO + s.w_WO.cross(fs.contact_point_W - s.p_WO); }
};

TEST(FingerCommand, ForceControlIsJacobianTransposeOfTheForceWithFeedback) {
  Touch t(false);
  const Vector3d F_d(0.2, 0.05, 0.4);
  const model::JointVector g = t.kin.gravity_torques(t.fs.q, 9.81);
  for (double gain : {0.0, 0.3}) {
    FingerCommand cmd;
    force_command(t.kin, t.fs, t.s, F_d, g, t.fs.q, {}, gain, cmd);
    const Vector3d F_cmd = F_d + gain * (F_d - t.fs.force_W);
    const model::PointJacobian J = t.kin.jacobian_at(t.fs.q, t.fs.contact_point_W);
    EXPECT_LT((cmd.tau_ff - (J.transpose() * F_cmd + g)).norm(), 1e-15) << gain;
    EXPECT_EQ(cmd.kp, 0);
    EXPECT_TRUE(cmd.has_desired_force);
    EXPECT_EQ(cmd.desired_force_W, F_d);
    // The damping follows the contact point: J qd_ref is its velocity.
    EXPECT_LT((J * cmd.qd_ref - t.point_velocity()).norm(), 1e-12);
  }
}

// Four joints for three coordinates: the rates back to the posture move the joints but
// not the contact point.
TEST(FingerCommand, ARedundantFingersPostureRatesLeaveTheContactPointStill) {
  Touch t(true);
  ASSERT_EQ(t.kin.dof(), 4);
  model::JointVector posture = t.fs.q;
  posture(3) += 0.2;
  posture(2) -= 0.1;
  FingerCommand still, moving;
  const model::JointVector g = t.kin.gravity_torques(t.fs.q, 9.81);
  force_command(t.kin, t.fs, t.s, Vector3d(0.3, 0, 0.2), g, t.fs.q, {}, 0, still);
  force_command(t.kin, t.fs, t.s, Vector3d(0.3, 0, 0.2), g, posture, {}, 0, moving);
  const model::PointJacobian J = t.kin.jacobian_at(t.fs.q, t.fs.contact_point_W);
  EXPECT_LT((J * still.qd_ref - t.point_velocity()).norm(), 1e-12);
  EXPECT_LT((J * moving.qd_ref - t.point_velocity()).norm(), 1e-12);
  const model::JointVector null_rates = moving.qd_ref - still.qd_ref;
  EXPECT_GT(null_rates.norm(), 0.1 * kPostureRate * 0.1);  // it does move the joints
  EXPECT_LT((J * null_rates).norm(), 1e-12);
  // Toward the posture: positive along (posture - q).
  EXPECT_GT(null_rates.dot(posture - t.fs.q), 0);
}

// c = u . n, u from the last joint's anchor to the tip's centre (finger_command.h),
// computed here on its own.
double expected_lean_cos(const model::FingerKinematics& kin, const model::JointVector& q,
                         const Vector3d& n) {
  const int last = kin.dof() - 1;
  const Vector3d anchor = kin.link_pose(q, last) * kin.model().joints[last].anchor;
  return (kin.tip_W(q) - anchor).normalized().dot(n);
}

// A redundant finger whose last link leans toward the object (c below kLeanCos) gets
// null-space rates that raise c, at kClearanceRate x (kLeanCos - c) along its gradient
// (checked against c's finite differences), and still leave the contact point still; one
// that stands behind its tip gets none beyond its posture's.
TEST(FingerCommand, ARedundantFingersLastLinkTurnsIntoTheContactWhereItLeans) {
  Touch t(true);
  const int last = t.kin.dof() - 1;
  const Vector3d anchor = t.kin.link_pose(t.fs.q, last) * t.fm.joints[last].anchor;
  const Vector3d u = (t.kin.tip_W(t.fs.q) - anchor).normalized();
  const Vector3d across = u.cross(Vector3d::UnitY()).normalized();  // in the finger's plane
  const model::JointVector g = t.kin.gravity_torques(t.fs.q, 9.81);
  const model::PointJacobian J = t.kin.jacobian_at(t.fs.q, t.fs.contact_point_W);
  t.s.v_WO.setZero();
  t.s.w_WO.setZero();
  FingerCommand standing, leaning;
  t.fs.normal_W = u;  // c = 1
  force_command(t.kin, t.fs, t.s, Vector3d(0.3, 0, 0.2), g, t.fs.q, {}, 0, standing);
  EXPECT_LT(standing.qd_ref.norm(), 1e-12) << "at its posture, behind its tip: no motion";
  t.fs.normal_W = (across - 0.2 * u).normalized();  // c = -0.196
  const double c = expected_lean_cos(t.kin, t.fs.q, t.fs.normal_W);
  EXPECT_NEAR(lean_cos(t.kin, t.fs.q, t.fs.normal_W), c, 1e-15);
  ASSERT_LT(c, 0);
  force_command(t.kin, t.fs, t.s, Vector3d(0.3, 0, 0.2), g, t.fs.q, {}, 0, leaning);
  EXPECT_LT((J * leaning.qd_ref).norm(), 1e-12) << "the contact point stays";
  model::JointVector grad(t.kin.dof());
  for (int j = 0; j < t.kin.dof(); ++j) {
    model::JointVector dq = model::JointVector::Zero(t.kin.dof());
    dq(j) = 1e-6;
    grad(j) = (expected_lean_cos(t.kin, t.fs.q + dq, t.fs.normal_W) -
               expected_lean_cos(t.kin, t.fs.q - dq, t.fs.normal_W)) /
              2e-6;
  }
  EXPECT_GT(grad.dot(leaning.qd_ref), 0) << "c rises";
  // The rates are the gradient's part that leaves the contact still, scaled as stated.
  const Eigen::Matrix3d jjt = J * J.transpose();
  const model::JointVector pull = kClearanceRate * (kLeanCos - c) * grad;
  const model::JointVector expected = pull - J.transpose() * jjt.ldlt().solve(J * pull);
  EXPECT_LT((leaning.qd_ref - expected).norm(), 1e-6 * expected.norm());
}

// A ball `gap` off the middle of the redundant finger's third link (radius 6 mm), on the
// outside of the finger's curl, away from its other links.
struct NearBall {
  model::ObjectModel ball;
  NearBall(const Touch& t, double gap) {
    ball.shape = model::ShapeKind::kSphere;
    ball.radius = 0.01;
    const Eigen::Isometry3d X = t.kin.link_pose(t.fs.q, 2);
    const Vector3d middle = X * Vector3d(0.06, 0, 0);
    const Vector3d u = (X * Vector3d(0.07, 0, 0) - X * Vector3d(0.05, 0, 0)).normalized();
    const Vector3d to_tip = t.kin.tip_W(t.fs.q) - middle;
    const Vector3d outward = -(to_tip - to_tip.dot(u) * u).normalized();
    ball.position_W = middle + outward * (0.006 + gap + ball.radius);
  }
  model::LinkClearance at(const Touch& t, const model::JointVector& q) const {
    return model::link_clearance(t.kin, q, model::ObjectGeometry(ball), ball.position_W,
                                 Eigen::Matrix3d::Identity());
  }
};

// Below the margin the gap opens at kClearanceRate x (kLinkMargin - gap): a step of
// h x gap_rates() widens it by h times that, to first order.
TEST(FingerCommand, GapRatesOpenTheGapAtTheStatedRate) {
  Touch t(true);
  const NearBall near(t, 0.001);
  const model::LinkClearance gap = near.at(t, t.fs.q);
  ASSERT_NEAR(gap.gap, 0.001, 1e-12);
  ASSERT_EQ(gap.link, 2);
  const model::JointVector rates = gap_rates(t.kin, t.fs.q, gap);
  const double h = 1e-6;
  const double opened = (near.at(t, t.fs.q + h * rates).gap - gap.gap) / h;
  EXPECT_NEAR(opened, kClearanceRate * (kLinkMargin - gap.gap), 1e-6);
  // None at or beyond the margin.
  EXPECT_EQ(gap_rates(t.kin, t.fs.q, NearBall(t, kLinkMargin).at(t, t.fs.q)).norm(), 0);
}

// Clearance first: the posture's pull is whole at the margin, gone kPostureFade below
// it; the gap's rates join the null space, the contact point still.
TEST(FingerCommand, ALinkNearTheObjectTakesTheNullSpaceFromThePosture) {
  Touch t(true);
  t.s.v_WO.setZero();
  t.s.w_WO.setZero();
  t.fs.normal_W = (t.kin.tip_W(t.fs.q) - t.kin.link_pose(t.fs.q, 3) * t.fm.joints[3].anchor)
                      .normalized();  // standing behind its tip: no lean
  model::JointVector posture = t.fs.q;
  posture(3) += 0.2;
  const model::JointVector g = t.kin.gravity_torques(t.fs.q, 9.81);
  const model::PointJacobian J = t.kin.jacobian_at(t.fs.q, t.fs.contact_point_W);
  const auto rates = [&](const model::LinkClearance& gap, const model::JointVector& to) {
    FingerCommand cmd;
    force_command(t.kin, t.fs, t.s, Vector3d(0.3, 0, 0.2), g, to, gap, 0, cmd);
    EXPECT_LT((J * cmd.qd_ref).norm(), 1e-12) << "the contact point stays";
    return model::JointVector(cmd.qd_ref);
  };
  const model::LinkClearance clear = NearBall(t, kLinkMargin).at(t, t.fs.q);
  const model::LinkClearance close = NearBall(t, kLinkMargin - kPostureFade).at(t, t.fs.q);
  const model::LinkClearance half = NearBall(t, kLinkMargin - 0.5 * kPostureFade).at(t, t.fs.q);
  // At the margin: the posture's pull, no gap rates.
  EXPECT_LT((rates(clear, posture) - rates({}, posture)).norm(), 1e-12);
  // kPostureFade below: the posture changes nothing.
  EXPECT_LT((rates(close, posture) - rates(close, t.fs.q)).norm(), 1e-12);
  EXPECT_GT(rates(close, t.fs.q).norm(), 0) << "the gap's own rates";
  // Half way: half the pull.
  const model::JointVector whole = rates({}, posture), none = rates({}, t.fs.q);
  const model::JointVector halfway = rates(half, posture) - rates(half, t.fs.q);
  EXPECT_LT((halfway - 0.5 * (whole - none)).norm(), 1e-9 * whole.norm());
}

// A joint nearer a limit than kLimitMargin is moved back at kClearanceRate x the
// shortfall (limit_rates()), and in the force law that rate is a task below the contact
// point's and above the posture's: a posture that pulls the joint on toward its limit
// moves the other joints, not it.
TEST(FingerCommand, AJointNearItsLimitIsMovedBackBeforeThePostureIsServed) {
  Touch t(true);
  t.s.v_WO.setZero();
  t.s.w_WO.setZero();
  const int n = t.kin.dof();
  const model::JointModel& j = t.fm.joints[3];
  ASSERT_EQ(limit_rates(t.kin, t.fs.q).norm(), 0) << "the fixture's joints are clear";
  model::JointVector q = t.fs.q;
  q(3) = j.lower + 0.04;
  model::JointVector expected = model::JointVector::Zero(n);
  expected(3) = kClearanceRate * (kLimitMargin - 0.04);
  EXPECT_LT((limit_rates(t.kin, q) - expected).norm(), 1e-12);
  q(3) = j.upper - 0.03;
  expected(3) = -kClearanceRate * (kLimitMargin - 0.03);
  EXPECT_LT((limit_rates(t.kin, q) - expected).norm(), 1e-12);
  q(3) = j.upper - kLimitMargin;
  EXPECT_EQ(limit_rates(t.kin, q).norm(), 0);
  // A range narrower than two margins: toward its middle from either side.
  model::FingerModel narrow = t.fm;
  narrow.joints[3].lower = q(3) - 0.02;
  narrow.joints[3].upper = q(3) + 0.06;
  const model::FingerKinematics nk(narrow);
  EXPECT_NEAR(limit_rates(nk, q)(3), kClearanceRate * (0.04 - 0.02), 1e-12);  // margin 0.04
  q(3) = narrow.joints[3].upper - 0.01;
  EXPECT_NEAR(limit_rates(nk, q)(3), -kClearanceRate * (0.04 - 0.01), 1e-12);

  // In the force law: joint 4 near its lower limit, its posture beyond the limit.
  t.fs.q(3) = j.lower + 0.04;
  t.fs.contact_point_W = t.kin.tip_W(t.fs.q) + Vector3d(-t.fm.tip_radius, 0, 0);
  t.fs.normal_W = (t.kin.tip_W(t.fs.q) - t.kin.link_pose(t.fs.q, 3) * t.fm.joints[3].anchor)
                      .normalized();  // standing behind its tip: no lean
  const model::JointVector g = t.kin.gravity_torques(t.fs.q, 9.81);
  const model::PointJacobian J = t.kin.jacobian_at(t.fs.q, t.fs.contact_point_W);
  const double rate = kClearanceRate * (kLimitMargin - 0.04);
  model::JointVector posture = t.fs.q;
  posture(3) -= 0.3;
  posture(1) += 0.1;
  for (const model::JointVector& to : {model::JointVector(t.fs.q), posture}) {
    FingerCommand cmd;
    force_command(t.kin, t.fs, t.s, Vector3d(0.3, 0, 0.2), g, to, {}, 0, cmd);
    EXPECT_LT((J * cmd.qd_ref).norm(), 1e-12) << "the contact point stays";
    EXPECT_NEAR(cmd.qd_ref(3), rate, 1e-12) << "away from the limit, at its rate";
  }
  // Without the posture's pull the rates are the least that do both.
  FingerCommand still;
  force_command(t.kin, t.fs, t.s, Vector3d(0.3, 0, 0.2), g, t.fs.q, {}, 0, still);
  Eigen::Matrix<double, 4, 4> A = Eigen::Matrix<double, 4, 4>::Zero();
  A.topRows<3>() = J;
  A(3, 3) = 1;
  const Eigen::Vector4d least = A.fullPivLu().solve(Eigen::Vector4d(0, 0, 0, rate));
  EXPECT_LT((still.qd_ref - least).norm(), 1e-12);
}

TEST(FingerCommand, PositionAndClosingCommandsCompensateGravity) {
  Touch t(false);
  const model::JointVector g = t.kin.gravity_torques(t.fs.q, 9.81);
  FingerCommand p;
  model::JointVector q_ref = t.fs.q, qd_ref = model::JointVector::Zero(3);
  q_ref(1) += 0.1;
  qd_ref(2) = 0.5;
  position_command(g, q_ref, qd_ref, 0.5, p);
  EXPECT_EQ(p.tau_ff, g);
  EXPECT_EQ(p.kp, 0.5);
  EXPECT_EQ(p.q_ref, q_ref);
  EXPECT_EQ(p.qd_ref, qd_ref);
  FingerCommand c;
  const Vector3d v(-0.1, 0, 0);
  closing_command(t.kin, t.fs, g, v, c);
  EXPECT_EQ(c.tau_ff, g);
  EXPECT_EQ(c.kp, 0);
  EXPECT_EQ(c.qd_ref, t.kin.rates_for(t.fs.q, v));
  // rates_for() is damped least squares: the tip moves at v to a thousandth.
  EXPECT_LT((t.kin.tip_jacobian(t.fs.q) * c.qd_ref - v).norm(), 1e-3 * v.norm());
}

}  // namespace
}  // namespace handsim::control
