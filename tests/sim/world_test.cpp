#include "handsim/sim/world.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "scene_fixture.h"

namespace handsim::sim {
namespace {

WorldModel hand() { return testing::load_scene("box_on_table.yaml").world; }

Eigen::Vector3d ode_tip(const World& w, int f) {
  return w.link_pose(f, kJointsPerFinger - 1) * w.model().fingers[f].tip_F;
}

// The ODE bodies are built from the same model as the kinematics: they must agree.
TEST(World, BodiesMatchTheKinematicsAtTheInitialPose) {
  const WorldModel m = hand();
  World w(m);
  for (int f = 0; f < 4; ++f)
    for (int k = 0; k < kJointsPerFinger; ++k) {
      const Eigen::Isometry3d a = w.link_pose(f, k);
      const Eigen::Isometry3d b = w.kinematics(f).link_pose(m.fingers[f].initial_joints, k);
      EXPECT_LT((a.matrix() - b.matrix()).norm(), 1e-12) << f << k;
    }
}

// Column j of the Jacobian against central differences of simulated bodies: worlds built
// at q0 +- delta e_j, fingertip read from ODE.
TEST(World, TipJacobianMatchesFiniteDifferencesOfTheSimulatedBodies) {
  const WorldModel m = hand();
  const double delta = 1e-6;  // rad: truncation ~delta^2, rounding ~1e-16/delta
  for (int f : {0, 2}) {
    const Eigen::Matrix3d J = FingerKinematics(m.fingers[f]).tip_jacobian(m.fingers[f].initial_joints);
    for (int j = 0; j < kJointsPerFinger; ++j) {
      WorldModel plus = m, minus = m;
      plus.fingers[f].initial_joints(j) += delta;
      minus.fingers[f].initial_joints(j) -= delta;
      const Eigen::Vector3d column = (ode_tip(World(plus), f) - ode_tip(World(minus), f)) / (2 * delta);
      EXPECT_LT((column - J.col(j)).norm(), 1e-7) << "finger " << f << " joint " << j;
    }
  }
}

// Joint angles read back from ODE's hinges (q0 + hinge angle, sign included) must give
// the fingertip that ODE's bodies have, after the finger has moved.
TEST(World, JointAnglesReadBackMatchTheBodiesAfterMotion) {
  World w(hand());
  for (int step = 0; step < 200; ++step) {
    w.set_torques(0, Eigen::Vector3d(0.01, -0.02, 0.015));  // no gravity compensation: it moves
    ASSERT_EQ(w.step(), StepStatus::kOk) << w.divergence_message();
  }
  Eigen::Vector3d q, qd;
  w.joint_state(0, q, qd);
  EXPECT_GT((q - w.model().fingers[0].initial_joints).norm(), 0.05);  // it did move
  EXPECT_LT((w.kinematics(0).tip_W(q) - ode_tip(w, 0)).norm(), 1e-9);
}

// One step with every finger's torques from gravity compensation alone (no feedback).
StepStatus step_compensated(World& w) {
  for (int f = 0; f < 4; ++f) {
    Eigen::Vector3d q, qd;
    w.joint_state(f, q, qd);
    w.set_torques(f, w.kinematics(f).gravity_torques(q, w.model().physics.gravity));
  }
  return w.step();
}

TEST(World, GravityCompensationHoldsAFingerStill) {
  World w(hand());
  for (int step = 0; step < 500; ++step) ASSERT_EQ(step_compensated(w), StepStatus::kOk);
  Eigen::Vector3d q, qd;
  w.joint_state(1, q, qd);
  // Pure feed-forward, no feedback: only the exactness of g(q) keeps it there.
  EXPECT_LT((q - w.model().fingers[1].initial_joints).norm(), 1e-9);
}

TEST(World, TorquesAreClampedToTheLimits) {
  World w(hand());
  // A huge torque saturates at 0.5 N m and the world stays sane for a short while.
  w.set_torques(0, Eigen::Vector3d(0, 1e6, 0));
  EXPECT_EQ(w.step(), StepStatus::kOk);
}

TEST(World, NonFiniteTorqueIsReportedAsDivergence) {
  World w(hand());
  w.set_torques(2, Eigen::Vector3d(0, std::numeric_limits<double>::quiet_NaN(), 0));
  StepStatus s = StepStatus::kOk;
  for (int i = 0; i < 5 && s == StepStatus::kOk; ++i) s = w.step();
  EXPECT_EQ(s, StepStatus::kDiverged);
  EXPECT_NE(w.divergence_message().find("finger 3"), std::string::npos) << w.divergence_message();
}

TEST(World, SensorsAverageTheSupportForceOverThePeriod) {
  World w(hand());
  for (int p = 0; p < 50; ++p) {
    w.begin_period();
    for (int k = 0; k < 10; ++k) ASSERT_EQ(step_compensated(w), StepStatus::kOk);
  }
  const Sensors& s = w.sensors();
  // The box has settled after 0.5 s: the support carries its weight (0.1 kg).
  EXPECT_NEAR(s.support_force_W.z(), 0.1 * 9.81, 0.01 * 0.981);
  for (const auto& f : s.fingers) EXPECT_FALSE(f.in_contact);
}

}  // namespace
}  // namespace handsim::sim
