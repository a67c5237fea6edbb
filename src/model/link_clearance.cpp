#include "handsim/model/link_clearance.h"

#include <algorithm>
#include <cmath>

#include "handsim/model/tolerances.h"

namespace handsim::model {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// What a gap is measured against: the object at its pose, and the fingertip's sphere,
// inside which no part of a link can touch the object before the tip does.
struct Scene {
  const ObjectGeometry& object;
  const Vector3d& p_WO;
  const Matrix3d& R_WO;
  Vector3d tip_W;
  double tip_radius;
};

// Widens `best` to the sphere of `radius` at p_W on link k where its gap is smaller.
void consider(const Scene& sc, const Vector3d& p_W, double radius, int k, LinkClearance& best) {
  if ((p_W - sc.tip_W).norm() + radius <= sc.tip_radius) return;
  const ObjectGeometry& object = sc.object;
  const Vector3d& p_WO = sc.p_WO;
  const Matrix3d& R_WO = sc.R_WO;
  const Vector3d p_O = R_WO.transpose() * (p_W - p_WO);
  const SurfacePoint s = object.nearest_surface(p_O);
  const Vector3d d = p_O - s.point_O;
  const bool outside = d.dot(s.normal_O) >= 0;
  const double distance = d.norm();
  const double gap = (outside ? distance : -distance) - radius;
  if (gap >= best.gap) return;
  best.gap = gap;
  best.link = k;
  best.point_W = p_W;
  // Along the way out: from the surface to the point outside, the face's normal where
  // the point is on the surface or inside.
  const Vector3d away_O =
      outside && distance > kLengthTolerance ? Vector3d(d / distance) : s.normal_O;
  best.away_W = R_WO * away_O;
}

// The spheres along the segment a-b (finger frame at zero angles), posed by X: a
// capsule.
void segment(const Scene& sc, const Eigen::Isometry3d& X, const Vector3d& a, const Vector3d& b,
             double radius, int k, LinkClearance& best) {
  for (int i = 0; i < kClearanceSamples; ++i) {
    const double s = static_cast<double>(i) / (kClearanceSamples - 1);
    consider(sc, X * (a + s * (b - a)), radius, k, best);
  }
}

// A flat-ended cylinder from a to b: the spheres inside it, from a radius in from each
// end, and the points of its two rims, which the spheres leave out.
void cylinder(const Scene& sc, const Eigen::Isometry3d& X, const Vector3d& a, const Vector3d& b,
              double radius, int k, LinkClearance& best) {
  const Vector3d axis = b - a;
  const double length = axis.norm();
  if (length <= kLengthTolerance) return;
  const Vector3d u = axis / length;
  if (length > 2 * radius) {
    segment(sc, X, a + radius * u, b - radius * u, radius, k, best);
  } else {
    consider(sc, X * (0.5 * (a + b)), 0.5 * length, k, best);
  }
  const Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
  for (int i = 0; i < kRimSamples; ++i) {
    const double angle = 2 * M_PI * i / kRimSamples;
    const Vector3d rim = radius * (std::cos(angle) * e1 + std::sin(angle) * e2);
    consider(sc, X * (a + rim), 0, k, best);
    consider(sc, X * (b + rim), 0, k, best);
  }
}

}  // namespace

LinkClearance link_clearance(const FingerKinematics& kin, const JointVector& q,
                             const ObjectGeometry& object, const Vector3d& p_WO,
                             const Matrix3d& R_WO) {
  LinkClearance best;
  const FingerModel& f = kin.model();
  const Scene sc{object, p_WO, R_WO, kin.tip_W(q), f.tip_radius};
  for (int k = 0; k < f.dof(); ++k) {
    const LinkModel& l = f.links[k];
    const Eigen::Isometry3d X = kin.link_pose(q, k);
    if (l.capsule()) {
      segment(sc, X, l.from, l.to, l.radius, k, best);
      continue;
    }
    for (const LinkShape& shape : l.shapes) {
      if (k == f.dof() - 1 && within_tip(f, shape)) continue;
      const Matrix3d R = shape.rotation_F();
      const Vector3d& c = shape.position_F;
      switch (shape.kind) {
        case ShapeKind::kSphere:
          consider(sc, X * c, shape.size(0), k, best);
          break;
        case ShapeKind::kCylinder: {
          const Vector3d half = R * Vector3d(0, 0, 0.5 * shape.size(1));
          cylinder(sc, X, c - half, c + half, shape.size(0), k, best);
          break;
        }
        case ShapeKind::kCapsule: {
          const Vector3d half = R * Vector3d(0, 0, 0.5 * shape.size(1));
          segment(sc, X, c - half, c + half, shape.size(0), k, best);
          break;
        }
        case ShapeKind::kBox: {
          int axis = 0;
          for (int i = 1; i < 3; ++i)
            if (shape.size(i) > shape.size(axis)) axis = i;
          Vector3d edge = Vector3d::Zero();
          edge(axis) = 0.5 * shape.size(axis);
          Vector3d cross = shape.size;
          cross(axis) = 0;
          segment(sc, X, c - R * edge, c + R * edge, 0.5 * cross.norm(), k, best);
          break;
        }
        case ShapeKind::kMesh:
          for (const Vector3d& v : shape.mesh.vertices) consider(sc, X * (c + R * v), 0, k, best);
          break;
      }
    }
  }
  return best;
}

}  // namespace handsim::model
