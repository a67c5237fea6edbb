// The hold and press controllers (hold_press.cpp) on the paper's hand built in code: a
// held finger's servo against gravity, and a pressing finger's force law with its ramps.
#include <gtest/gtest.h>

#include "handsim/control/controller.h"
#include "paper_hand.h"

namespace handsim::control {
namespace {

// Sensors at every finger's initial joints, out of contact.
model::Sensors at_rest(const model::WorldModel& world) {
  model::Sensors s;
  s.fingers.resize(world.fingers.size());
  for (std::size_t f = 0; f < s.fingers.size(); ++f)
    s.fingers[f].q = world.fingers[f].initial_joints;
  return s;
}

TEST(HoldController, EveryFingerHoldsItsPoseAgainstGravity) {
  const model::WorldModel world = testing::paper_world();
  const ControlConfig control = testing::hold_control(world);
  const auto controller = make_controller(control, world);
  const model::Sensors s = at_rest(world);
  ControlOutput out;
  out.fingers.resize(s.fingers.size());
  controller->update(0, s, out);
  EXPECT_EQ(out.phase, Phase::kHold);
  EXPECT_EQ(out.solve_status, SolveWord{});
  for (std::size_t f = 0; f < s.fingers.size(); ++f) {
    const model::FingerKinematics kin(world.fingers[f]);
    const FingerCommand& c = out.fingers[f];
    EXPECT_LT((c.tau_ff - kin.gravity_torques(s.fingers[f].q, world.physics.gravity)).norm(),
              1e-12);
    EXPECT_EQ(c.q_ref, world.fingers[f].initial_joints);
    EXPECT_EQ(c.kp, control.joint_kp);
    EXPECT_FALSE(c.has_desired_force);
    EXPECT_EQ(c.qd_ref, model::JointVector::Zero(3));
  }
}

// A pressed finger: tau = J^T F + g(q) with F ramped in over force_ramp from its press
// and out over force_ramp from its release, joint damping only; then it holds where it
// is. The other fingers hold throughout.
TEST(PressController, AFingersForceRampsInAndOutThroughTheJacobianTranspose) {
  const model::WorldModel world = testing::paper_world();
  ControlConfig control = testing::hold_control(world);
  control.controller = ControllerKind::kPress;
  control.press_force_W = Eigen::Vector3d(-0.4, 0, 0.2);
  control.force_ramp = 0.1;
  const auto controller = make_controller(control, world);
  model::Sensors s = at_rest(world);
  ControlOutput out;
  out.fingers.resize(s.fingers.size());
  // Events arrive in their period, as the simulation loop delivers them.
  controller->on_event({0.2, Event::kPress, 0});
  const model::FingerKinematics kin(world.fingers[0]);
  const auto expect_force = [&](double t, double share) {
    SCOPED_TRACE("t = " + std::to_string(t));
    controller->update(t, s, out);
    const FingerCommand& c = out.fingers[0];
    const Eigen::Vector3d F = share * control.press_force_W;
    const model::JointVector tau = kin.tip_jacobian(s.fingers[0].q).transpose() * F +
                                   kin.gravity_torques(s.fingers[0].q, world.physics.gravity);
    EXPECT_TRUE(c.has_desired_force);
    EXPECT_LT((c.desired_force_W - F).norm(), 1e-12);
    EXPECT_LT((c.tau_ff - tau).norm(), 1e-12);
    EXPECT_EQ(c.kp, 0);
    EXPECT_EQ(c.kd, control.joint_kd);
    EXPECT_EQ(out.phase, Phase::kPress);
    EXPECT_FALSE(out.fingers[1].has_desired_force) << "finger 2 is not pressed";
  };
  controller->update(0.1, s, out);
  EXPECT_FALSE(out.fingers[0].has_desired_force) << "before its press";
  expect_force(0.25, 0.5);
  expect_force(0.4, 1.0);
  s.fingers[0].q(2) += 0.05;  // the finger has moved while pressing
  controller->on_event({0.5, Event::kRelease, 0});
  expect_force(0.55, 0.5);
  controller->update(0.65, s, out);
  EXPECT_FALSE(out.fingers[0].has_desired_force) << "after its release";
  EXPECT_EQ(out.phase, Phase::kHold);
  EXPECT_EQ(out.fingers[0].q_ref, s.fingers[0].q) << "it holds where it was released";
  EXPECT_EQ(out.fingers[0].kp, control.joint_kp);
}

}  // namespace
}  // namespace handsim::control
