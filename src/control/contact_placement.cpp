#include "handsim/control/contact_placement.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "handsim/control/finger_command.h"
#include "handsim/control/grasp_model.h"
#include "handsim/model/finger_kinematics.h"
#include "handsim/model/link_clearance.h"

namespace handsim::control {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// The object's half height: how far its surface reaches above its centre.
double half_height(const model::ObjectModel& o) {
  switch (o.shape) {
    case model::ShapeKind::kBox:
      return 0.5 * o.size.z();
    case model::ShapeKind::kCylinder:
      return 0.5 * o.length;
    case model::ShapeKind::kSphere:
      return o.radius;
    case model::ShapeKind::kCapsule:
      return 0.5 * o.length + o.radius;
    case model::ShapeKind::kMesh:
      break;
  }
  double z = 0;
  for (const Vector3d& v : o.mesh.vertices) z = std::max(z, std::abs(v.z()));
  return z;
}

// One finger at one candidate: why it cannot grasp there ("" if it can), and its links'
// least gap at the scene's pose and at the lift's target.
struct Trial {
  std::string why;
  double gap = HUGE_VAL;
};

Trial try_contact(const GraspConfig& g, const model::FingerModel& fm,
                  const model::FingerKinematics& kin, const model::ObjectGeometry& geometry,
                  const model::SurfacePoint& c, const Vector3d& p0, const Matrix3d& R0,
                  const Vector3d& p1, const Matrix3d& R1) {
  const Vector3d on = tip_centre_W(c, fm.tip_radius, 0, p0, R0);
  const Vector3d pre = tip_centre_W(c, fm.tip_radius, g.clearance, p0, R0);
  model::JointVector q_pre, q_on, q_target;
  if (!kin.inverse(pre, fm.initial_joints, q_pre, kIkTolerance))
    return {"finger " + fm.name + " cannot reach its pre-grasp point within its joint limits"};
  q_pre = clear_of_object(kin, geometry, on, pre, q_pre, p0, R0);
  if (!kin.inverse(on, q_pre, q_on, kIkTolerance))
    return {"finger " + fm.name + " cannot reach its contact within its joint limits"};
  const Vector3d on_target = tip_centre_W(c, fm.tip_radius, 0, p1, R1);
  if (!kin.inverse(on_target, q_on, q_target, kIkTolerance))
    return {"finger " + fm.name + " cannot hold its contact at the lift's target"};
  return {"", std::min(model::link_clearance(kin, q_on, geometry, p0, R0).gap,
                       model::link_clearance(kin, q_target, geometry, p1, R1).gap)};
}

}  // namespace

PlacedContacts place_contacts(const ControlConfig& config, const model::WorldModel& world,
                              const model::ObjectGeometry& geometry) {
  const GraspConfig& g = config.grasp;
  const int n = static_cast<int>(world.fingers.size());
  PlacedContacts out;
  out.points.resize(n);
  const Vector3d& p0 = world.object.position_W;
  const Matrix3d R0 = yaw_rotation(world.object.yaw);
  const Vector3d& p1 = g.target_position_W;
  const Matrix3d R1 = yaw_rotation(g.target_yaw - g.turns_total);
  std::vector<model::FingerKinematics> kin;
  std::vector<model::SurfacePoint> base(n);
  std::vector<bool> automatic(n, true);
  for (const ContactChoice& c : g.contacts) automatic[c.finger] = false;
  for (int f = 0; f < n; ++f) {
    kin.emplace_back(world.fingers[f]);
    base[f] = geometry.grasp_point(R0.transpose() * (finger_root_W(world.fingers[f], kin[f]) - p0));
  }
  // Levels 0, +step, -step, +2 step, ... within kLevelReach of the half height.
  const int levels = static_cast<int>(kLevelReach * half_height(world.object) / kLevelStep);
  std::string first_why;
  bool found = false;
  double best_gap = -HUGE_VAL, best_level = 0;
  for (int i = 0; i <= 2 * levels; ++i) {
    const double level = kLevelStep * ((i + 1) / 2) * (i % 2 == 1 ? 1 : -1);
    std::string why;
    double gap = HUGE_VAL;
    for (int f = 0; f < n && why.empty(); ++f) {
      if (!automatic[f]) continue;
      const model::SurfacePoint c =
          i == 0 ? base[f] : geometry.nearest_surface(base[f].point_O + Vector3d(0, 0, level));
      const Trial t = try_contact(g, world.fingers[f], kin[f], geometry, c, p0, R0, p1, R1);
      why = t.why;
      gap = std::min(gap, t.gap);
    }
    if (i == 0) first_why = why;
    if (!why.empty()) continue;
    if (!found || gap > best_gap) {
      found = true;
      best_gap = gap;
      best_level = level;
    }
    if (gap >= kLinkMargin) break;  // the nearest level that clears
  }
  if (!found) {
    out.refusal = first_why + " at any height of the object (its centre's, and " +
                  std::to_string(levels) + " levels of " +
                  std::to_string(static_cast<int>(kLevelStep * 1000)) + " mm above and below)";
    return out;
  }
  out.level = best_level;
  out.gap = best_gap;
  if (best_level != 0)
    for (int f = 0; f < n; ++f)
      if (automatic[f])
        out.points[f] = geometry.nearest_surface(base[f].point_O + Vector3d(0, 0, best_level));
  return out;
}

}  // namespace handsim::control
