// The object a hand grasps: a box, a cylinder, a sphere, a capsule or a convex mesh, with
// its mass, inertia and friction, and the geometry queries the world, the controller and
// the renderer share: mass properties from the shape, the surface point a finger coming
// from a direction grasps, and the checks a mesh must pass. Eigen only; files are read by
// the scenario layer (scenario/mesh_file.h).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace handsim::model {

enum class ShapeKind { kBox, kCylinder, kSphere, kCapsule, kMesh };
// The scenario files' words for ShapeKind, indexed by its value.
inline constexpr std::array<const char*, 5> kShapeNames = {"box", "cylinder", "sphere", "capsule",
                                                           "mesh"};

// A closed convex polyhedron: triangles of vertex indices, wound counter-clockwise seen
// from outside (mesh_problem() checks all of this). Vertices in metres, in the mesh's own
// frame: the object's frame is at its centre of mass (mesh_properties()), with the same
// axes.
struct ConvexMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

// A face plane of a convex mesh, outward: n . x <= offset inside.
struct Plane {
  Eigen::Vector3d n;
  double offset;
};

// What a closed mesh's uniform solid has: volume, centre of mass (mesh frame) and the
// inertia about it at unit density.
struct MeshProperties {
  double volume = 0;                                       // m^3
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();      // m
  Eigen::Matrix3d unit_inertia = Eigen::Matrix3d::Zero();  // m^5: kg m^2 per kg/m^3
};

// "" for a mesh the world can use; else what is wrong, naming the first bad element
// ("triangle 12 ..."): fewer than 4 vertices or triangles, an index out of range, a
// triangle of no area, an edge not shared by exactly two triangles (open, or not
// manifold), inconsistent or inward winding, no volume, or a vertex outside a face's
// plane (not convex) by more than 1e-4 of the mesh's size (a file of 6 decimals rounds flat faces
// by more than 1e-6).
std::string mesh_problem(const ConvexMesh& mesh);
// The properties of a mesh that passed mesh_problem().
MeshProperties mesh_properties(const ConvexMesh& mesh);

// The object. The frame is at the centre of mass with z up: the cylinder's and the
// capsule's axes are its z axis.
struct ObjectModel {
  ShapeKind shape = ShapeKind::kBox;
  Eigen::Vector3d size = Eigen::Vector3d(0.03, 0.03, 0.06);  // box: full edge lengths, m
  double radius = 0.015;                                     // m: cylinder, sphere, capsule
  double length = 0.06;  // m: cylinder height; capsule: between its caps' centres
  ConvexMesh mesh;       // mesh
  double mass = 0.1;     // kg
  // kg m^2 about the centre of mass, object axes; none: a uniform solid of the shape.
  std::optional<Eigen::Matrix3d> inertia;
  Eigen::Vector3d position_W = Eigen::Vector3d(0, 0, 0.047);  // centre of mass at start
  double yaw = 0;                                             // rad, about z at start
  double friction = 1.0;                                      // with the fingertips
};

// The object's dimensions as a link shape's `size` (hand_model.h) has them: a box's edges;
// a cylinder's or a capsule's (radius, length); a sphere's (radius); none for a mesh.
Eigen::Vector3d shape_size(const ObjectModel& o);

// The inertia that is the truth: as given, or that of a uniform solid of the shape with
// the object's mass.
Eigen::Matrix3d object_inertia(const ObjectModel& o);
// "" for a symmetric positive-definite inertia whose principal moments satisfy the
// triangle inequality (every rigid body's do), else why not.
std::string inertia_problem(const Eigen::Matrix3d& I);

// A point of the object's surface and the outward normal there, object frame.
struct SurfacePoint {
  Eigen::Vector3d point_O;
  Eigen::Vector3d normal_O;  // unit
};

// The object's geometry, prepared once for the queries made while a run steps (they do
// not allocate).
class ObjectGeometry {
 public:
  // The object must have passed the loader's checks (a mesh: mesh_problem()).
  explicit ObjectGeometry(const ObjectModel& object);

  // Where a fingertip coming from `direction_O` (object frame, from the centre; its
  // vertical part is ignored) meets the surface at the centre's height. A box's finger
  // goes to the centre of the side face whose normal is closest to the direction; round
  // shapes and meshes are met along the direction itself.
  SurfacePoint grasp_point(const Eigen::Vector3d& direction_O) const;
  // Where the ray from the centre along `direction_O` (its vertical part ignored) leaves
  // the surface, for every shape (a box's too: anywhere on a side face).
  SurfacePoint surface_along(const Eigen::Vector3d& direction_O) const;
  // The point of the surface nearest `p_O` (object frame, inside or outside), and the
  // outward normal of the face it lies on: a box's or a mesh's face normal even at an
  // edge (the face the point is farthest outside of, or nearest inside), a cylinder's side
  // or cap, a round surface's own normal (x where p_O is on the centre or the axis).
  // Looks at every triangle of a mesh: for the loader and a controller's set-up, not for
  // each step.
  SurfacePoint nearest_surface(const Eigen::Vector3d& p_O) const;
  // The largest distance of a point of the surface from the vertical line through the
  // centre (m): a fingertip farther than this plus its radius clears the object.
  double horizontal_reach() const;
  // The mesh's vertices in the object's frame (centre of mass at the origin); empty for
  // the other shapes.
  const std::vector<Eigen::Vector3d>& mesh_vertices_O() const { return vertices_O_; }
  // Its face planes, object frame, one per triangle.
  const std::vector<Plane>& mesh_planes_O() const { return planes_O_; }
  const ObjectModel& object() const { return object_; }

 private:
  ObjectModel object_;
  std::vector<Eigen::Vector3d> vertices_O_;
  std::vector<Plane> planes_O_;
};

}  // namespace handsim::model
