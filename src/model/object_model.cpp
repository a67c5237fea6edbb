#include "handsim/model/object_model.h"
#include "handsim/model/tolerances.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace handsim::model {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

// The diagonal of the mesh's bounding box: the scale of its tolerances.
double extent(const ConvexMesh& mesh) {
  Vector3d lo = mesh.vertices.front(), hi = lo;
  for (const Vector3d& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return (hi - lo).norm();
}

Vector3d corner(const ConvexMesh& mesh, int triangle, int k) {
  return mesh.vertices[mesh.triangles[triangle][k]];
}

}  // namespace

std::string mesh_problem(const ConvexMesh& mesh) {
  const int nv = static_cast<int>(mesh.vertices.size());
  const int nt = static_cast<int>(mesh.triangles.size());
  if (nv < 4 || nt < 4)
    return "a solid needs at least 4 vertices and 4 triangles (this mesh has " +
           std::to_string(nv) + " and " + std::to_string(nt) + ")";
  for (int t = 0; t < nt; ++t)
    for (int i : mesh.triangles[t])
      if (i < 0 || i >= nv)
        return "triangle " + std::to_string(t + 1) + ": no vertex " + std::to_string(i + 1) +
               " (the mesh has " + std::to_string(nv) + ")";
  const double size = extent(mesh);
  const double tol = 1e-4 * size;
  for (int t = 0; t < nt; ++t) {
    const auto& [a, b, c] = mesh.triangles[t];
    const Vector3d n =
        (mesh.vertices[b] - mesh.vertices[a]).cross(mesh.vertices[c] - mesh.vertices[a]);
    if (a == b || b == c || a == c || !(n.norm() > kRelativeRounding * size * size))
      return "triangle " + std::to_string(t + 1) + " has no area";
  }
  // Closed and consistently wound: every directed edge once, and its reverse once.
  std::map<std::pair<int, int>, int> edges;  // directed edge -> its triangle
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::pair<int, int> e{mesh.triangles[t][k], mesh.triangles[t][(k + 1) % 3]};
      if (const auto [it, inserted] = edges.emplace(e, t); !inserted)
        return "triangles " + std::to_string(it->second + 1) + " and " + std::to_string(t + 1) +
               " run along edge " + std::to_string(e.first + 1) + "-" +
               std::to_string(e.second + 1) +
               " the same way (their winding differs, or more than two meet there)";
    }
  for (const auto& [e, t] : edges)
    if (edges.find({e.second, e.first}) == edges.end())
      return "triangle " + std::to_string(t + 1) + ": no other triangle shares its edge " +
             std::to_string(e.first + 1) + "-" + std::to_string(e.second + 1) +
             " (the mesh is not closed)";
  const MeshProperties p = mesh_properties(mesh);
  if (!(std::abs(p.volume) > kRelativeTolerance * size * size * size))
    return "the mesh encloses no volume";
  if (p.volume < 0)
    return "the triangles are wound clockwise seen from outside (their normals point in)";
  for (int t = 0; t < nt; ++t) {
    const Vector3d a = corner(mesh, t, 0);
    const Vector3d n = (corner(mesh, t, 1) - a).cross(corner(mesh, t, 2) - a).normalized();
    for (int i = 0; i < nv; ++i) {
      const double out = n.dot(mesh.vertices[i] - a);
      if (out > tol)
        return "not convex: vertex " + std::to_string(i + 1) + " is " + number(out) +
               " m outside the plane of triangle " + std::to_string(t + 1);
    }
  }
  // A sliver (within the convexity tolerance, a needle 4 m long and a fraction of a
  // millimetre across) gets an inertia, from sums of cancelling terms, that no rigid body
  // has: no object a hand can hold, and one ODE's mass would reject.
  if (const std::string why = inertia_problem(p.unit_inertia / p.volume); !why.empty())
    return "too thin for its inertia to be a rigid body's: per kg of mass, " + why;
  return "";
}

MeshProperties mesh_properties(const ConvexMesh& mesh) {
  // Sums over the tetrahedra from a reference point to each triangle; the reference is
  // the mean vertex, near the solid, so that the sums lose little to cancellation.
  Vector3d ref = Vector3d::Zero();
  for (const Vector3d& v : mesh.vertices) ref += v;
  ref /= static_cast<double>(mesh.vertices.size());
  double volume = 0;
  Vector3d first = Vector3d::Zero();   // integral of x
  Matrix3d second = Matrix3d::Zero();  // integral of x x^T
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Vector3d a = corner(mesh, static_cast<int>(t), 0) - ref;
    const Vector3d b = corner(mesh, static_cast<int>(t), 1) - ref;
    const Vector3d c = corner(mesh, static_cast<int>(t), 2) - ref;
    const double d = a.dot(b.cross(c));  // 6 x the signed volume
    const Vector3d s = a + b + c;
    volume += d / 6;
    first += d / 24 * s;
    second +=
        d / 120 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  MeshProperties p;
  p.volume = volume;
  if (volume == 0) return p;
  const Vector3d c = first / volume;
  const Matrix3d central = second - volume * c * c.transpose();
  p.centroid = ref + c;
  p.unit_inertia = central.trace() * Matrix3d::Identity() - central;
  return p;
}

