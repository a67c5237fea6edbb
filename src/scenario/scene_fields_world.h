// Field lists of the world: physics, the support, the object and its shapes and meshes.
// Included by scene_file.cpp alone, inside its unnamed namespace's scope: the field
// lists are templates that the readers, the writer and the key table instantiate there.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>

#include "fields.h"
#include "handsim/control/gait_planner.h"
#include "handsim/model/finger_kinematics.h"
#include "handsim/render/renderer.h"
#include "handsim/scenario/grasp_file.h"
#include "mesh_file.h"
#include "urdf_hand.h"
#include "yaml_reader.h"

#include <yaml-cpp/yaml.h>
#include "scene_rules.h"

namespace handsim::scenario {
namespace {

// ---- One field list per configuration struct. ----

template <typename A>
void fields(A& a, model::PhysicsModel& p) {
  a.field("time_step", p.time_step, Number{.lo = kMinTimeStep, .hi = kMaxTimeStep, .unit = "s"});
  a.field("gravity", p.gravity, Number{.lo = -kMaxGravity, .hi = kMaxGravity, .unit = "m/s^2"});
  a.field("contact_stiffness", p.contact_stiffness,
          Number{.lo = 0, .hi = kMaxGain, .lo_open = true, .unit = "N/m"});
  a.field("contact_damping", p.contact_damping, Number{.lo = 0, .hi = kMaxGain, .unit = "N s/m"});
  a.field("surface_layer", p.surface_layer, Number{.lo = 0, .hi = 0.01, .unit = "m"});
  a.field("max_correcting_velocity", p.max_correcting_velocity,
          Number{.lo = 0, .hi = kMaxSpeed, .lo_open = true, .unit = "m/s"});
  a.field("stepper", p.stepper, choice<model::Stepper>(model::kStepperNames));
  a.field("quickstep_iterations", p.quickstep_iterations, Integer{.lo = 1, .hi = 10000});
  a.field("max_contacts_per_pair", p.max_contacts_per_pair, Integer{.lo = 1, .hi = 8});
  a.field("friction", p.friction, choice<model::FrictionModel>(model::kFrictionModelNames));
  a.field("max_speed", p.max_speed,
          Number{.lo = 0, .hi = kMaxSpeed, .lo_open = true, .unit = "m/s"});
}

template <typename A>
void fields(A& a, model::SupportModel& support) {
  a.field("size", support.size, kSize);
  a.field("position", support.position_W, kPosition);
  a.field("friction", support.friction, kFriction);
}

// The object's keys that only some shapes have, as bits of 1 << ShapeKind.
constexpr unsigned shape_bit(model::ShapeKind k) { return 1u << static_cast<int>(k); }
constexpr unsigned kBoxOnly = shape_bit(model::ShapeKind::kBox);
constexpr unsigned kRound = shape_bit(model::ShapeKind::kCylinder) |
                            shape_bit(model::ShapeKind::kSphere) |
                            shape_bit(model::ShapeKind::kCapsule);
constexpr unsigned kLong =
    shape_bit(model::ShapeKind::kCylinder) | shape_bit(model::ShapeKind::kCapsule);

std::string shape_names(unsigned shapes) {
  std::string s;
  for (std::size_t k = 0; k < model::kShapeNames.size(); ++k)
    if (shapes & (1u << k)) s += (s.empty() ? "" : ", ") + std::string(model::kShapeNames[k]);
  return s;
}

// A key of some shapes only: written only for them.
template <typename Rule>
struct ShapeKey : Forwarding<Rule> {
  unsigned shapes;
  model::ShapeKind shape;
  ShapeKey(Rule r, unsigned s, model::ShapeKind k) : Forwarding<Rule>{r}, shapes(s), shape(k) {}
  template <typename T>
  bool omit(const T&) const {
    return !(shapes & shape_bit(shape));
  }
  std::string describe() const { return this->rule.describe() + " (" + shape_names(shapes) + ")"; }
};

// An inertia about the centre of mass: 3 numbers (the diagonal) or 6 (Ixx, Iyy, Izz, Ixy,
// Ixz, Iyz), positive definite with principal moments a rigid body can have.
struct Inertia {
  void read(const YamlNode& n, Eigen::Matrix3d& I) const {
    const std::size_t size = n.as_list().size();
    if (size != 3 && size != 6)
      n.error("expected 3 numbers (the diagonal) or 6 (Ixx, Iyy, Izz, Ixy, Ixz, Iyz)");
    const Eigen::VectorXd v = n.as_vector(static_cast<int>(size));
    I = v.head<3>().asDiagonal();
    if (size == 6) {
      I(0, 1) = I(1, 0) = v(3);
      I(0, 2) = I(2, 0) = v(4);
      I(1, 2) = I(2, 1) = v(5);
    }
    if (!(v.cwiseAbs().maxCoeff() <= 1e3)) n.error("every component must be within +-1000 kg m^2");
    if (const std::string why = model::inertia_problem(I); !why.empty()) n.error(why);
  }
  void read(const YamlNode& n, std::optional<Eigen::Matrix3d>& I) const {
    I.emplace();
    read(n, *I);
  }
  void write(YAML::Emitter& out, const Eigen::Matrix3d& I) const {
    const Eigen::Vector3d off(I(0, 1), I(0, 2), I(1, 2));
    if (off.isZero(0))
      emit_vector(out, I.diagonal());
    else
      emit_vector(out, (Eigen::VectorXd(6) << I.diagonal(), off).finished());
  }
  void write(YAML::Emitter& out, const std::optional<Eigen::Matrix3d>& I) const { write(out, *I); }
  bool omit(const std::optional<Eigen::Matrix3d>& I) const { return !I; }
  std::string describe() const {
    return "3 numbers (diagonal) or 6 (Ixx Iyy Izz Ixy Ixz Iyz), kg m^2";
  }
};

// What is wrong with an object's mesh (model::mesh_problem(), or its size), or "".
std::string mesh_error(const model::ConvexMesh& mesh) {
  if (std::string why = model::mesh_problem(mesh); !why.empty()) return why;
  Eigen::Vector3d lo = mesh.vertices.front(), hi = lo;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double across = (hi - lo).maxCoeff();
  if (across >= kMinLength && across <= kMaxLength) return "";
  return "the mesh is " + format_number(across) + " m across; expected " +
         format_number(kMinLength) + " to " + format_number(kMaxLength) +
         " m (mesh_scale converts other units)";
}

// `mesh`: an OBJ or STL file, read at `scale`; the resolved file has its vertices and
// triangles instead.
struct MeshFile {
  const double& scale;
  void read(const YamlNode& n, model::ConvexMesh& mesh) const {
    const std::filesystem::path path = n.as_file_path();
    try {
      mesh = read_mesh_file(path, scale);
    } catch (const LoadError& e) {
      n.error(e.what());
    }
    if (const std::string why = mesh_error(mesh); !why.empty()) n.error(path.string() + ": " + why);
  }
  std::string describe() const { return "an .obj or .stl file, relative to the file naming it"; }
};

// A triangle: three vertex numbers, from 1 in the file and from 0 in memory.
struct TriangleRule {
  void read(const YamlNode& n, std::array<int, 3>& t) const {
    const std::vector<YamlNode> items = n.as_list();
    if (items.size() != 3) n.error("expected 3 vertex numbers");
    for (int k = 0; k < 3; ++k) t[k] = items[k].as_int() - 1;
  }
  void write(YAML::Emitter& out, const std::array<int, 3>& t) const {
    out << YAML::Flow << YAML::BeginSeq << t[0] + 1 << t[1] + 1 << t[2] + 1 << YAML::EndSeq;
  }
  std::string describe() const {
    return "3 vertex numbers from 1, counter-clockwise seen from outside";
  }
};
struct VertexRule {
  void read(const YamlNode& n, Eigen::Vector3d& v) const {
    Vector3{.bound = kMaxLength}.read(n, v);
  }
  void write(YAML::Emitter& out, const Eigen::Vector3d& v) const { emit_vector(out, v); }
  std::string describe() const { return "3 numbers within +-" + format_number(kMaxLength) + " m"; }
};

// A mesh's keys, the object's or a link shape's: `mesh` (a file) and `mesh_scale`, read
// only; `vertices` and `triangles`, which the resolved file writes for a mesh (`is_mesh`).
template <typename A>
void mesh_fields(A& a, model::ConvexMesh& mesh, bool is_mesh) {
  double scale = 1;
  a.field("mesh_scale", scale, Number{.lo = 1e-6, .hi = 1e6}, Presence::kInputOnly);
  a.field("mesh", mesh, MeshFile{scale}, Presence::kInputOnly);
  if (std::is_same_v<A, Writer> && !is_mesh) return;
  a.list("vertices", mesh.vertices, Count{4, 3 * kMaxMeshTriangles, "vertices"},
         [](auto& item, Eigen::Vector3d& v) { item.value(v, VertexRule{}); });
  a.list("triangles", mesh.triangles, Count{4, kMaxMeshTriangles, "triangles"},
         [](auto& item, std::array<int, 3>& t) { item.value(t, TriangleRule{}); });
}

template <typename A>
void fields(A& a, model::ObjectModel& o) {
  using model::ShapeKind;
  a.field("shape", o.shape, choice<ShapeKind>(model::kShapeNames));
  const auto only = [&](auto rule, unsigned shapes) { return ShapeKey(rule, shapes, o.shape); };
  a.field("size", o.size, only(kSize, kBoxOnly));
  a.field("radius", o.radius, only(kLength, kRound));
  a.field("length", o.length, only(kLength, kLong));
  mesh_fields(a, o.mesh, o.shape == ShapeKind::kMesh);
  const std::string shape = model::kShapeNames[static_cast<int>(o.shape)];
  const bool mesh = o.shape == ShapeKind::kMesh;
  for (const char* key : {"mesh", "mesh_scale", "vertices", "triangles"})
    a.check(key, [&]() -> std::string {
      if (mesh || !a.has(key)) return "";
      return std::string("'") + key + "' belongs to a mesh object, not to a " + shape;
    });
  // The dimensions have no defaults: each shape gives its own.
  for (const auto& [key, shapes] :
       {std::pair{"size", kBoxOnly}, std::pair{"radius", kRound}, std::pair{"length", kLong}})
    a.check(key, [&, key = key, shapes = shapes]() -> std::string {
      const bool belongs = shapes & shape_bit(o.shape);
      if (a.has(key) && !belongs)
        return std::string("'") + key + "' belongs to a " + shape_names(shapes) +
               " object, not to a " + shape;
      if (belongs && !a.has(key)) return "a " + shape + " needs '" + key + "'";
      return "";
    });
  a.check(nullptr, [&]() -> std::string {
    if (!mesh || a.has("mesh") != (a.has("vertices") || a.has("triangles"))) return "";
    return "a mesh needs either 'mesh' (a file) or 'vertices' and 'triangles'";
  });
  a.check(a.has("vertices") ? "vertices" : "triangles", [&]() -> std::string {
    if (!mesh || a.has("mesh") || (a.has("vertices") && a.has("triangles"))) return "";
    return "a mesh needs both 'vertices' and 'triangles'";
  });
  a.check("mesh_scale", [&]() -> std::string {
    return a.has("mesh_scale") && !a.has("mesh") ? "'mesh_scale' scales a mesh file" : "";
  });
  a.check("vertices",
          [&]() -> std::string { return mesh && !a.has("mesh") ? mesh_error(o.mesh) : ""; });
  a.field("mass", o.mass, kMass, Presence::kRequired);
  a.field("inertia", o.inertia, Inertia{});
  a.field("position", o.position_W, kPosition, Presence::kRequired);
  a.field("yaw_deg", o.yaw, kYaw);
  a.field("friction", o.friction, kFriction);
}

}  // namespace
}  // namespace handsim::scenario
