#include "handsim/scenario/scene_file.h"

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

namespace handsim::scenario {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Physical ranges. Wide enough for any real hand and object, narrow enough that nothing
// reaching ODE trips its assertions (a 1e-9 kg box or a 1e-300 m radius does, in its LCP
// or its quaternion normalisation) and that no run takes more than minutes.
constexpr double kMinLength = 1e-4, kMaxLength = 10;  // m: sizes and radii
constexpr double kMinMass = 1e-5, kMaxMass = 1e3;     // kg
constexpr double kMaxCoordinate = 100;                // m: any position
constexpr double kMaxFriction = 100;
constexpr double kMinTimeStep = 1e-6, kMaxTimeStep = 0.1;  // s
constexpr double kMaxGravity = 1e3;                        // m/s^2
constexpr double kMaxGain = 1e9;                           // contact stiffness and damping
// m/s: the divergence check must stop a run long before ODE's state overflows.
constexpr double kMaxSpeed = 1e4;
constexpr double kMaxTorque = 1e4;  // N m
constexpr std::size_t kMaxPalmShapes = 64;
constexpr double kMaxForce = 1e4;  // N: a push, a force floor
constexpr double kMaxYawDeg = 360;
constexpr double kMaxRampTime = 10;    // s: the longest approach or break ramp
constexpr double kIkTolerance = 1e-6;  // m: an initial_tip is reached to within this

constexpr long kMaxPhysicsSteps = 10'000'000;  // minutes of wall time headless
// Steps x QuickStep iterations, what a step's cost grows with: 10^7 steps at 20.
constexpr double kMaxSolverSweeps = 2e8;
constexpr std::size_t kMaxCameras = 8;
constexpr double kMaxFps = 1000;
constexpr double kMaxFrames = 100'000;

bool whole(double x) { return std::abs(x - std::round(x)) <= 1e-9 * std::max(1.0, std::abs(x)); }

// After defaults: the period is a whole number of physics steps, the duration a whole
// number of periods, and the run within kMaxPhysicsSteps and kMaxSolverSweeps. The error
// names the key that the file set (the period, else the time step; the iterations), or the
// duration.
void check_timing(const Scenario& s, const YamlNode& duration,
                  const std::optional<YamlNode>& time_step, const std::optional<YamlNode>& period,
                  const std::optional<YamlNode>& iterations) {
  const double h = s.world.physics.time_step, T = s.control.period;
  const double steps = T / h;
  if (!whole(steps) || std::round(steps) < 1) {
    const std::string why = "control.period " + format_number(T) +
                            " s must be a whole number of physics steps (time_step " +
                            format_number(h) + " s)";
    if (period)
      period->error("must be a whole number of physics steps (time_step " + format_number(h) +
                    " s)");
    if (time_step) time_step->error(why + "; set control.period too");
    duration.error(why);
  }
  const double periods = s.duration / T;
  if (periods > static_cast<double>(kMaxPhysicsSteps) / std::round(steps))
    duration.error("at most " + std::to_string(kMaxPhysicsSteps) + " physics steps (" +
                   format_number(kMaxPhysicsSteps * h) + " s at time_step " + format_number(h) +
                   " s)");
  if (!whole(periods) || std::round(periods) < 1)
    duration.error("must be a whole number of control periods (" + format_number(T) + " s)");
  // The solver's cost: each step's QuickStep sweeps.
  const double sweeps = s.duration / h * s.world.physics.quickstep_iterations;
  if (sweeps > kMaxSolverSweeps) {
    const std::string why = "at most " + format_number(kMaxSolverSweeps) +
                            " physics steps x QuickStep iterations, here " +
                            format_number(s.duration / h) + " x " +
                            std::to_string(s.world.physics.quickstep_iterations);
    if (iterations) iterations->error(why);
    duration.error(why);
  }
}

// 8 hex digits of FNV-1a over the overrides, in order.
std::string overrides_tag(const std::vector<std::string>& overrides) {
  std::uint64_t h = 1469598103934665603ull;
  for (const std::string& o : overrides)
    for (unsigned char c : o + '\n') h = (h ^ c) * 1099511628211ull;
  char buf[9];
  std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(h ^ (h >> 32)));
  return buf;
}

// ---- Rules shared by the field lists below. ----

constexpr Vector3 kPosition{.bound = kMaxCoordinate, .unit = "m"};
constexpr Vector3 kAnyVector{};
constexpr Extent kSize{.lo = kMinLength, .hi = kMaxLength, .unit = "m"};
constexpr Number kLength{.lo = kMinLength, .hi = kMaxLength, .unit = "m"};
constexpr Number kMass{.lo = kMinMass, .hi = kMaxMass, .unit = "kg"};
constexpr Number kFriction{.lo = 0, .hi = kMaxFriction, .lo_open = true};
constexpr Number kYaw{.lo = -kMaxYawDeg, .hi = kMaxYawDeg, .unit = "deg", .scale = kDeg};
constexpr Positive kSeconds{.unit = "s"};
constexpr Integer kSigmaIterations{.lo = 1, .hi = kMaxSigmaIterations};

// A joint's [lower, upper] in degrees, stored in rad.
struct JointLimits {
  void read(const YamlNode& n, model::JointModel& j) const {
    const Eigen::VectorXd l = n.as_vector(2);
    if (!(l(0) < l(1)) || l(0) < -180 || l(1) > 180)
      n.error("expected [lower, upper] within [-180, 180]");
    j.lower = l(0) * kDeg;
    j.upper = l(1) * kDeg;
  }
  void write(YAML::Emitter& out, const model::JointModel& j) const {
    emit_vector(out, Eigen::Vector2d(j.lower / kDeg, j.upper / kDeg));
  }
  std::string describe() const { return "[lower, upper] within [-180, 180] deg"; }
};