Vector3d shape_size(const ObjectModel& o) {
  switch (o.shape) {
    case ShapeKind::kBox:
      return o.size;
    case ShapeKind::kCylinder:
    case ShapeKind::kCapsule:
      return {o.radius, o.length, 0};
    case ShapeKind::kSphere:
      return {o.radius, 0, 0};
    case ShapeKind::kMesh:
      break;
  }
  return Vector3d::Zero();
}

Matrix3d object_inertia(const ObjectModel& o) {
  if (o.inertia) return *o.inertia;
  const double m = o.mass, r2 = o.radius * o.radius, l = o.length;
  switch (o.shape) {
    case ShapeKind::kBox: {
      const Vector3d s2 = o.size.cwiseProduct(o.size);
      return (Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y()) * (m / 12)).asDiagonal();
    }
    case ShapeKind::kCylinder:
      return Vector3d(m * (3 * r2 + l * l) / 12, m * (3 * r2 + l * l) / 12, m * r2 / 2)
          .asDiagonal();
    case ShapeKind::kSphere:
      return Matrix3d::Identity() * (0.4 * m * r2);
    case ShapeKind::kCapsule: {
      // The cylinder and the two half-spheres share the mass by volume; each half-sphere's
      // centre of mass is 3r/8 beyond its end of the cylinder.
      const double cylinder = M_PI * r2 * l, spheres = 4.0 / 3.0 * M_PI * r2 * o.radius;
      const double mc = m * cylinder / (cylinder + spheres), ms = m - mc;
      const double across =
          mc * (3 * r2 + l * l) / 12 + ms * (0.4 * r2 + 0.25 * l * l + 0.375 * o.radius * l);
      return Vector3d(across, across, mc * r2 / 2 + ms * 0.4 * r2).asDiagonal();
    }
    case ShapeKind::kMesh: {
      const MeshProperties p = mesh_properties(o.mesh);
      return p.unit_inertia * (m / p.volume);
    }
  }
  return Matrix3d::Zero();
}

std::string inertia_problem(const Matrix3d& I) {
  if (!I.allFinite()) return "not finite";
  const double scale = I.cwiseAbs().maxCoeff();
  if (!((I - I.transpose()).cwiseAbs().maxCoeff() <= kRelativeRounding * scale))
    return "not symmetric";
  const Vector3d l =
      Eigen::SelfAdjointEigenSolver<Matrix3d>(I, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(l.minCoeff() > 0))
    return "not positive definite (smallest principal moment " + number(l.minCoeff()) + " kg m^2)";
  // Ascending: the largest is the only one that can exceed the sum of the other two.
  if (l(2) > (l(0) + l(1)) * (1 + kRelativeTolerance))
    return "no rigid body has these principal moments (" + number(l(2)) + " > " + number(l(0)) +
           " + " + number(l(1)) + " kg m^2)";
  return "";
}

ObjectGeometry::ObjectGeometry(const ObjectModel& object) : object_(object) {
  if (object_.shape != ShapeKind::kMesh) return;
  const Vector3d c = mesh_properties(object_.mesh).centroid;
  for (const Vector3d& v : object_.mesh.vertices) vertices_O_.push_back(v - c);
  for (const auto& [a, b, t] : object_.mesh.triangles) {
    const Vector3d& p = vertices_O_[a];
    const Vector3d n = (vertices_O_[b] - p).cross(vertices_O_[t] - p).normalized();
    planes_O_.push_back({n, n.dot(p)});
  }
}

namespace {
// The horizontal unit vector of d, or x where d is vertical.
Vector3d horizontal(const Vector3d& d) {
  const Vector3d h(d.x(), d.y(), 0);
  return h.norm() > kAngleRounding ? Vector3d(h.normalized()) : Vector3d(Vector3d::UnitX());
}
}  // namespace

SurfacePoint ObjectGeometry::grasp_point(const Vector3d& direction_O) const {
  if (object_.shape != ShapeKind::kBox) return surface_along(direction_O);
  const Vector3d d = horizontal(direction_O);
  const int axis = std::abs(d.x()) >= std::abs(d.y()) ? 0 : 1;
  Vector3d n = Vector3d::Zero();
  n(axis) = d(axis) >= 0 ? 1 : -1;
  return {0.5 * object_.size(axis) * n, n};
}

double ObjectGeometry::horizontal_reach() const {
  switch (object_.shape) {
    case ShapeKind::kBox:
      return 0.5 * object_.size.head<2>().norm();
    case ShapeKind::kCylinder:
    case ShapeKind::kSphere:
    case ShapeKind::kCapsule:
      return object_.radius;
    case ShapeKind::kMesh:
      break;
  }
  double r = 0;
  for (const Vector3d& v : vertices_O_) r = std::max(r, v.head<2>().norm());
  return r;
}

