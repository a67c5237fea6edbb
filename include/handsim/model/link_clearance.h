// How far a finger's links are from the object: the least gap between the object's
// surface and the links' solids (each link's capsule, or its shapes), the fingertip left
// out, and which way to move the link to widen it. The controller keeps a redundant
// finger's links clear with it (control/finger_command.h, the grasp controller's
// pre-grasp posture). Eigen only, no allocation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "handsim/model/finger_kinematics.h"
#include "handsim/model/object_model.h"

namespace handsim::model {

// Spheres sampled along each solid's axis (both ends included), and points on each of a
// cylinder's rims.
inline constexpr int kClearanceSamples = 5;
inline constexpr int kRimSamples = 8;

struct LinkClearance {
  double gap = HUGE_VAL;  // m: surface to surface, negative where they overlap
  int link = -1;          // 0-based, -1 where the finger has no solid but its tip
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();  // the link's point nearest the object
  Eigen::Vector3d away_W = Eigen::Vector3d::UnitX();  // unit: moving it so widens the gap
};

// The least gap over finger `kin`'s links at joints q, the object at p_WO, R_WO. Each
// solid is a set of spheres along its axis: a capsule link's or shape's (its radius), a
// sphere's, a box's about its longest edge (of the half-diagonal of its cross-section:
// the capsule around it), a mesh's vertices (of no radius); a flat-ended cylinder's are
// the spheres inside it and points on its rims. Spheres and points inside the fingertip's
// sphere are left out (no part of a link there touches the object before the tip does),
// as are the last link's shapes within_tip(). The gap is too large by at most the
// sampling's sag between samples, and too small for a box's corners.
LinkClearance link_clearance(const FingerKinematics& kin, const JointVector& q,
                             const ObjectGeometry& object, const Eigen::Vector3d& p_WO,
                             const Eigen::Matrix3d& R_WO);

}  // namespace handsim::model
