// One finger's state in the grasp controller: its mode and everything the controller
// keeps of it from one period to the next, in one struct per finger (GraspController
// holds a vector of them, reserved at construction).
//
// The modes and what moves a finger from one to the next (next_mode(), the one place a
// mode is decided):
//
//   from        trigger                          to
//   kApproach   the grasp event                  kClosing
//   any mode    a break event to it              kReleasing (release_t = the event's time)
//   kGrasping   a regrasp event to it            kReleasing (release_t, release_is_regrasp)
//   kClosing    its tip touches the object       kGrasping (contact_t = now)
//   kReleasing  its force has ramped out         kMoving after a regrasp, else kWithdrawn
//   kMoving     its move has ended               kClosing
//
// Every other pair leaves the mode as it is: a regrasp event to a finger that is not
// grasping changes nothing.
#pragma once

#include <array>

#include <Eigen/Core>

#include "handsim/model/hand_model.h"
#include "handsim/model/object_model.h"

namespace handsim::control {

enum class FingerMode { kApproach, kClosing, kGrasping, kReleasing, kWithdrawn, kMoving };
enum class FingerTrigger {
  kGraspEvent,
  kBreakEvent,
  kRegraspEvent,
  kTouched,
  kRampedOut,
  kMoveEnded
};

// The mode a finger in `mode` goes to on `trigger` (the table above); `release_is_regrasp`:
// its release was a regrasp's.
FingerMode next_mode(FingerMode mode, FingerTrigger trigger, bool release_is_regrasp);

// A regrasping finger's way to its new contact: out along the normal of the contact it
// left, around the object's vertical axis, in to the pre-grasp point.
struct FingerMove {
  double t0 = 0;                                       // s
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();  // the object's centre at t0
  std::array<Eigen::Vector3d, 4> via{};                // tip, out, around, pre-grasp point
};

struct FingerState {
  FingerMode mode = FingerMode::kApproach;

  // Position control: the joint targets, and the way to them.
  model::JointVector q_ref, qd_ref;                           // rad, rad/s
  model::JointVector goal_q;                                  // the joints at the pre-grasp point
  Eigen::Vector3d approach_from_W = Eigen::Vector3d::Zero();  // the approach line, m
  Eigen::Vector3d approach_to_W = Eigen::Vector3d::Zero();

  // Contact and release.
  double contact_t = -1;  // s: when it last went from kClosing to kGrasping; -1 never
  double release_t = -1;  // s: its last break or regrasp event; -1 none
  int periods_apart = 0;  // periods since its tip last touched the object
  Eigen::Vector3d last_normal_out_W = Eigen::Vector3d::Zero();  // its last contact's, outward

  // Regrasps.
  bool release_is_regrasp = false;  // its last release is a regrasp's
  bool has_regrasped = false;       // it has regrasped: its contact is regrasp_O
  model::SurfacePoint regrasp_O;    // its last regrasp's contact, object frame
  FingerMove move;

  // Forces.
  double sigma = 0;       // its weight, kept when it leaves the solve
  double sigma_join = 0;  // its weight while its force ramps in
  Eigen::Vector3d last_force_W = Eigen::Vector3d::Zero();  // the last force commanded, N
  Eigen::Vector3d join_force_W = Eigen::Vector3d::Zero();  // its force while it ramps in, N
  // A caller's force method's forces for it, in the last period and in this one (NaN:
  // none).
  Eigen::Vector3d method_prev_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d method_now_W = Eigen::Vector3d::Zero();
};

}  // namespace handsim::control
