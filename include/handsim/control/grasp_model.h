// What the grasp controller and the gait planner both compute of a hand and a grasp: one
// definition each, so that the planner predicts what the controller does.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "handsim/control/controller.h"
#include "handsim/model/finger_kinematics.h"
#include "handsim/model/hand_model.h"
#include "handsim/model/object_model.h"

namespace handsim::control {

// m: how close inverse kinematics must bring a fingertip to a target: on its way (the
// approach, a regrasp's move, the withdrawal), at each point the planner checks, and at a
// scene's initial_tip. A micrometre, far below the contact clearance.
inline constexpr double kIkTolerance = 1e-6;

// The rotation by `yaw` (rad) about the vertical: the object's orientation at a yaw.
inline Eigen::Matrix3d yaw_rotation(double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Where a fingertip of `radius` has its centre when it touches contact c (object frame)
// and stands `off` beyond it along the normal, the object at p_W, R.
inline Eigen::Vector3d tip_centre_W(const model::SurfacePoint& c, double radius, double off,
                                    const Eigen::Vector3d& p_W, const Eigen::Matrix3d& R) {
  return p_W + R * (c.point_O + c.normal_O * (radius + off));
}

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

// The steps (rad, at most how many) by which clear_of_object() turns a last link into the
// contact: up to 1.2 rad.
inline constexpr double kClearStep = 0.02;
inline constexpr int kClearSteps = 60;

// A redundant finger's pre-grasp joints q_pre (its tip at pre_W), its last link turned
// toward the contact's inward normal (lean_rates(), finger_command.h) in the null space
// of its tip, kClearStep at a time, until, with the tip on the contact (on_W), every link
// clears the object (at p_W, R) by kLinkMargin (model::link_clearance()), or for
// kClearSteps; q_pre itself where no link comes that close, the finger is not redundant,
// or a step leaves the tip's reach. No allocation.
model::JointVector clear_of_object(const model::FingerKinematics& kin,
                                   const model::ObjectGeometry& geometry,
                                   const Eigen::Vector3d& on_W, const Eigen::Vector3d& pre_W,
                                   const model::JointVector& q_pre, const Eigen::Vector3d& p_W,
                                   const Eigen::Matrix3d& R);

// Gauss-Newton steps of the links' gap that clear_along() takes at most.
inline constexpr int kPathSteps = 5;

// A redundant finger's joints q (its tip at tip_W) moved in the null space of its tip
// until every link clears the object (at p_W, R) by kLinkMargin, or for kPathSteps steps
// along the gap's gradient in that null space, each one that would open the gap to the
// margin were it linear: the approach's way past the object. q itself where no link comes that
// close, the finger is not redundant, or a step leaves the tip's reach. No allocation.
model::JointVector clear_along(const model::FingerKinematics& kin,
                               const model::ObjectGeometry& geometry, const Eigen::Vector3d& tip_W,
                               const model::JointVector& q, const Eigen::Vector3d& p_W,
                               const Eigen::Matrix3d& R);

}  // namespace handsim::control
