// The object's geometry: mesh checks, mass properties (the shapes' formulas against the
// divergence-theorem sums over fine tessellations of the same solids: two independent
// computations), the inertia check and the grasp points.
#include "handsim/model/object_model.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace handsim::model {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

ConvexMesh box_mesh(const Vector3d& size, const Vector3d& centre) {
  ConvexMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(
        centre + 0.5 * size.cwiseProduct(Vector3d(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1)));
  // Each face as two triangles, counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

// A solid of revolution about z through rings (radius, z) from the bottom pole to the top
// one (both poles on the axis), `slices` around.
ConvexMesh revolve(const std::vector<std::pair<double, double>>& rings, int slices) {
  ConvexMesh m;
  m.vertices.push_back({0, 0, rings.front().second});
  for (std::size_t r = 1; r + 1 < rings.size(); ++r)
    for (int j = 0; j < slices; ++j) {
      const double a = 2 * M_PI * j / slices;
      m.vertices.push_back(
          {rings[r].first * std::cos(a), rings[r].first * std::sin(a), rings[r].second});
    }
  m.vertices.push_back({0, 0, rings.back().second});
  const int inner = static_cast<int>(rings.size()) - 2,
            top = static_cast<int>(m.vertices.size()) - 1;
  auto at = [&](int ring, int j) { return 1 + ring * slices + (j % slices); };
  for (int j = 0; j < slices; ++j) {
    m.triangles.push_back({0, at(0, j + 1), at(0, j)});
    for (int r = 0; r + 1 < inner; ++r) {
      m.triangles.push_back({at(r, j), at(r, j + 1), at(r + 1, j + 1)});
      m.triangles.push_back({at(r, j), at(r + 1, j + 1), at(r + 1, j)});
    }
    m.triangles.push_back({top, at(inner - 1, j), at(inner - 1, j + 1)});
  }
  return m;
}

// Rings of a capsule (a sphere when length is 0) of radius r, `stacks` per half-sphere.
std::vector<std::pair<double, double>> capsule_rings(double r, double length, int stacks) {
  std::vector<std::pair<double, double>> rings;
  for (int i = 0; i <= stacks; ++i) {  // lower half, from the pole
    const double a = -M_PI / 2 + M_PI / 2 * i / stacks;
    rings.push_back({r * std::cos(a), r * std::sin(a) - length / 2});
  }
  for (int i = length > 0 ? 0 : 1; i <= stacks; ++i) {
    const double a = M_PI / 2 * i / stacks;
    rings.push_back({r * std::cos(a), r * std::sin(a) + length / 2});
  }
  return rings;
}

ObjectModel shaped(ShapeKind kind, double mass) {
  ObjectModel o;
  o.shape = kind;
  o.mass = mass;
  return o;
}

// Relative difference in the largest component.
double relative(const Matrix3d& a, const Matrix3d& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

TEST(ObjectModel, ABoxMeshHasTheBoxsVolumeCentreAndInertia) {
  const Vector3d size(0.03, 0.04, 0.06), centre(0.01, -0.02, 0.5);
  const ConvexMesh mesh = box_mesh(size, centre);
  ASSERT_EQ(mesh_problem(mesh), "");
  const MeshProperties p = mesh_properties(mesh);
  EXPECT_NEAR(p.volume, size.prod(), 1e-15);
  EXPECT_LT((p.centroid - centre).norm(), 1e-15);
  ObjectModel box = shaped(ShapeKind::kBox, 0.3);
  box.size = size;
  ObjectModel as_mesh = shaped(ShapeKind::kMesh, 0.3);
  as_mesh.mesh = mesh;
  EXPECT_LT(relative(object_inertia(as_mesh), object_inertia(box)), 1e-9);
  // And the box's formula itself: m (b^2 + c^2) / 12 about x.
  EXPECT_NEAR(object_inertia(box)(0, 0), 0.3 * (0.04 * 0.04 + 0.06 * 0.06) / 12, 1e-15);
}

TEST(ObjectModel, RoundShapesMatchFineTessellationsOfTheSameSolids) {
  constexpr int kSlices = 128, kStacks = 32;
  const double r = 0.012, length = 0.05, mass = 0.2;
  ObjectModel cylinder = shaped(ShapeKind::kCylinder, mass);
  cylinder.radius = r;
  cylinder.length = length;
  ObjectModel sphere = shaped(ShapeKind::kSphere, mass);
  sphere.radius = r;
  ObjectModel capsule = shaped(ShapeKind::kCapsule, mass);
  capsule.radius = r;
  capsule.length = length;
  // An inscribed polygon of n sides has the area of a circle of radius
  // r sqrt(sin(2 pi / n) n / (2 pi)): scale the rings so the volumes agree to first order.
  const double grow = 1 / std::sqrt(std::sin(2 * M_PI / kSlices) * kSlices / (2 * M_PI));
  const std::vector<std::pair<ObjectModel, ConvexMesh>> cases = {
      {cylinder,
       revolve({{0, -length / 2}, {r * grow, -length / 2}, {r * grow, length / 2}, {0, length / 2}},
               kSlices)},
      {sphere, revolve(capsule_rings(r * grow, 0, kStacks), kSlices)},
      {capsule, revolve(capsule_rings(r * grow, length, kStacks), kSlices)},
  };
  for (const auto& [shape, mesh] : cases) {
    SCOPED_TRACE(kShapeNames[static_cast<int>(shape.shape)]);
    ASSERT_EQ(mesh_problem(mesh), "");
    ObjectModel as_mesh = shaped(ShapeKind::kMesh, mass);
    as_mesh.mesh = mesh;
    EXPECT_LT(mesh_properties(mesh).centroid.norm(), 1e-12);
    EXPECT_LT(relative(object_inertia(as_mesh), object_inertia(shape)), 1e-3)
        << relative(object_inertia(as_mesh), object_inertia(shape));
  }
}

TEST(ObjectModel, GivenInertiaWins) {
  ObjectModel o = shaped(ShapeKind::kSphere, 1);
  o.inertia = Matrix3d(Vector3d(1e-3, 2e-3, 2.5e-3).asDiagonal());
  EXPECT_EQ(object_inertia(o), *o.inertia);
}

TEST(ObjectModel, MeshProblemsNameTheirElement) {
  const ConvexMesh box = box_mesh(Vector3d(0.02, 0.02, 0.02), Vector3d::Zero());
  ConvexMesh open = box;
  open.triangles.pop_back();
  EXPECT_NE(mesh_problem(open).find("not closed"), std::string::npos) << mesh_problem(open);
  ConvexMesh flipped_one = box;
  std::swap(flipped_one.triangles[3][1], flipped_one.triangles[3][2]);
  EXPECT_NE(mesh_problem(flipped_one).find("winding differs"), std::string::npos);
  ConvexMesh inward = box;
  for (auto& t : inward.triangles) std::swap(t[1], t[2]);
  EXPECT_NE(mesh_problem(inward).find("clockwise"), std::string::npos) << mesh_problem(inward);
  ConvexMesh dented = box;
  dented.vertices[7] *= 0.5;  // a corner pushed in: the faces around it fold inward
  EXPECT_NE(mesh_problem(dented).find("not convex"), std::string::npos) << mesh_problem(dented);
  ConvexMesh out_of_range = box;
  out_of_range.triangles[5][0] = 8;
  EXPECT_EQ(mesh_problem(out_of_range), "triangle 6: no vertex 9 (the mesh has 8)");
  ConvexMesh flat = box;
  flat.triangles[0] = {0, 0, 1};
  EXPECT_EQ(mesh_problem(flat), "triangle 1 has no area");
  EXPECT_NE(mesh_problem(ConvexMesh{}).find("at least 4"), std::string::npos);
  ConvexMesh squashed = box;  // every vertex on one plane: no volume
  for (auto& v : squashed.vertices) v.z() = 0;
  EXPECT_NE(mesh_problem(squashed), "");
}

TEST(ObjectModel, InertiaProblems) {
  EXPECT_EQ(inertia_problem(Matrix3d(Vector3d(1, 1, 1).asDiagonal())), "");
  EXPECT_NE(inertia_problem(Matrix3d(Vector3d(1, 0, 1).asDiagonal())).find("positive definite"),
            std::string::npos);
  EXPECT_NE(inertia_problem(Matrix3d(Vector3d(1, -1, 1).asDiagonal())).find("positive definite"),
            std::string::npos);
  EXPECT_NE(inertia_problem(Matrix3d(Vector3d(1, 1, 3).asDiagonal())).find("no rigid body"),
            std::string::npos);
  Matrix3d skew = Matrix3d::Identity();
  skew(0, 1) = 0.1;
  EXPECT_EQ(inertia_problem(skew), "not symmetric");
  // A thin rod's moments (0, I, I) are the limit: a hair above it is allowed.
  EXPECT_EQ(inertia_problem(Matrix3d(Vector3d(1e-9, 1, 1).asDiagonal())), "");
}

TEST(ObjectModel, GraspPoints) {
  ObjectModel box = shaped(ShapeKind::kBox, 0.1);
  box.size = Vector3d(0.03, 0.04, 0.06);
  // The nearest face's centre, whatever the direction's vertical part.
  SurfacePoint p = ObjectGeometry(box).grasp_point(Vector3d(0.2, 1, 5));
  EXPECT_EQ(p.point_O, Vector3d(0, 0.02, 0));
  EXPECT_EQ(p.normal_O, Vector3d(0, 1, 0));
  ObjectModel cylinder = shaped(ShapeKind::kCylinder, 0.1);
  cylinder.radius = 0.02;
  p = ObjectGeometry(cylinder).grasp_point(Vector3d(1, 1, 0));
  EXPECT_LT((p.point_O - Vector3d(0.02, 0.02, 0) / std::sqrt(2.0)).norm(), 1e-15);
  EXPECT_LT((p.normal_O - Vector3d(1, 1, 0) / std::sqrt(2.0)).norm(), 1e-15);
  // A hexagonal prism met at 10 degrees off a face's normal: on that face, along the ray.
  ObjectModel hexagon = shaped(ShapeKind::kMesh, 0.1);
  const double apothem = 0.02, circum = apothem / std::cos(M_PI / 6);
  hexagon.mesh = revolve({{0, -0.03}, {circum, -0.03}, {circum, 0.03}, {0, 0.03}}, 6);
  ASSERT_EQ(mesh_problem(hexagon.mesh), "");
  const ObjectGeometry g(hexagon);
  const double a = M_PI / 6 + 10 * M_PI / 180;  // the face between corners 0 and 60 deg
  p = g.grasp_point(Vector3d(std::cos(a), std::sin(a), 0));
  const Vector3d face_normal(std::cos(M_PI / 6), std::sin(M_PI / 6), 0);
  EXPECT_LT((p.normal_O - face_normal).norm(), 1e-12);
  EXPECT_NEAR(p.point_O.dot(face_normal), apothem, 1e-12);
  EXPECT_NEAR(p.point_O.normalized().dot(Vector3d(std::cos(a), std::sin(a), 0)), 1, 1e-12);
  // Along a ray, a box is met off its face centres: 20 degrees off +x leaves through the
  // +x face at 1.5 tan(20) cm along y; the widest section reaches the corners.
  const ObjectGeometry b(box);
  const double d = 20 * M_PI / 180;
  p = b.surface_along(Vector3d(std::cos(d), std::sin(d), 3));
  EXPECT_LT((p.point_O - Vector3d(0.015, 0.015 * std::tan(d), 0)).norm(), 1e-15);
  EXPECT_EQ(p.normal_O, Vector3d(1, 0, 0));
  p = b.surface_along(Vector3d(0.03, 0.04, 0));  // the corner: either face, on its edge
  EXPECT_LT((p.point_O - Vector3d(0.015, 0.02, 0)).norm(), 1e-15);
  EXPECT_NEAR(b.horizontal_reach(), 0.025, 1e-15);
  EXPECT_NEAR(ObjectGeometry(cylinder).horizontal_reach(), 0.02, 1e-15);
  EXPECT_NEAR(g.horizontal_reach(), circum, 1e-12);
}

// The nearest surface point, two ways: the shapes' own formulas against the triangles of
// a mesh of the same solid (exact for a box, within the tessellation's sag for the round
// shapes), for points inside, outside and on the surface.
TEST(ObjectModel, NearestSurfaceAgreesWithTheSameSolidAsAMesh) {
  ObjectModel box = shaped(ShapeKind::kBox, 0.1);
  box.size = Vector3d(0.03, 0.04, 0.06);
  ObjectModel cylinder = shaped(ShapeKind::kCylinder, 0.1);
  cylinder.radius = 0.02;
  cylinder.length = 0.05;
  ObjectModel sphere = shaped(ShapeKind::kSphere, 0.1);
  sphere.radius = 0.025;
  ObjectModel capsule = shaped(ShapeKind::kCapsule, 0.1);
  capsule.radius = 0.015;
  capsule.length = 0.04;
  const double r = cylinder.radius, h = cylinder.length / 2;
  const int slices = 128;
  struct Case {
    ObjectModel shape;
    ConvexMesh mesh;
    double sag;  // m: how far the mesh's faces lie inside the round surface at most
  };
  const std::vector<Case> cases = {
      {box, box_mesh(box.size, Vector3d::Zero()), 0},
      {cylinder, revolve({{0, -h}, {r, -h}, {r, h}, {0, h}}, slices),
       r * (1 - std::cos(M_PI / slices))},
      {sphere, revolve(capsule_rings(sphere.radius, 0, 32), slices), sphere.radius * 2e-3},
      {capsule, revolve(capsule_rings(capsule.radius, capsule.length, 32), slices),
       capsule.radius * 2e-3},
  };
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coordinate(-0.06, 0.06);
  for (const Case& c : cases) {
    ObjectModel as_mesh = shaped(ShapeKind::kMesh, 0.1);
    as_mesh.mesh = c.mesh;
    ASSERT_EQ(mesh_problem(as_mesh.mesh), "");
    const ObjectGeometry exact(c.shape), tessellated(as_mesh);
    const Vector3d centroid = mesh_properties(c.mesh).centroid;
    ASSERT_LT(centroid.norm(), 1e-9);  // the same frame
    int compared = 0;
    for (int i = 0; i < 300; ++i) {
      const Vector3d p(coordinate(random), coordinate(random), coordinate(random));
      const SurfacePoint a = exact.nearest_surface(p), b = tessellated.nearest_surface(p);
      SCOPED_TRACE(kShapeNames[static_cast<int>(c.shape.shape)] + std::string(" at ") +
                   std::to_string(p.x()) + " " + std::to_string(p.y()) + " " +
                   std::to_string(p.z()));
      EXPECT_NEAR(a.normal_O.norm(), 1, 1e-12);
      // On the surface, nearest: as near as the mesh's point, to within the sag.
      EXPECT_LE((a.point_O - p).norm(), (b.point_O - p).norm() + c.sag + 1e-12);
      EXPECT_LT((a.point_O - b.point_O).norm(), 2 * c.sag + 1e-9 + 0.02 * (a.point_O - p).norm());
      // The surface point maps to itself.
      EXPECT_LT((exact.nearest_surface(a.point_O).point_O - a.point_O).norm(), 1e-12);
      // The same face, where the point is not near an edge (there either face is right).
      const bool near_edge =
          (exact.nearest_surface(p + 1e-3 * a.normal_O).normal_O - a.normal_O).norm() > 1e-9 ||
          (a.point_O - p).norm() < 1e-3;
      if (near_edge) continue;
      ++compared;
      EXPECT_GT(a.normal_O.dot(b.normal_O), std::cos(2 * M_PI / slices * 2))
          << a.normal_O.transpose() << " / " << b.normal_O.transpose();
    }
    EXPECT_GT(compared, 100);
  }
  // On a box edge the face it is farthest outside of holds it.
  const SurfacePoint e = ObjectGeometry(box).nearest_surface(Vector3d(0.03, 0.021, 0.01));
  EXPECT_EQ(e.normal_O, Vector3d(1, 0, 0));
  EXPECT_LT((e.point_O - Vector3d(0.015, 0.02, 0.01)).norm(), 1e-15);
  // Inside, the nearest face: 1 mm under the cylinder's top, 15 mm in from its side.
  const SurfacePoint top = ObjectGeometry(cylinder).nearest_surface(Vector3d(0.005, 0, h - 0.001));
  EXPECT_EQ(top.normal_O, Vector3d(0, 0, 1));
  EXPECT_LT((top.point_O - Vector3d(0.005, 0, h)).norm(), 1e-15);
}

}  // namespace
}  // namespace handsim::model
