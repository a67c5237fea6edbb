// What the controller and the gait planner share (grasp_model.h), on the paper's hand
// built in code: where a finger's root is, and how long a regrasp takes.
#include "handsim/control/grasp_model.h"

#include <gtest/gtest.h>

#include "handsim/control/finger_command.h"
#include "handsim/model/link_clearance.h"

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

// A block whose face the redundant finger's tip touches with its last link lying along
// it (the contact's inward normal across the link): with a 7 mm tip on 6 mm links, 1 mm
// of gap, under the margin. clear_of_object() turns the link into the contact until
// every link clears the block by kLinkMargin, the tip still on its points.
TEST(GraspModel, ClearOfObjectTurnsARedundantFingersLinksOffTheObject) {
  model::FingerModel fm = testing::paper_finger(0, true);
  fm.tip_radius = 0.007;
  const model::FingerKinematics kin(fm);
  const model::JointVector q0 = fm.initial_joints;
  const Eigen::Vector3d on_W = kin.tip_W(q0);
  const Eigen::Vector3d anchor = kin.link_pose(q0, 3) * fm.joints[3].anchor;
  const Eigen::Vector3d u = (on_W - anchor).normalized();
  const Eigen::Vector3d plane = kin.link_pose(q0, 3).linear() * fm.joints[3].axis;
  const Eigen::Vector3d inward = u.cross(plane).normalized();
  model::ObjectModel block;
  block.shape = model::ShapeKind::kBox;
  block.size = Eigen::Vector3d(0.04, 0.3, 0.3);
  block.position_W = on_W + inward * (fm.tip_radius + 0.02);
  // The block's x axis along the inward normal: its -x face is the contact's.
  Eigen::Matrix3d R;
  R.col(0) = inward;
  R.col(1) = plane.normalized();
  R.col(2) = inward.cross(R.col(1));
  const model::ObjectGeometry geometry(block);
  const auto gap = [&](const model::JointVector& q) {
    return model::link_clearance(kin, q, geometry, block.position_W, R).gap;
  };
  ASSERT_LT(gap(q0), kLinkMargin);
  const Eigen::Vector3d pre_W = on_W - inward * 0.01;
  model::JointVector q_pre;
  ASSERT_TRUE(kin.inverse(pre_W, q0, q_pre, kIkTolerance));
  const model::JointVector q =
      clear_of_object(kin, geometry, on_W, pre_W, q_pre, block.position_W, R);
  EXPECT_LT((kin.tip_W(q) - pre_W).norm(), kIkTolerance);
  model::JointVector on;
  ASSERT_TRUE(kin.inverse(on_W, q, on, kIkTolerance));
  EXPECT_GE(gap(on), kLinkMargin);
  EXPECT_GT(lean_cos(kin, on, inward), lean_cos(kin, q0, inward) + 0.1) << "it leans in";
  EXPECT_NEAR(gap(q0), 0.001, 1e-12);
  // Nothing to do: far from the block, or no spare joint.
  const Eigen::Vector3d away = block.position_W + inward * 0.01;
  EXPECT_EQ(clear_of_object(kin, geometry, on_W, pre_W, q_pre, away, R), q_pre);
  const model::FingerModel three = testing::paper_finger(0);
  const model::FingerKinematics kin3(three);
  const model::JointVector q3 = three.initial_joints;
  EXPECT_EQ(
      clear_of_object(kin3, geometry, kin3.tip_W(q3), kin3.tip_W(q3), q3, block.position_W, R), q3);
}

// On the approach: a ball 1 mm off the middle of the redundant finger's third link, on
// the outside of its curl. clear_along() moves the finger in its tip's null space until
// the gap is the margin, the tip where it was.
TEST(GraspModel, ClearAlongOpensALinksGapInTheTipsNullSpace) {
  const model::FingerModel fm = testing::paper_finger(0, true);
  const model::FingerKinematics kin(fm);
  const model::JointVector q0 = fm.initial_joints;
  const Eigen::Isometry3d X = kin.link_pose(q0, 2);
  const Eigen::Vector3d middle = X * Eigen::Vector3d(0.06, 0, 0);
  const Eigen::Vector3d u = X.linear() * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d to_tip = kin.tip_W(q0) - middle;
  const Eigen::Vector3d outward = -(to_tip - to_tip.dot(u) * u).normalized();
  model::ObjectModel ball;
  ball.shape = model::ShapeKind::kSphere;
  ball.radius = 0.01;
  ball.position_W = middle + outward * (0.006 + 0.001 + ball.radius);
  const model::ObjectGeometry geometry(ball);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  const auto gap = [&](const model::JointVector& q) {
    return model::link_clearance(kin, q, geometry, ball.position_W, R).gap;
  };
  ASSERT_NEAR(gap(q0), 0.001, 1e-9);
  const model::JointVector q = clear_along(kin, geometry, kin.tip_W(q0), q0, ball.position_W, R);
  EXPECT_LT((kin.tip_W(q) - kin.tip_W(q0)).norm(), kIkTolerance);
  EXPECT_GT(gap(q), kLinkMargin - 1e-5);
  // Clear already, or not redundant: unchanged.
  const Eigen::Vector3d far = ball.position_W + outward * 0.01;
  EXPECT_EQ(clear_along(kin, geometry, kin.tip_W(q0), q0, far, R), q0);
  const model::FingerModel three = testing::paper_finger(0);
  const model::FingerKinematics kin3(three);
  EXPECT_EQ(clear_along(kin3, geometry, kin3.tip_W(three.initial_joints), three.initial_joints,
                        ball.position_W, R),
            three.initial_joints);
}

}  // namespace
}  // namespace handsim::control
