#include "handsim/control/grasp_model.h"

#include <cstdio>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "handsim/control/finger_command.h"
#include "handsim/model/link_clearance.h"
#include "handsim/model/tolerances.h"

namespace handsim::control {

namespace {
// The part of joint rates (or steps) v that leaves finger kin's tip still at q:
// v - J^T (J J^T)^-1 J v. False where J J^T is singular (a stretched finger).
bool tip_null_part(const model::FingerKinematics& kin, const model::JointVector& q,
                   const model::JointVector& v, model::JointVector& out) {
  const model::PointJacobian J = kin.tip_jacobian(q);
  const Eigen::FullPivLU<Eigen::Matrix3d> jjt(J * J.transpose());
  if (!jjt.isInvertible()) return false;
  out = v - J.transpose() * jjt.solve(J * v);
  return true;
}
}  // namespace

std::optional<model::SurfacePoint> chosen_contact(const GraspConfig& g,
                                                  const model::ObjectGeometry& geometry, int f) {
  for (const ContactChoice& c : g.contacts)
    if (c.finger == f) return geometry.nearest_surface(c.point_O);
  return std::nullopt;
}

std::string contact_reach_problem(const GraspConfig& g, const model::WorldModel& world,
                                  const model::FingerKinematics& kin, int f,
                                  const model::SurfacePoint& c) {
  const model::ObjectModel& o = world.object;
  const Eigen::Matrix3d R = yaw_rotation(o.yaw);
  const double r = world.fingers[f].tip_radius;
  const Eigen::Vector3d on_W = tip_centre_W(c, r, 0, o.position_W, R);
  const double support_top = world.support.position_W.z() + 0.5 * world.support.size.z();
  if (on_W.z() - r < support_top) {
    char why[120];
    std::snprintf(why, sizeof why,
                  "the fingertip on this point would be inside the support (its top at z = %g m)",
                  support_top);
    return why;
  }
  model::JointVector q;
  if (!kin.inverse(tip_centre_W(c, r, g.clearance, o.position_W, R),
                   world.fingers[f].initial_joints, q, kIkTolerance))
    return "finger " + world.fingers[f].name +
           " cannot reach this contact's pre-grasp point (clearance off the surface) within its "
           "joint limits";
  if (model::JointVector at; !kin.inverse(on_W, q, at, kIkTolerance))
    return "finger " + world.fingers[f].name + " cannot reach this contact within its joint limits";
  return "";
}

model::JointVector clear_of_object(const model::FingerKinematics& kin,
                                   const model::ObjectGeometry& geometry,
                                   const Eigen::Vector3d& on_W, const Eigen::Vector3d& pre_W,
                                   const model::JointVector& q_pre, const Eigen::Vector3d& p_W,
                                   const Eigen::Matrix3d& R) {
  model::JointVector q;
  if (kin.dof() <= 3 || !kin.inverse(on_W, q_pre, q, kIkTolerance)) return q_pre;
  const Eigen::Vector3d inward = (on_W - pre_W).normalized();
  bool moved = false;
  for (int i = 0; i < kClearSteps; ++i) {
    if (!(model::link_clearance(kin, q, geometry, p_W, R).gap < kLinkMargin)) break;
    model::JointVector null_lean;
    if (!tip_null_part(kin, q, lean_rates(kin, q, inward, 1), null_lean) ||
        null_lean.norm() <= model::kAngleRounding)
      break;
    model::JointVector next;
    if (!kin.inverse(on_W, q + kClearStep / null_lean.norm() * null_lean, next, kIkTolerance))
      break;
    q = next;
    moved = true;
  }
  model::JointVector pre;
  return moved && kin.inverse(pre_W, q, pre, kIkTolerance) ? pre : q_pre;
}

model::JointVector clear_along(const model::FingerKinematics& kin,
                               const model::ObjectGeometry& geometry, const Eigen::Vector3d& tip_W,
                               const model::JointVector& q, const Eigen::Vector3d& p_W,
                               const Eigen::Matrix3d& R) {
  model::JointVector out = q;
  if (kin.dof() <= 3) return out;
  for (int i = 0; i < kPathSteps; ++i) {
    const model::LinkClearance gap = model::link_clearance(kin, out, geometry, p_W, R);
    if (!(gap.gap < kLinkMargin)) break;
    // The gap's gradient in the tip's null space, and the step along it that would open
    // the gap to the margin were it linear.
    model::JointVector full = model::JointVector::Zero(kin.dof()), grad;
    full += kin.jacobian_at(out, gap.point_W, gap.link).transpose() * gap.away_W;
    if (!tip_null_part(kin, out, full, grad)) break;
    const double g2 = grad.squaredNorm();
    if (g2 <= model::kLengthRounding) break;
    model::JointVector next;
    if (!kin.inverse(tip_W, out + (kLinkMargin - gap.gap) / g2 * grad, next, kIkTolerance)) break;
    out = next;
  }
  return out;
}

}  // namespace handsim::control