// A finger, numbered from 1 in the file and from 0 in memory; -1 (none) is not written.
struct FingerNumber {
  int fingers;
  void read(const YamlNode& n, int& finger) const {
    finger = n.as_int() - 1;
    if (finger < 0 || finger >= fingers)
      n.error("no finger " + std::to_string(finger + 1) + " (the hand has " +
              std::to_string(fingers) + ")");
  }
  void write(YAML::Emitter& out, int finger) const { out << finger + 1; }
  bool omit(int finger) const { return finger < 0; }
  std::string describe() const { return "1 to the number of fingers"; }
};

// An unsigned 32-bit seed.
struct Seed {
  void read(const YamlNode& n, unsigned& v) const {
    const double x = n.as_double();
    if (!(x >= 0 && x <= 4294967295.0) || x != std::floor(x))
      n.error("expected a whole number from 0 to 4294967295");
    v = static_cast<unsigned>(x);
  }
  void write(YAML::Emitter& out, unsigned v) const { out << v; }
  std::string describe() const { return "a whole number from 0 to 4294967295"; }
};

// A rule that reads, writes and describes as `rule` does; the two below add to it.
template <typename Rule>
struct Forwarding {
  Rule rule;
  template <typename T>
  void read(const YamlNode& n, T& v) const {
    rule.read(n, v);
  }
  template <typename T>
  void write(YAML::Emitter& out, const T& v) const {
    rule.write(out, v);
  }
};

// A value whose default is another key's (the controller's model is the object's by
// default): the table says so instead of showing a number.
template <typename Rule>
struct SameAsObject : Forwarding<Rule> {
  const char* doc_default;
  SameAsObject(Rule r, const char* what) : Forwarding<Rule>{r}, doc_default(what) {}
  std::string describe() const { return this->rule.describe(); }
};

// Two bodies that pass through each other: finger names, "support" or "object".
struct BodyPair {
  const std::vector<model::FingerModel>& fingers;
  void read(const YamlNode& n, std::array<std::string, 2>& pair) const {
    const std::vector<YamlNode> items = n.as_list();
    if (items.size() != 2) n.error("expected a pair [a, b] of body names");
    for (int i = 0; i < 2; ++i) {
      pair[i] = items[i].as_string();
      bool known = pair[i] == "support" || pair[i] == "object" || pair[i] == "palm";
      for (const auto& f : fingers) known = known || f.name == pair[i];
      if (!known)
        items[i].error("no body named '" + cut_for_message(pair[i]) +
                       "' (a finger's name, support, object or palm)");
    }
    if (pair[0] == pair[1]) n.error("a body does not collide with itself");
  }
  void write(YAML::Emitter& out, const std::array<std::string, 2>& pair) const {
    out << YAML::Flow << YAML::BeginSeq << pair[0] << pair[1] << YAML::EndSeq;
  }
  std::string describe() const { return "[a, b]: finger names, support, object or palm"; }
};

// A key of some events only (a push's force, a turn's yaw): written only for them.
template <typename Rule>
struct EventOnly : Forwarding<Rule> {
  bool applies;
  const char* which;  // "push events only"
  EventOnly(Rule r, bool a, const char* w) : Forwarding<Rule>{r}, applies(a), which(w) {}
  template <typename T>
  bool omit(const T&) const {
    return !applies;
  }
  std::string describe() const { return this->rule.describe() + " (" + which + ")"; }
};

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

template <typename A>
void fields(A& a, model::JointModel& j) {
  a.field("anchor", j.anchor, kPosition, Presence::kRequired);
  a.field("axis", j.axis, Direction{}, Presence::kRequired);
  a.field("limits_deg", j, JointLimits{}, Presence::kRequired);
  a.field("torque_limit", j.torque_limit,
          Number{.lo = 0, .hi = kMaxTorque, .lo_open = true, .unit = "N m"}, Presence::kRequired);
}

constexpr std::array<const char*, 5> kLinkShapeNames = {"box", "cylinder", "sphere", "capsule",
                                                        "mesh"};

// A link shape's dimensions, as many as its kind has: a box's 3 edges, a cylinder's or
// a capsule's radius and length, a sphere's radius.
struct ShapeSize {
  model::ShapeKind kind;
  int count() const {
    switch (kind) {
      case model::ShapeKind::kBox:
        return 3;
      case model::ShapeKind::kSphere:
        return 1;
      case model::ShapeKind::kMesh:
        return 0;
      default:
        return 2;
    }
  }
  bool omit(const Eigen::Vector3d&) const { return count() == 0; }
  void read(const YamlNode& n, Eigen::Vector3d& v) const {
    const int c = count();
    if (c == 0) n.error("a mesh has no 'size': its vertices give it");
    if (n.as_list().size() != static_cast<std::size_t>(c))
      n.error("expected " + std::to_string(c) + (c == 1 ? " number" : " numbers") + " for a " +
              kLinkShapeNames[static_cast<int>(kind)] + " (" + describe() + ")");
    v.setZero();
    v.head(c) = n.as_vector(c);
    if (!(v.head(c).minCoeff() >= kMinLength && v.head(c).maxCoeff() <= kMaxLength))
      n.error("every number must be in [" + format_number(kMinLength) + ", " +
              format_number(kMaxLength) + "] m");
  }
  void write(YAML::Emitter& out, const Eigen::Vector3d& v) const {
    emit_vector(out, Eigen::VectorXd(v.head(count())));
  }
  std::string describe() const {
    return "box: 3 edges; cylinder, capsule: radius, length; sphere: radius; m (not a mesh)";
  }
};

