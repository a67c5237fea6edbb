#include "handsim/control/contact_placement.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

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
  int link = -1;  // the link with that gap
};

Trial try_contact(const GraspConfig& g, const model::FingerModel& fm,
                  const model::FingerKinematics& kin, const model::ObjectGeometry& geometry,
                  const model::SurfacePoint& c, const Vector3d& p0, const Matrix3d& R0,
                  const Vector3d& p1, const Matrix3d& R1) {
  const Vector3d on = tip_centre_W(c, fm.tip_radius, 0, p0, R0);
  const Vector3d pre = tip_centre_W(c, fm.tip_radius, g.clearance, p0, R0);
  const Vector3d on_target = tip_centre_W(c, fm.tip_radius, 0, p1, R1);
  model::JointVector q_pre, q_on, q_target;
  if (!kin.inverse(pre, fm.initial_joints, q_pre, kIkTolerance))
    return {"finger " + fm.name + " cannot reach its pre-grasp point within its joint limits"};
  q_pre = clear_of_object(kin, geometry, on, pre, q_pre, p0, R0);
  if (!kin.inverse(on, q_pre, q_on, kIkTolerance))
    return {"finger " + fm.name + " cannot reach its contact within its joint limits"};
  if (!kin.inverse(on_target, q_on, q_target, kIkTolerance))
    return {"finger " + fm.name + " cannot hold its contact at the lift's target"};
  const model::LinkClearance at_grasp = model::link_clearance(kin, q_on, geometry, p0, R0);
  const model::LinkClearance at_target = model::link_clearance(kin, q_target, geometry, p1, R1);
  const model::LinkClearance& least = at_grasp.gap <= at_target.gap ? at_grasp : at_target;
  return {"", least.gap, least.link};
}

// The heights a refusal says were tried: "(its centre's, and 3 levels of 5 mm above and
// below)".
std::string levels_tried(int levels) {
  return "(its centre's, and " + std::to_string(levels) + " levels of " +
         std::to_string(static_cast<int>(kLevelStep * 1000)) + " mm above and below)";
}

// Why a finger of fewer than three joints is refused: "" for one of three or more.
std::string surface_only(const model::FingerKinematics& kin) {
  if (kin.dof() >= 3) return "";
  return "; its " + std::to_string(kin.dof()) +
         " joints move its fingertip over a surface, not through space, and the contact, its "
         "pre-grasp point and its place at the lift's target must all lie on it: the object's "
         "surface meets it along a curve at most (a finger needs 3 joints to reach them "
         "anywhere)";
}

