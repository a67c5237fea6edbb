#include "handsim/model/hand_model.h"
#include "handsim/model/tolerances.h"

#include <cmath>

#include <Eigen/Geometry>

namespace handsim::model {

bool universal_knuckle_fits(const FingerModel& f) {
  if (f.dof() < 2) return false;
  const JointModel& j1 = f.joints[0];
  const JointModel& j2 = f.joints[1];
  const LinkModel& l1 = f.links[0];
  return l1.capsule() && (j1.anchor - j2.anchor).norm() <= kLengthTolerance &&
         std::abs(j1.axis.normalized().dot(j2.axis.normalized())) <= kDirectionTolerance &&
         (l1.to - l1.from).norm() <= kLengthTolerance &&
         (l1.from - j1.anchor).norm() <= kLengthTolerance;
}

bool within_tip(const FingerModel& f, const LinkShape& shape) {
  const Eigen::Matrix3d R = shape.rotation_F();
  const Eigen::Vector3d c = shape.position_F - f.tip_F;  // the shape's origin, from the tip
  const double reach = f.tip_radius + kLengthTolerance;
  const Eigen::Vector3d axis = R.col(2);  // a cylinder's or a capsule's
  const double half = 0.5 * shape.size.y();
  switch (shape.kind) {
    case ShapeKind::kSphere:
      return c.norm() + shape.size.x() <= reach;
    case ShapeKind::kCapsule:
      return (c + half * axis).norm() + shape.size.x() <= reach &&
             (c - half * axis).norm() + shape.size.x() <= reach;
    case ShapeKind::kCylinder:
      // The farthest points of an end disc are on its rim, away from the tip's axis.
      for (const double side : {-1.0, 1.0}) {
        const Eigen::Vector3d e = c + side * half * axis;
        const double along = e.dot(axis), across = (e - along * axis).norm();
        if (std::hypot(along, across + shape.size.x()) > reach) return false;
      }
      return true;
    case ShapeKind::kBox:
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d s((corner & 1) ? 0.5 : -0.5, (corner & 2) ? 0.5 : -0.5,
                                (corner & 4) ? 0.5 : -0.5);
        if ((c + R * s.cwiseProduct(shape.size)).norm() > reach) return false;
      }
      return true;
    case ShapeKind::kMesh:
      for (const Eigen::Vector3d& v : shape.mesh.vertices)
        if ((c + R * v).norm() > reach) return false;
      return !shape.mesh.vertices.empty();
  }
  return false;
}

Eigen::Matrix3d rotation_rpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Matrix3d LinkShape::rotation_F() const { return rotation_rpy(rpy); }

bool same_design(const FingerModel& a, const FingerModel& b) {
  if (a.dof() != b.dof() || a.links.size() != b.links.size()) return false;
  for (int k = 0; k < a.dof(); ++k) {
    const JointModel &x = a.joints[k], &y = b.joints[k];
    if (x.anchor != y.anchor || x.axis != y.axis || x.lower != y.lower || x.upper != y.upper ||
        x.torque_limit != y.torque_limit)
      return false;
  }
  for (std::size_t k = 0; k < a.links.size(); ++k) {
    const LinkModel &x = a.links[k], &y = b.links[k];
    if (x.from != y.from || x.to != y.to || x.radius != y.radius || x.mass != y.mass ||
        x.com != y.com || x.inertia != y.inertia || x.shapes.size() != y.shapes.size())
      return false;
    for (std::size_t i = 0; i < x.shapes.size(); ++i) {
      const LinkShape &u = x.shapes[i], &v = y.shapes[i];
      if (u.kind != v.kind || u.size != v.size || u.position_F != v.position_F || u.rpy != v.rpy)
        return false;
    }
  }
  return a.tip_F == b.tip_F && a.tip_radius == b.tip_radius && a.tip_mass == b.tip_mass &&
         a.ik_start == b.ik_start && a.knuckle == b.knuckle;
}

}  // namespace handsim::model