template <typename A>
void fields(A& a, model::LinkShape& shape) {
  a.field("shape", shape.kind, choice<model::ShapeKind>(kLinkShapeNames), Presence::kRequired);
  const bool mesh = shape.kind == model::ShapeKind::kMesh;
  a.field("size", shape.size, ShapeSize{shape.kind});
  // A mesh as the object's is: a file, or its vertices and triangles (in the shape's frame).
  mesh_fields(a, shape.mesh, mesh);
  a.check(nullptr, [&]() -> std::string {
    const bool given = a.has("mesh") || a.has("vertices") || a.has("triangles");
    if (!mesh && given) return "'mesh', 'vertices' and 'triangles' belong to a mesh shape";
    if (!mesh && !a.has("size")) return "missing required key 'size'";
    if (mesh && a.has("size")) return "a mesh has no 'size': its vertices give it";
    if (mesh && a.has("mesh") == (a.has("vertices") || a.has("triangles")))
      return "a mesh needs either 'mesh' (a file) or 'vertices' and 'triangles'";
    if (mesh && !a.has("mesh") && !(a.has("vertices") && a.has("triangles")))
      return "a mesh needs both 'vertices' and 'triangles'";
    if (mesh && !a.has("mesh")) return mesh_error(shape.mesh);
    return "";
  });
  a.field("position", shape.position_F, kPosition);
  // Roll, pitch and yaw: about x, then y, then z (URDF's rpy).
  a.field("rpy_deg", shape.rpy, Vector3{.bound = 360, .unit = "deg", .scale = kDeg});
}

// A link: a capsule (from, to, radius, mass), or `shapes` with its mass, centre of mass
// and inertia.
template <typename A>
void fields(A& a, model::LinkModel& l) {
  a.field("mass", l.mass, kMass, Presence::kRequired);
  // The Writer writes one kind of link's keys; the other archives see both.
  const bool capsule = !std::is_same_v<A, Writer> || l.capsule();
  const bool solid = !std::is_same_v<A, Writer> || !l.capsule();
  if (solid)
    a.list("shapes", l.shapes, Count{1, 16, "shapes"},
           [](auto& item, model::LinkShape& shape) { fields(item, shape); });
  if (capsule) {
    a.field("from", l.from, kPosition);
    a.field("to", l.to, kPosition);
    a.field("radius", l.radius, kLength);
  }
  if (solid) {
    a.field("com", l.com, kPosition);
    a.field("inertia", l.inertia, Inertia{});
  }
  a.check(nullptr, [&]() -> std::string {
    const bool shapes = a.has("shapes");
    for (const char* key : {"from", "to", "radius"}) {
      if (shapes && a.has(key))
        return std::string("'") + key +
               "' is a capsule link's; a link with shapes has com and inertia";
      if (!shapes && !a.has(key)) return std::string("missing required key '") + key + "'";
    }
    for (const char* key : {"com", "inertia"}) {
      if (!shapes && a.has(key)) return std::string("'") + key + "' belongs to a link with shapes";
      if (shapes && !a.has(key)) return std::string("missing required key '") + key + "'";
    }
    return "";
  });
}

// One angle per joint of the finger, in degrees, stored in rad.
struct JointAngles {
  int joints;
  void read(const YamlNode& n, model::JointVector& q) const {
    if (n.as_list().size() != static_cast<std::size_t>(joints))
      n.error("expected " + std::to_string(joints) + " numbers, one per joint of the finger");
    q = n.as_vector(joints) * kDeg;
  }
  void write(YAML::Emitter& out, const model::JointVector& q) const {
    emit_vector(out, Eigen::VectorXd(q / kDeg));
  }
  std::string describe() const { return "one number per joint, deg"; }
};

// "" if every angle of q is within its joint's limits, else the first joint that is not.
std::string outside_limits(const model::FingerModel& f, const model::JointVector& q) {
  for (int k = 0; k < f.dof(); ++k)
    if (q(k) < f.joints[k].lower || q(k) > f.joints[k].upper)
      return "joint " + std::to_string(k + 1) + " is outside its limits";
  return "";
}

// Defaults sized to a finger's joints: zero angles, and inverse kinematics from the middle
// of every joint's range.
void joint_defaults(model::FingerModel& f) {
  f.initial_joints = model::JointVector::Zero(f.dof());
  f.ik_start.resize(f.dof());
  for (int k = 0; k < f.dof(); ++k) f.ik_start(k) = 0.5 * (f.joints[k].lower + f.joints[k].upper);
}

// A finger's design: hand.finger (every key required), or a finger's own (every key
// optional: what it does not give is hand.finger's).
template <typename A>
void joint_and_link_fields(A& a, model::FingerModel& f, Presence p) {
  constexpr std::size_t kMax = model::kMaxJointsPerFinger;
  a.list(
      "joints", f.joints, Count{1, kMax, "joints"},
      [](auto& j, model::JointModel& joint) { fields(j, joint); }, p);
  a.list(
      "links", f.links, Count{1, kMax, "links"},
      [](auto& l, model::LinkModel& link) { fields(l, link); }, p);
}

