// The gait planner: turns an object held by the grasp controller by
// GraspConfig::target_yaw in steps, regrasping every finger after each step, and checks
// before the run that every fingertip can reach every point of its way within its joint
// limits.
//
// The plan, from the end of the lift (lift event + lift_duration + settle):
//   repeat N = ceil(|target_yaw| / max_step) times:
//     turn by target_yaw / N over turn_duration, every finger holding;
//     settle; then for each finger in turn: regrasp it (release, move, close in, ramp in),
//     the others holding, and settle.
// A finger's contact, after each turn, is regrasp_contact(); a finger whose contact that
// would not move (a box's face that still faces it) holds on through the next turn too,
// and so do the fewest fingers that leave the others an order of regrasps that holds,
// where no order moves them all (they move after the next turn).
//
// What it supports: any hand of four fingers or more (three hold while one moves), any
// object shape with a horizontal section the fingertips can go round (box, cylinder,
// sphere, capsule, convex mesh), turns about the vertical at the lift's end pose.
#pragma once

#include <string>
#include <vector>

#include "handsim/control/controller.h"
#include "handsim/model/hand_model.h"
#include "handsim/model/object_model.h"

namespace handsim::control {

// Another fingertip on the object, where a regrasping finger must not land.
struct Occupant {
  Eigen::Vector3d point_O;  // its contact, object frame
  double radius;            // its tip's, m
};

// Where a regrasping finger (tip radius `radius`) touches the object in orientation R:
// the grasp point (ObjectGeometry::grasp_point(): a box's face centre) for `home_W` (from
// the object's centre to the finger's first joint, world axes) turned back by half of
// max_step against the target's direction, so that the turn that follows carries the
// contact from behind the finger's direction to ahead of it. On a box, a point along the
// face as near its centre as leaves `kTipGap` between this tip and any occupant's on the
// same face, and kEdgeShare of a tip radius inside the face's side edges; `fits` is false where
// there is none (the face centre is returned). Object frame.
inline constexpr double kTipGap = 0.001;  // m
inline constexpr double kEdgeShare = 0.25;
model::SurfacePoint regrasp_contact(const model::ObjectGeometry& geometry, const Eigen::Matrix3d& R,
                                    const Eigen::Vector3d& home_W, const GraspConfig& grasp,
                                    double radius, const std::vector<Occupant>& others, bool& fits);

// A point of a regrasping fingertip's way round the object's vertical axis through
// `center_W`, from a_W to c_W at s in [0, 1]: its radius, angle (the short way) and height
// about the axis interpolated linearly. *d_ds, if given, gets the point's derivative in s.
Eigen::Vector3d around_axis(const Eigen::Vector3d& center_W, const Eigen::Vector3d& a_W,
                            const Eigen::Vector3d& c_W, double s, Eigen::Vector3d* d_ds = nullptr);

struct GaitPlan {
  std::vector<TimelineEvent> events;  // turn and regrasp events, in time order
  int turns = 0, regrasps = 0;
  double end_time = 0;  // s: the last regrasp settled
};

// The plan for `config` (controller grasp, GaitConfig) on `world`, whose timeline so far
// is `timeline` (it must grasp and lift, and break no finger), event times on the control
// period's grid. Returns "" and fills `plan`, or why the target cannot be reached: too
// few fingers, no lift, a point out of a finger's reach within its joint limits (naming
// the finger, the step and the point), a move that would touch the object, a run too
// short for the plan.
std::string plan_gait(const ControlConfig& config, const model::WorldModel& world,
                      const std::vector<TimelineEvent>& timeline, double duration, GaitPlan& plan);

}  // namespace handsim::control