SurfacePoint ObjectGeometry::surface_along(const Vector3d& direction_O) const {
  const Vector3d d = horizontal(direction_O);
  switch (object_.shape) {
    case ShapeKind::kBox: {
      // The side face the ray leaves through: the axis it reaches first.
      const double tx =
          std::abs(d.x()) > kAngleRounding ? 0.5 * object_.size.x() / std::abs(d.x()) : HUGE_VAL;
      const double ty =
          std::abs(d.y()) > kAngleRounding ? 0.5 * object_.size.y() / std::abs(d.y()) : HUGE_VAL;
      const int axis = tx <= ty ? 0 : 1;
      Vector3d n = Vector3d::Zero();
      n(axis) = d(axis) >= 0 ? 1 : -1;
      return {std::min(tx, ty) * d, n};
    }
    case ShapeKind::kCylinder:
    case ShapeKind::kSphere:
    case ShapeKind::kCapsule:
      return {object_.radius * d, d};
    case ShapeKind::kMesh: {
      // The ray from the centre of mass (inside) leaves through the nearest plane it
      // crosses.
      double best = HUGE_VAL;
      Vector3d normal = d;
      for (const Plane& p : planes_O_) {
        const double along = p.n.dot(d);
        if (along <= kAngleRounding) continue;
        if (const double t = p.offset / along; t < best) {
          best = t;
          normal = p.n;
        }
      }
      return {best * d, normal};
    }
  }
  return {Vector3d::Zero(), d};
}

namespace {
// The point of triangle abc nearest p: by the region of the triangle's plane p projects
// into (a vertex's, an edge's or the face's), from the barycentric coordinates.
Vector3d nearest_on_triangle(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                             const Vector3d& c) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double sum = va + vb + vc;
  return a + ab * (vb / sum) + ac * (vc / sum);
}

// p/|p|, or x where p is (nearly) the origin.
Vector3d unit_or_x(const Vector3d& p) {
  return p.norm() > kLengthRounding ? Vector3d(p.normalized()) : Vector3d(Vector3d::UnitX());
}
}  // namespace

SurfacePoint ObjectGeometry::nearest_surface(const Vector3d& p_O) const {
  const double r = object_.radius, half_length = 0.5 * object_.length;
  switch (object_.shape) {
    case ShapeKind::kBox: {
      const Vector3d h = 0.5 * object_.size;
      // The face p is farthest outside of, or, inside, nearest to: the largest excess.
      int axis = 0;
      for (int k = 1; k < 3; ++k)
        if (std::abs(p_O(k)) - h(k) > std::abs(p_O(axis)) - h(axis)) axis = k;
      Vector3d n = Vector3d::Zero();
      n(axis) = p_O(axis) >= 0 ? 1 : -1;
      Vector3d q = p_O.cwiseMax(-h).cwiseMin(h);
      q(axis) = n(axis) * h(axis);
      return {q, n};
    }
    case ShapeKind::kSphere: {
      const Vector3d d = unit_or_x(p_O);
      return {r * d, d};
    }
    case ShapeKind::kCylinder: {
      const Vector3d radial = unit_or_x(Vector3d(p_O.x(), p_O.y(), 0));
      const double rho = p_O.head<2>().norm(), z = p_O.z();
      // As a box's: the side or the cap p is farther outside of (nearer inside).
      if (std::abs(z) - half_length > rho - r)
        return {Vector3d(rho > r ? r * radial.x() : p_O.x(), rho > r ? r * radial.y() : p_O.y(),
                         z >= 0 ? half_length : -half_length),
                Vector3d(0, 0, z >= 0 ? 1 : -1)};
      return {Vector3d(r * radial.x(), r * radial.y(), std::clamp(z, -half_length, half_length)),
              radial};
    }
    case ShapeKind::kCapsule: {
      const Vector3d c(0, 0, std::clamp(p_O.z(), -half_length, half_length));
      const Vector3d d = unit_or_x(p_O - c);
      return {c + r * d, d};
    }
    case ShapeKind::kMesh:
      break;
  }
  SurfacePoint best{Vector3d::Zero(), Vector3d::UnitX()};
  double best_distance = HUGE_VAL;
  for (std::size_t i = 0; i < object_.mesh.triangles.size(); ++i) {
    const auto& [a, b, c] = object_.mesh.triangles[i];
    const Vector3d q = nearest_on_triangle(p_O, vertices_O_[a], vertices_O_[b], vertices_O_[c]);
    // A point on an edge is nearest to both its triangles: the one whose plane p is
    // farthest outside of (nearest inside) holds it, as a box's face does.
    const double distance = (q - p_O).norm();
    if (distance < best_distance - kLengthRounding ||
        (distance <= best_distance + kLengthRounding &&
         planes_O_[i].n.dot(p_O) - planes_O_[i].offset > best.normal_O.dot(p_O - best.point_O))) {
      best_distance = std::min(best_distance, distance);
      best = {q, planes_O_[i].n};
    }
  }
  return best;
}

}  // namespace handsim::model
