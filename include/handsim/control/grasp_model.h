// What the grasp controller and the gait planner both compute of a hand and a grasp: one
// definition each, so that the planner predicts what the controller does.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "handsim/control/controller.h"
#include "handsim/model/finger_kinematics.h"
#include "handsim/model/hand_model.h"
#include "handsim/model/object_model.h"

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

// m: how far off the object's surface a chosen contact's point may lie (rounding in a
// file, not a different point).
inline constexpr double kOnSurface = 1e-3;

// Finger f's chosen contact (GraspConfig::contacts), on the surface, or none.
std::optional<model::SurfacePoint> chosen_contact(const GraspConfig& g,
                                                  const model::ObjectGeometry& geometry, int f);

// "" when finger f reaches contact `c` for the object where the scene puts it: its tip on
// the contact, and at its pre-grasp point (clearance off it), within its joint limits,
// solved as the controller does from the finger's initial joints, the tip clear of the
// support; else why not.
std::string contact_reach_problem(const GraspConfig& g, const model::WorldModel& world,
                                  const model::FingerKinematics& kin, int f,
                                  const model::SurfacePoint& c);

}  // namespace handsim::control
