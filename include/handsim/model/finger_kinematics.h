// Kinematics of one finger from its FingerModel, in world axes: forward kinematics of
// every link and of the fingertip, the 3 x n Jacobians of points on the last link, the
// joint torques that hold the finger against gravity, and inverse kinematics of the tip.
// Nothing here allocates: joint vectors have a fixed capacity (hand_model.h).
// Eigen only; the same model builds the ODE bodies (world.h), and a test checks one
// against the other.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "handsim/model/hand_model.h"

namespace handsim::model {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

class FingerKinematics {
 public:
  explicit FingerKinematics(const FingerModel& model);

  // Pose of link k (0-based) at joint angles q: rotation and the translation that maps
  // points of the finger frame at zero angles to world.
  Eigen::Isometry3d link_pose(const JointVector& q, int k) const;
  Vector3 tip_W(const JointVector& q) const;  // fingertip centre, world
  // d tip_W / d q (world axes), columns per joint.
  PointJacobian tip_jacobian(const JointVector& q) const;
  // Jacobian of the point of the last link that is at p_W now: a contact force F applied
  // there needs joint torques J^T F (the tip centre's Jacobian would miss the moment of F
  // about the centre, radius x F).
  PointJacobian jacobian_at(const JointVector& q, const Vector3& p_W) const;
  // The same for the point of link k (0-based) at p_W: its columns after k are zero.
  PointJacobian jacobian_at(const JointVector& q, const Vector3& p_W, int k) const;
  // Torques that balance gravity on the finger's own links (gravity g along -z).
  JointVector gravity_torques(const JointVector& q, double g) const;
  // Joint angles that put the tip centre at `target_W`, by damped least squares from
  // `q_start` (which also selects the elbow branch); a redundant finger takes the
  // smallest steps, so it stays near q_start's posture. Returns false if the residual
  // stays above `tolerance` (m; the controller's is control::kIkTolerance); q is the
  // best found, within the joint limits.
  bool inverse(const Vector3& target_W, const JointVector& q_start, JointVector& q,
               double tolerance) const;
  // Joint rates that move the tip centre at v_W, by the same damped least squares: the
  // smallest for a redundant finger, the closest for one of fewer than three joints.
  JointVector rates_for(const JointVector& q, const Vector3& v_W) const;
  int dof() const { return model_.dof(); }

  const FingerModel& model() const { return model_; }

 private:
  FingerModel model_;
  Eigen::Isometry3d base_;  // finger frame to world
};

}  // namespace handsim::model
