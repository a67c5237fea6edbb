// What the controller and the gait planner share (grasp_model.h), on the paper's hand
// built in code: where a finger's root is, and how long a regrasp takes.
#include "handsim/control/grasp_model.h"

#include <gtest/gtest.h>

#include "paper_hand.h"

namespace handsim::control {
namespace {

// The paper's fingers turn about their first joint, at their base: fixed to the palm,
// wherever the finger's joints are.
TEST(GraspModel, AFingersRootIsItsFirstJointsAnchorWhereverTheFingerIs) {
  for (const model::FingerModel& fm : testing::paper_hand()) {
    const model::FingerKinematics kin(fm);
    EXPECT_LT((finger_root_W(fm, kin) - fm.base_W).norm(), 1e-15) << fm.name;
    model::FingerModel moved = fm;
    moved.initial_joints(1) += 0.4;
    moved.initial_joints(2) -= 0.3;
    EXPECT_LT((finger_root_W(moved, model::FingerKinematics(moved)) - fm.base_W).norm(), 1e-15)
        << fm.name;
  }
  // A first joint whose anchor is off the finger frame's origin is the root.
  model::FingerModel off = testing::paper_finger(0);
  off.joints[0].anchor = Eigen::Vector3d(0.01, 0, 0);
  const Eigen::Vector3d expected = off.base_W + Eigen::Vector3d(-0.01, 0, 0);  // faces -x
  EXPECT_LT((finger_root_W(off, model::FingerKinematics(off)) - expected).norm(), 1e-15);
}

// Ramp out, move, close in over the clearance at close_speed with half again to spare,
// ramp in, settle.
TEST(GraspModel, ARegraspTakesItsRampsMoveClosingAndSettling) {
  GraspConfig g;
  g.break_ramp = 0.05;
  g.gait.move_duration = 0.45;
  g.clearance = 0.01;
  g.close_speed = 0.1;
  g.squeeze_ramp = 0.1;
  g.gait.settle = 0.15;
  EXPECT_NEAR(regrasp_duration(g), 0.05 + 0.45 + 0.15 + 0.1 + 0.15, 1e-15);
  g.close_speed = 0.05;  // half the speed: the closing takes twice as long
  EXPECT_NEAR(regrasp_duration(g), 0.05 + 0.45 + 0.3 + 0.1 + 0.15, 1e-15);
}

}  // namespace
}  // namespace handsim::control