// The default points of a box put two fingers that face one side (five fingers on four
// sides) at its centre, one inside the other. Spread each such group along its side, in
// the order of the fingers' roots and centred on the side, fingertips kTipSpacing apart;
// "" or why a side is too narrow for its fingers.
std::string spread_shared_sides(const model::WorldModel& world, const std::vector<Vector3d>& root_O,
                                const std::vector<bool>& automatic,
                                std::vector<model::SurfacePoint>& base) {
  if (world.object.shape != model::ShapeKind::kBox) return "";
  const int n = static_cast<int>(base.size());
  std::vector<bool> done(n, false);
  for (int f = 0; f < n; ++f) {
    if (!automatic[f] || done[f]) continue;
    std::vector<int> group;
    for (int k = f; k < n; ++k)
      if (automatic[k] && !done[k] && base[k].normal_O.dot(base[f].normal_O) > 0.5) {
        group.push_back(k);
        done[k] = true;
      }
    if (group.size() < 2) continue;
    const Vector3d& normal = base[f].normal_O;
    const Vector3d along = Vector3d::UnitZ().cross(normal);
    std::sort(group.begin(), group.end(),
              [&](int a, int b) { return root_O[a].dot(along) < root_O[b].dot(along); });
    std::vector<double> at(group.size(), 0.0);
    for (std::size_t i = 1; i < group.size(); ++i)
      at[i] = at[i - 1] + world.fingers[group[i - 1]].tip_radius +
              world.fingers[group[i]].tip_radius + kTipSpacing;
    const double middle = 0.5 * at.back();
    const double half_side = 0.5 * std::abs(world.object.size.dot(along));
    for (std::size_t i = 0; i < group.size(); ++i) {
      const double x = at[i] - middle;
      if (std::abs(x) > half_side - kOnSurface) {
        std::string names = "fingers ";
        for (std::size_t k = 0; k < group.size(); ++k)
          names += (k == 0                  ? ""
                    : k + 1 == group.size() ? " and "
                                            : ", ") +
                   world.fingers[group[k]].name;
        return names + " face one side of the box, too narrow for their fingertips side by side";
      }
      base[group[i]].point_O += x * along;
    }
  }
  return "";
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
  std::vector<Vector3d> root_O(n);
  for (int f = 0; f < n; ++f) {
    kin.emplace_back(world.fingers[f]);
    root_O[f] = R0.transpose() * (finger_root_W(world.fingers[f], kin[f]) - p0);
    base[f] = geometry.grasp_point(root_O[f]);
  }
  const std::vector<model::SurfacePoint> centred = base;
  // Told after reach: fingers that cannot reach the object are the first thing to fix.
  const std::string crowded = spread_shared_sides(world, root_O, automatic, base);
  // Levels 0, +step, -step, +2 step, ... within kLevelReach of the half height.
  const int levels = static_cast<int>(kLevelReach * half_height(world.object) / kLevelStep);
  std::string first_why;
  int first_finger = -1;
  bool found = false;
  double best_gap = -HUGE_VAL, best_level = 0;
  // At the best level: the least gap of the fingers without a null space, which cannot
  // move their links off the object once the tip is placed, its finger and link.
  Trial best_rigid;
  int best_rigid_finger = -1;
  for (int i = 0; i <= 2 * levels; ++i) {
    const double level = kLevelStep * ((i + 1) / 2) * (i % 2 == 1 ? 1 : -1);
    std::string why;
    double gap = HUGE_VAL;
    Trial rigid;
    int rigid_finger = -1;
    for (int f = 0; f < n && why.empty(); ++f) {
      if (!automatic[f]) continue;
      const model::SurfacePoint c =
          i == 0 ? base[f] : geometry.nearest_surface(base[f].point_O + Vector3d(0, 0, level));
      const Trial t = try_contact(g, world.fingers[f], kin[f], geometry, c, p0, R0, p1, R1);
      why = t.why;
      gap = std::min(gap, t.gap);
      if (kin[f].dof() <= 3 && t.gap < rigid.gap) {
        rigid = t;
        rigid_finger = f;
      }
      if (i == 0 && !why.empty()) first_finger = f;
    }
    if (i == 0) first_why = why;
    if (!why.empty()) continue;
    if (!found || gap > best_gap) {
      found = true;
      best_gap = gap;
      best_level = level;
      best_rigid = rigid;
      best_rigid_finger = rigid_finger;
    }
    if (gap >= kLinkMargin) break;  // the nearest level that clears
  }
  if (!found) {
    out.refusal = first_why + " at any height of the object " + levels_tried(levels) +
                  surface_only(kin[first_finger]);
    return out;
  }
  if (!crowded.empty()) {
    out.refusal = crowded;
    return out;
  }
  if (best_rigid_finger >= 0 && best_rigid.gap < -kInsideTolerance) {
    char why[320];
    std::snprintf(why, sizeof why,
                  "the fingers without a joint to spare cannot keep their links off the "
                  "object: at every height of it tried %s a link lies at least %.1f mm inside "
                  "it at its contact or at the lift's target (at the best height, finger %s's "
                  "link %d)",
                  levels_tried(levels).c_str(), -1000 * best_rigid.gap,
                  world.fingers[best_rigid_finger].name.c_str(), best_rigid.link + 1);
    out.refusal = why;
    return out;
  }
  out.level = best_level;
  out.gap = best_gap;
  for (int f = 0; f < n; ++f)
    if (automatic[f] && (best_level != 0 || base[f].point_O != centred[f].point_O))
      out.points[f] = geometry.nearest_surface(base[f].point_O + Vector3d(0, 0, best_level));
  return out;
}

}  // namespace handsim::control