template <typename A>
void design_fields(A& a, model::FingerModel& f, Presence p) {
  joint_and_link_fields(a, f, p);
  a.check(a.has("links") || !a.has("joints") ? "links" : "joints", [&]() -> std::string {
    if (f.links.size() == f.joints.size()) return "";
    return std::to_string(f.links.size()) + " links for " + std::to_string(f.joints.size()) +
           " joints: joint k moves link k";
  });
  if (A::kReading && (p == Presence::kRequired || a.has("joints"))) joint_defaults(f);
  a.section(
      "tip",
      [&](auto& t) {
        t.field("position", f.tip_F, kPosition, Presence::kRequired);
        t.field("radius", f.tip_radius, kLength, Presence::kRequired);
        t.field("mass", f.tip_mass, kMass, Presence::kRequired);
      },
      p);
  a.field("ik_start_deg", f.ik_start, JointAngles{f.dof()});
  a.check("ik_start_deg", [&] { return outside_limits(f, f.ik_start); });
  a.field("knuckle", f.knuckle, choice<model::Knuckle>(model::kKnuckleNames));
  a.check("knuckle", [&]() -> std::string {
    if (f.knuckle != model::Knuckle::kUniversal || model::universal_knuckle_fits(f)) return "";
    return "a universal knuckle needs joints 1 and 2 on one anchor with perpendicular axes, "
           "and link 1 a sphere on it";
  });
}

// ---- Values from a URDF, held to the YAML hand's rules ----

// The first rule a value breaks: the key within the visited fields ("links[2].mass") and
// what is wrong; `key` is empty when every value passes.
struct BrokenRule {
  std::string key, what;
};

// `value`, written as the resolved scenario.yaml writes it and read back by the same
// list of fields into a copy: every value must pass the rules a YAML hand's does.
template <typename T, typename Visit>
BrokenRule broken_rule(const T& value, Visit&& visit) {
  T copy = value;
  YAML::Emitter out;
  {
    Writer w(out);
    visit(w, copy);
  }
  T back = value;
  try {
    Reader::map(YamlNode::parse(out.c_str(), "urdf"), [&](auto& a) { visit(a, back); });
  } catch (const LoadError& e) {
    // "urdf:L:C: key 'links[2].mass': must be in ..." (the place is in the text above).
    const std::string m = e.what();
    const std::size_t k = m.find(": key '");
    const std::size_t end = k == std::string::npos ? k : m.find("': ", k + 7);
    if (end == std::string::npos) return {"?", m};
    return {m.substr(k + 7, end - k - 7), m.substr(end + 3)};
  }
  return {};
}

// The index N - 1 of `list[N]` at the start of `key`, and the rest of the key after it;
// -1 if the key does not start with that list.
std::pair<int, std::string> item_of(const std::string& key, const std::string& list) {
  if (key.rfind(list + "[", 0) != 0) return {-1, ""};
  const std::size_t close = key.find(']', list.size());
  if (close == std::string::npos) return {-1, ""};
  const int n = std::atoi(key.c_str() + list.size() + 1);
  return {n - 1, key.substr(close + 1)};
}

// The URDF element behind `key` ("joints[2].torque_limit", "links[1].shapes[2].size").
std::string urdf_element(const std::string& key, const UrdfHand::FingerSource& src) {
  const auto at = [](const std::vector<std::string>& v, int i) {
    return i >= 0 && i < static_cast<int>(v.size()) ? v[static_cast<std::size_t>(i)] : "?";
  };
  if (const auto [j, rest] = item_of(key, "joints"); j >= 0)
    return "joint '" + at(src.joints, j) + "'";
  const auto [l, rest] = item_of(key, "links");
  if (l < 0) return "the finger";
  if (const auto [shape, more] = item_of(rest.substr(rest.empty() ? 0 : 1), "shapes"); shape >= 0) {
    const std::vector<std::string> none;
    const auto& shapes = l < static_cast<int>(src.shapes.size()) ? src.shapes[l] : none;
    if (shape < static_cast<int>(shapes.size()))
      return "link '" + shapes[shape] + "' (collision shape " + std::to_string(shape + 1) + ")";
  }
  return "link '" + at(src.links, l) + "'";
}

