// Field lists of the hand: joints, links and their shapes, fingers, URDF hands.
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
#include "handsim/control/grasp_model.h"
#include "handsim/model/finger_kinematics.h"
#include "handsim/render/renderer.h"
#include "handsim/scenario/grasp_file.h"
#include "mesh_file.h"
#include "urdf_hand.h"
#include "yaml_reader.h"

#include <yaml-cpp/yaml.h>
#include "scene_fields_world.h"

namespace handsim::scenario {
namespace {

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
    if (!model::FingerKinematics(f).inverse(tip, f.ik_start, f.initial_joints,
                                            control::kIkTolerance))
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

}  // namespace
}  // namespace handsim::scenario
