// What the grasp controller and the gait planner both compute of a hand and a grasp: one
// definition each, so that the planner predicts what the controller does.
#pragma once

#include <Eigen/Core>

#include "handsim/control/controller.h"
#include "handsim/model/finger_kinematics.h"
#include "handsim/model/hand_model.h"

namespace handsim::control {

// m: how close inverse kinematics must bring a fingertip to a target: on its way (the
// approach, a regrasp's move, the withdrawal), at each point the planner checks, and at a
// scene's initial_tip. A micrometre, far below the contact clearance.
inline constexpr double kIkTolerance = 1e-6;

// Where finger f's first joint is, world: the anchor it turns about, fixed to the palm.
inline Eigen::Vector3d finger_root_W(const model::FingerModel& fm,
                                     const model::FingerKinematics& kin) {
  return kin.link_pose(fm.initial_joints, -1) * fm.joints[0].anchor;
}

// s: how long the controller takes over a regrasp: its force ramps out (break_ramp), it
// moves (move_duration), closes in over the clearance at close_speed (with half again to
// spare), its force ramps in (squeeze_ramp), and the grasp settles.
inline double regrasp_duration(const GraspConfig& g) {
  return g.break_ramp + g.gait.move_duration + 1.5 * g.clearance / g.close_speed + g.squeeze_ramp +
         g.gait.settle;
}

}  // namespace handsim::control