// One finger of hand.fingers: where it is, its own design keys where it differs from
// hand.finger (a thumb), and its initial pose, as joint angles or as a fingertip position
// (solved by inverse kinematics from ik_start_deg; the resolved file has the angles).
// A hand read from a URDF (hand.urdf), and where its palm is.
struct UrdfContext {
  const UrdfHand* hand = nullptr;  // null: the hand is hand.finger and hand.fingers
  std::string palm;                // a link's name, "" for the URDF's root
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

template <typename A>
void finger_fields(A& a, model::FingerModel& f, const model::FingerModel& design,
                   const UrdfContext& urdf) {
  a.field("name", f.name, Text{}, Presence::kRequired);
  // A URDF finger's place is the palm's.
  const Presence placed = urdf.hand ? Presence::kOptional : Presence::kRequired;
  a.field("base", f.base_W, kPosition, placed);
  a.field("yaw_deg", f.yaw, kYaw, placed);
  std::string tip_link;
  a.field("tip_link", tip_link, Text{}, Presence::kInputOnly);
  Eigen::Isometry3d tip_frame = Eigen::Isometry3d::Identity();
  a.check("tip_link", [&]() -> std::string {
    if (!urdf.hand) return a.has("tip_link") ? "'tip_link' names a link of hand.urdf" : "";
    if (!a.has("tip_link")) return "missing required key 'tip_link' (a link of hand.urdf)";
    if (a.has("base") || a.has("yaw_deg"))
      return "a URDF finger is placed by hand.position and hand.rpy_deg, not by base or yaw_deg";
    if (a.has("joints") || a.has("links"))
      return "a URDF finger's joints and links come from the URDF";
    if (!a.has("tip")) return "missing required key 'tip' (its sphere, in the tip link's frame)";
    UrdfHand::FingerSource source;
    const std::string why =
        urdf.hand->finger(urdf.palm, tip_link, urdf.rotation, f, tip_frame, source);
    if (!why.empty()) return why;
    const BrokenRule broken = broken_rule(f, [](auto& d, model::FingerModel& g) {
      joint_and_link_fields(d, g, Presence::kRequired);
    });
    if (!broken.key.empty())
      return urdf_element(broken.key, source) + " of " + urdf.hand->path() + ": " + broken.key +
             ": " + broken.what;
    f.base_W = urdf.position;
    f.yaw = 0;
    joint_defaults(f);
    return "";
  });
  // Written only for a finger whose design is not hand.finger's.
  if (!std::is_same_v<A, Writer> || !model::same_design(f, design))
    design_fields(a, f, Presence::kOptional);
  // A URDF tip's position is in its link's frame.
  if (A::kReading && urdf.hand) f.tip_F = tip_frame * f.tip_F;
  a.field("initial_joints_deg", f.initial_joints, JointAngles{f.dof()});
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  a.field("initial_tip", tip, Vector3{.unit = "m"}, Presence::kInputOnly);
  a.check(nullptr, [&]() -> std::string {
    if (a.has("initial_joints_deg") != a.has("initial_tip")) return "";
    return "give exactly one of initial_joints_deg and initial_tip";
  });
  a.check("initial_joints_deg", [&] { return outside_limits(f, f.initial_joints); });
  a.check("initial_tip", [&]() -> std::string {
    if (!a.has("initial_tip")) return "";
    if (!model::FingerKinematics(f).inverse(tip, f.ik_start, f.initial_joints, kIkTolerance))
      return "the fingertip cannot reach this point within the joint limits";
    return "";
  });
}

// hand.urdf: a URDF file, relative to the file naming it.
struct UrdfFile {
  void read(const YamlNode& n, std::optional<UrdfHand>& hand) const {
    const std::filesystem::path path = n.as_file_path();
    try {
      hand.emplace(path);
    } catch (const LoadError& e) {
      n.error(e.what());
    }
  }
  std::string describe() const { return "a URDF file, relative to the file naming it"; }
};

template <typename A>
void hand_fields(A& a, std::vector<model::FingerModel>& fingers,
                 std::vector<model::LinkShape>& palm) {
  // Read: every finger starts as the design. Written: finger 1's design stands for all.
  model::FingerModel design = fingers.empty() ? model::FingerModel{} : fingers.front();
  // A hand from a URDF: read only; the resolved file holds what was read from it.
  std::optional<UrdfHand> urdf;
  UrdfContext context;
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  a.field("urdf", urdf, UrdfFile{}, Presence::kInputOnly);
  a.field("palm", context.palm, Text{}, Presence::kInputOnly);
  a.field("position", context.position, kPosition, Presence::kInputOnly);
  a.field("rpy_deg", rpy, Vector3{.bound = 360, .unit = "deg", .scale = kDeg},
          Presence::kInputOnly);
  a.check(nullptr, [&]() -> std::string {
    if (a.has("urdf") && a.has("finger")) return "a hand is hand.urdf or hand.finger, not both";
    for (const char* key : {"palm", "position", "rpy_deg"})
      if (a.has(key) && !a.has("urdf"))
        return std::string("'") + key + "' places a hand from hand.urdf";
    return "";
  });
  if (urdf) {
    context.hand = &*urdf;
    context.rotation = model::rotation_rpy(rpy);
  }
  // The palm's shapes, in world axes: a URDF's palm, or as the resolved file wrote them.
  const auto palm_list = [](auto& h, std::vector<model::LinkShape>& shapes) {
    h.list("palm_shapes", shapes, Count{.max = kMaxPalmShapes, .noun = "shapes"},
           [](auto& item, model::LinkShape& shape) { fields(item, shape); });
  };
  palm_list(a, palm);
  a.check("palm_shapes", [&]() -> std::string {
    if (!urdf) return "";
    if (a.has("palm_shapes")) return "a URDF hand's palm shapes come from hand.urdf";
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = context.rotation;
    pose.translation() = context.position;
    std::vector<std::string> links;
    if (std::string why = urdf->palm_shapes(context.palm, pose, kMaxPalmShapes, palm, links);
        !why.empty())
      return why;
    const BrokenRule broken = broken_rule(palm, palm_list);
    if (broken.key.empty()) return "";
    const int k = item_of(broken.key, "palm_shapes").first;
    return "link '" + (k >= 0 && k < static_cast<int>(links.size()) ? links[k] : "?") + "' of " +
           urdf->path() + ": " + broken.key + ": " + broken.what;
  });
  const bool from_urdf = A::kReading && a.has("urdf");
  a.section(
      "finger", [&](auto& d) { design_fields(d, design, Presence::kRequired); },
      from_urdf ? Presence::kOptional : Presence::kRequired);
  a.list(
      "fingers", fingers, Count{1, 8, "fingers"},
      [&](auto& item, model::FingerModel& f) { finger_fields(item, f, design, context); },
      Presence::kRequired, [&] { return design; });
}

template <typename A>
void fields(A& a, control::GraspConfig& g) {
  a.field("clearance", g.clearance, Positive{"m"});
  a.field("approach_duration", g.approach_duration,
          Number{.lo = 0, .hi = kMaxRampTime, .unit = "s"});
  a.field("close_speed", g.close_speed, Number{.lo = 0, .hi = 1, .lo_open = true, .unit = "m/s"});
  a.field("close_force", g.close_force, Positive{"N"});
  a.field("squeeze_ramp", g.squeeze_ramp, kSeconds);
  a.field("target_position", g.target_position_W, kPosition);
  a.field("target_yaw_deg", g.target_yaw, kYaw);
  a.field("lift_duration", g.lift_duration, kSeconds);
  a.field("kp", g.kp, Positive{"1/s^2"});
  a.field("kv", g.kv, Positive{"1/s"});
  a.field("ki", g.ki, Number{.lo = 0, .hi = 1e9, .unit = "1/s^3"});
  a.field("kr", g.kr, Positive{"1/s^2"});
  a.field("kw", g.kw, Positive{"1/s"});
  a.field("force_gain", g.force_gain, Number{.lo = 0, .hi = 10});
  a.field("break_ramp", g.break_ramp, Number{.lo = 0, .hi = kMaxRampTime, .unit = "s"});
  a.field("withdraw", g.withdraw, Positive{"m"});
  a.field("friction_margin", g.friction_margin, Number{.lo = 0, .hi = 1, .lo_open = true});
  a.field("alpha", g.alpha, Number{.lo = 0, .hi = 1, .lo_open = true, .hi_open = true});
  a.field("dead_band", g.dead_band, Number{.lo = 0, .hi = 1, .lo_open = true});
  a.field("max_iterations", g.max_iterations, kSigmaIterations);
  a.field("warm_start", g.warm_start, Boolean{});
  a.field("solver", g.solver, choice<control::SolverPolicy>(control::kSolverPolicyNames));
  a.field("min_normal_force", g.min_normal_force, Number{.lo = 0, .hi = kMaxForce, .unit = "N"});
  a.field("sigma_min_normal_force", g.sigma_min_normal_force,
          Number{.lo = 0, .hi = kMaxForce, .unit = "N"});
  a.section("gait", [&](auto& t) {
    control::GaitConfig& gait = g.gait;
    t.field("plan", gait.plan, Boolean{});
    t.field("max_step_deg", gait.max_step,
            Number{.lo = 0, .hi = 90, .lo_open = true, .unit = "deg", .scale = kDeg});
    t.field("turn_duration", gait.turn_duration, kSeconds);
    t.field("move_duration", gait.move_duration, kSeconds);
    t.field("settle", gait.settle, Number{.lo = 0, .hi = kMaxRampTime, .unit = "s"});
  });
}

// What the controller believes about the object; the loader starts it at the truth.
template <typename A>
void fields(A& a, control::ObjectBelief& m) {
  a.field("mass", m.mass, SameAsObject<Number>{kMass, "the object's"});
  a.field("friction", m.friction, SameAsObject<Number>{kFriction, "the object's"});
  a.field("inertia", m.inertia, SameAsObject<Inertia>{Inertia{}, "the object's"});
}

template <typename A>
void fields(A& a, control::ControlConfig& c) {
  a.field("period", c.period, kSeconds);
  a.field("controller", c.controller, choice<control::ControllerKind>(control::kControllerNames));
  a.field("joint_kp", c.joint_kp, Positive{"N m/rad"});
  a.field("joint_kd", c.joint_kd, Number{.lo = 0, .hi = 1e6, .unit = "N m s/rad"});
  a.field("press_force", c.press_force_W, Vector3{.unit = "N"});
  a.field("force_ramp", c.force_ramp, kSeconds);
  a.section("grasp", [&](auto& g) { fields(g, c.grasp); });
  a.section("model", [&](auto& m) { fields(m, c.model); });
}

// Events fire at the start of a control period; the last one starts at `last_start`.
template <typename A>
void event_fields(A& a, control::TimelineEvent& e,
                  const std::vector<control::TimelineEvent>& before, double duration,
                  double last_start, int fingers) {
  a.field("time", e.time, Number{.lo = 0, .hi = duration, .unit = "s", .hi_name = "duration"},
          Presence::kRequired);
  a.check("time", [&]() -> std::string {
    if (!before.empty() && e.time < before.back().time) return "events must be in time order";
    if (e.time > last_start + kTimeTolerance)
      return "never fires: events fire at the start of a control period, the last at t = " +
             format_number(last_start) + " s";
    return "";
  });
  a.field("event", e.event, choice<control::Event>(control::kEventNames), Presence::kRequired);
  a.check("finger", [&]() -> std::string {
    if (control::event_has_finger(e.event) && !a.has("finger"))
      return "missing required key 'finger'";
    if (!control::event_has_finger(e.event) && a.has("finger"))
      return std::string("'") + to_string(e.event) + "' concerns the whole hand, not a finger";
    return "";
  });
  a.field("finger", e.finger, FingerNumber{fingers});
  const bool push = e.event == control::Event::kPush, turn = e.event == control::Event::kTurn;
  a.check(nullptr, [&]() -> std::string {
    for (const char* key : {"force", "point"})
      if (!push && a.has(key))
        return std::string("'") + key + "' belongs to a push event, not to '" + to_string(e.event) +
               "'";
    if (!push && !turn && a.has("duration"))
      return std::string("'duration' belongs to a push or turn event, not to '") +
             to_string(e.event) + "'";
    if (!turn && a.has("yaw_deg"))
      return std::string("'yaw_deg' belongs to a turn event, not to '") + to_string(e.event) + "'";
    if (push && !a.has("force")) return "missing required key 'force'";
    if (turn && !a.has("yaw_deg")) return "missing required key 'yaw_deg'";
    if (turn && !a.has("duration")) return "missing required key 'duration'";
    return "";
  });
  if (push || !A::kReading) {
    a.field("force", e.force_W,
            EventOnly<Vector3>{{.bound = kMaxForce, .unit = "N"}, push, "push events only"});
    a.field("point", e.point_O,
            EventOnly<Vector3>{{.bound = kMaxLength, .unit = "m"}, push, "push events only"});
  }
  if (push || turn || !A::kReading)
    a.field("duration", e.duration,
            EventOnly<Number>{
                {.lo = 0, .hi = duration, .lo_open = true, .unit = "s", .hi_name = "duration"},
                push || turn,
                "push and turn events only"});
  if (turn || !A::kReading)
    a.field("yaw_deg", e.yaw, EventOnly<Number>{kYaw, turn, "turn events only"});
  a.check("time", [&]() -> std::string {
    if (!turn) return "";
    for (auto it = before.rbegin(); it != before.rend(); ++it)
      if (it->event == control::Event::kTurn && it->time + it->duration > e.time + kTimeTolerance)
        return "a turn starts before the turn at t = " + format_number(it->time) + " s has ended";
    return "";
  });
}

template <typename A>
void camera_fields(A& a, render::Camera& cam, const std::vector<render::Camera>& before) {
  a.field("name", cam.name, PlainName{}, Presence::kRequired);
  a.check("name", [&]() -> std::string {
    for (const auto& other : before)
      if (other.name == cam.name) return "two cameras named '" + cam.name + "'";
    return "";
  });
  a.field("position", cam.position_W, kAnyVector);
  a.field("target", cam.target_W, kAnyVector);
  a.field("fov_deg", cam.fov_deg,
          Number{.lo = 0, .hi = 180, .lo_open = true, .hi_open = true, .unit = "deg"});
  a.field("width", cam.width, Integer{.lo = 1, .hi = render::kMaxImageSide});
  a.field("height", cam.height, Integer{.lo = 1, .hi = render::kMaxImageSide});
  a.check(nullptr, [&] { return render::camera_problem(cam); });
}

template <typename A>
void render_fields(A& a, RenderConfig& r, double duration) {
  a.field("enabled", r.enabled, Boolean{});
  a.field("fps", r.fps, Number{.lo = 0, .hi = kMaxFps, .lo_open = true});
  a.check("fps", [&]() -> std::string {
    if (!r.enabled || duration * r.fps <= kMaxFrames) return "";
    return "at most " + format_number(kMaxFrames) + " frames per camera (duration x fps)";
  });
  // 0: the scale that draws the run's largest force kAutoArrowLength long.
  a.field("arrow_scale", r.arrow_scale, Number{.lo = 0, .hi = kMaxLength, .unit = "m/N"});
  a.field("cones", r.cones, Boolean{});
  a.list("cameras", r.cameras, Count{1, kMaxCameras, "cameras"},
         [&](auto& c, render::Camera& cam) { camera_fields(c, cam, r.cameras); });
  a.list("snapshots", r.snapshots, Count{0, 4, "snapshots", "one per panel"},
         [&](auto& item, double& t) {
           item.value(t, Number{.lo = 0, .hi = duration, .unit = "s", .hi_name = "duration"});
           item.check(nullptr, [&]() -> std::string {
             return !r.snapshots.empty() && t < r.snapshots.back()
                        ? "snapshot times must be in order"
                        : "";
           });
         });
}

// control.grasp.gait.plan: the gait planner's turn and regrasp events join the timeline
// (the resolved file holds them, and plan: false); then the sum of the turns, which the
// lift's own turn leaves out.
void add_gait_events(const YamlNode& root, Scenario& s) {
  control::GraspConfig& g = s.control.grasp;
  if (g.gait.plan) {
    control::GaitPlan plan;
    const std::string why = control::plan_gait(s.control, s.world, s.timeline, s.duration, plan);
    if (!why.empty()) {
      const auto node = root.find("control")->find("grasp")->find("gait")->find("plan");
      node->error(why);
    }
    s.timeline.insert(s.timeline.end(), plan.events.begin(), plan.events.end());
    std::stable_sort(s.timeline.begin(), s.timeline.end(),
                     [](const auto& a, const auto& b) { return a.time < b.time; });
    g.gait.plan = false;
  }
  g.turns_total = 0;
  for (const control::TimelineEvent& e : s.timeline)
    if (e.event == control::Event::kTurn) g.turns_total += e.yaw;
}

template <typename A>
void fields(A& a, CriteriaLimits& c) {
  const Number mm{.lo = 0, .hi = 1e4, .lo_open = true, .unit = "mm"};
  const Number rad{.lo = 0, .hi = 4, .lo_open = true, .unit = "rad"};
  const Number window{.lo = 0, .hi = 10, .unit = "s"};
  a.field("max_position_error_mm", c.max_position_error_mm, mm);
  a.field("max_orientation_error_rad", c.max_orientation_error_rad, rad);
  a.field("end_position_error_mm", c.end_position_error_mm, mm);
  a.field("end_orientation_error_rad", c.end_orientation_error_rad, rad);
  a.field("min_hold_s", c.min_hold_s, Number{.lo = 0, .hi = 1e6, .unit = "s"});
  a.field("max_slip_mm", c.max_slip_mm, mm);
  a.field("max_fall_mm", c.max_fall_mm, mm);
  a.field("slip_window_s", c.slip_window_s, window);
  a.field("force_window_s", c.force_window_s, window);
  a.field("force_rms_fraction", c.force_rms_fraction, Number{.lo = 0, .hi = 10, .lo_open = true});
  a.field("settle_iterations", c.settle_iterations, Integer{.lo = 1, .hi = 100000});
  a.field("settle_s", c.settle_s, window);
  a.field("max_residual_force", c.max_residual_force,
          Number{.lo = 0, .hi = kMaxForce, .lo_open = true, .unit = "N"});
  a.field("max_residual_moment", c.max_residual_moment,
          Number{.lo = 0, .hi = kMaxForce, .lo_open = true, .unit = "N m"});
  a.field("max_cone_excess", c.max_cone_excess,
          Number{.lo = 0, .hi = kMaxForce, .lo_open = true, .unit = "N"});
}

template <typename A>
void scenario_fields(A& a, Scenario& s, const std::vector<std::string>& overrides) {
  a.field("name", s.name, PlainName{}, Presence::kRequired);
  a.field("duration", s.duration, kSeconds, Presence::kRequired);
  model::WorldModel& w = s.world;
  a.section("physics", [&](auto& p) { fields(p, w.physics); });
  a.section("support", [&](auto& p) { fields(p, w.support); });
  a.section(
      "object", [&](auto& o) { fields(o, w.object); }, Presence::kRequired);
  a.section(
      "hand", [&](auto& h) { hand_fields(h, w.fingers, w.palm); }, Presence::kRequired);
  a.section("collisions", [&](auto& c) {
    c.list("exclude", w.collisions.exclude, Count{.noun = "pairs"},
           [&](auto& item, std::array<std::string, 2>& pair) {
             item.value(pair, BodyPair{w.fingers});
           });
    c.field("finger_friction", w.collisions.finger_friction, kFriction);
  });
  // The controller's object model is the truth unless the file says otherwise.
  if constexpr (A::kReading) s.control.model = control::true_object_model(w.object);
  a.section("control", [&](auto& c) { fields(c, s.control); });
  if constexpr (A::kReading) {
    const YamlNode& root = a.node();
    const auto physics = root.find("physics");
    const auto control = root.find("control");
    check_timing(s, root.at("duration"), physics ? physics->find("time_step") : std::nullopt,
                 control ? control->find("period") : std::nullopt,
                 physics ? physics->find("quickstep_iterations") : std::nullopt);
    // Defaults that depend on the values read so far.
    for (double f : {0.1, 0.4, 0.7, 0.97}) s.render.snapshots.push_back(f * s.duration);
    // Each set of overrides has its own default directory, so variants never share one.
    s.output_dir = "runs/" + s.name + (overrides.empty() ? "" : "-set-" + overrides_tag(overrides));
  }
  a.section("sensors", [&](auto& n) {
    n.field("force_noise", s.sensors.force, Number{.lo = 0, .hi = kMaxForce, .unit = "N"});
    n.field("position_noise", s.sensors.position, Number{.lo = 0, .hi = kMaxLength, .unit = "m"});
    n.field("orientation_noise", s.sensors.orientation, Number{.lo = 0, .hi = 1, .unit = "rad"});
    n.field("seed", s.sensors.seed, Seed{});
  });
  const int fingers = static_cast<int>(w.fingers.size());
  const double last_start = (s.control_periods() - 1) * s.control.period;
  a.list("timeline", s.timeline, Count{.noun = "events"},
         [&](auto& e, control::TimelineEvent& event) {
           event_fields(e, event, s.timeline, s.duration, last_start, fingers);
         });
  if constexpr (A::kReading) add_gait_events(a.node(), s);
  a.section("output", [&](auto& o) { o.field("dir", s.output_dir, Text{}); });
  a.section("render", [&](auto& r) { render_fields(r, s.render, s.duration); });
  a.section("criteria", [&](auto& c) { fields(c, s.criteria); });
}

Scenario read_scenario(YamlNode root, const std::string& path,
                       const std::vector<std::string>& overrides) {
  root.require_map();
  // The hand may come from a file (hand.file, which --set may change first); its keys,
  // and the file's own below them, are then overridden by --set like any other.
  std::vector<std::string> file_sets, other_sets;
  for (const std::string& o : overrides)
    (o.rfind("hand.file=", 0) == 0 ? file_sets : other_sets).push_back(o);
  root.apply_overrides(file_sets);
  root.include_file("hand");
  root.apply_overrides(other_sets);
  Scenario s;
  s.file = path;
  Reader::map(root, [&](auto& a) { scenario_fields(a, s, overrides); });
  return s;
}

}  // namespace

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  return read_scenario(YamlNode::load_file(path), path, overrides);
}

Scenario parse_scenario(const std::string& text, const std::string& name,
                        const std::vector<std::string>& overrides) {
  return read_scenario(YamlNode::parse(text, name), name, overrides);
}

std::string resolved_yaml(const Scenario& scenario) {
  Scenario s = scenario;
  YAML::Emitter out;
  {
    Writer w(out);
    scenario_fields(w, s, {});
  }
  return std::string(out.c_str()) + "\n";
}

std::string scenario_key_table() {
  Scenario s;
  std::vector<KeyDoc> rows;
  DocWriter doc(rows, "");
  scenario_fields(doc, s, {});
  return key_table(rows);
}

}  // namespace handsim::scenario
