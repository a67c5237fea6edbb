// The physical description of a scene: support, object (object_model.h), the hand's fingers and the
// physics settings. Plain structs with SI defaults, filled from a scenario file (see
// scenario/scene_file.h); the world (world.h) and the kinematics (finger_kinematics.h)
// are built from them and never change them.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "handsim/model/object_model.h"

namespace handsim::model {

// A finger has 1 to kMaxJointsPerFinger revolute joints. Joint-space vectors and
// Jacobians have that many entries at most, on the stack: nothing in a control period or
// a physics step allocates for them.
inline constexpr int kMaxJointsPerFinger = 6;
using JointVector =
    Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxJointsPerFinger, 1>;
// d (a point) / d q: 3 rows, a column per joint.
using PointJacobian =
    Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxJointsPerFinger>;

// A revolute joint of a finger, in the finger's own frame at zero joint angles
// (x toward the object, z up).
struct JointModel {
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // unit
  double lower = -3.0;                               // rad, joint limit
  double upper = 3.0;                                // rad
  double torque_limit = 0.5;                         // N m, the actuator saturates here
};

// Rz(yaw) Ry(pitch) Rx(roll) of rpy = (roll, pitch, yaw), rad: URDF's convention.
Eigen::Matrix3d rotation_rpy(const Eigen::Vector3d& rpy);

// A solid part of a link: a box, cylinder, sphere, capsule or convex mesh (ShapeKind,
// object_model.h), placed in the finger's frame at zero joint angles. Cylinders and
// capsules lie along the shape's z.
struct LinkShape {
  ShapeKind kind = ShapeKind::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box: edges; (radius, length); (radius)
  Eigen::Vector3d position_F = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  // rad: roll, pitch, yaw, as URDF's
  ConvexMesh mesh;                                // kMesh: in the shape's frame
  // Its axes in the finger's frame: Rz(yaw) Ry(pitch) Rx(roll).
  Eigen::Matrix3d rotation_F() const;
};

// The body moved by joint k, in the finger's frame at zero joint angles. By default a
// uniform capsule from `from` to `to` (a sphere of `radius` at `from` if they coincide)
// of `mass`; with `shapes`, those parts collide and are drawn instead, and `com` and
// `inertia` (about the centre of mass, finger axes) give its mass properties.
struct LinkModel {
  Eigen::Vector3d from = Eigen::Vector3d::Zero();
  Eigen::Vector3d to = Eigen::Vector3d::Zero();
  double radius = 0.006;  // m
  double mass = 0.02;     // kg
  std::vector<LinkShape> shapes;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // with shapes
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Identity();  // kg m^2, with shapes
  bool capsule() const { return shapes.empty(); }
  // Where its centre of mass is: the capsule's middle, or `com`.
  Eigen::Vector3d centre_of_mass() const {
    return capsule() ? Eigen::Vector3d(0.5 * (from + to)) : com;
  }
};

// How ODE builds joints 1 and 2. Two hinges need a body between them (link 1); when the
// two axes cross at a right angle and link 1 is a sphere on that point, one universal
// joint is the same mechanism with 4 constraint rows instead of 10 and one body less:
// link 1's mass then rides on link 2 (its centre is on both axes, so only link 1's own
// sphere inertia, 2/5 m r^2, also turns about joint 2's axis).
enum class Knuckle {
  kAuto,       // universal where universal_knuckle_fits(), else hinges
  kUniversal,  // a scene asks for it: an error where it does not fit
  kHinges,
};
// The scenario files' words for Knuckle, indexed by its value.
inline constexpr std::array<const char*, 3> kKnuckleNames = {"auto", "universal", "hinges"};

// One finger, a serial chain: joint k moves link k and every link after it; the fingertip
// sphere is fixed to the last link.
struct FingerModel {
  std::string name;
  Eigen::Vector3d base_W = Eigen::Vector3d::Zero();             // finger frame origin, world (m)
  double yaw = 0;                                               // rad: finger frame = Rz(yaw)
  std::vector<JointModel> joints = std::vector<JointModel>(3);  // 1 to kMaxJointsPerFinger
  std::vector<LinkModel> links = std::vector<LinkModel>(3);     // one per joint
  Eigen::Vector3d tip_F = Eigen::Vector3d::Zero();              // fingertip centre, finger frame
  double tip_radius = 0.008;                                    // m
  double tip_mass = 0.005;                                      // kg (part of the last link)
  JointVector initial_joints = JointVector::Zero(3);            // rad
  // rad: where inverse kinematics starts when a scene gives an initial fingertip position
  // (it picks the elbow's branch).
  JointVector ik_start = JointVector::Zero(3);
  Knuckle knuckle = Knuckle::kAuto;
  int dof() const { return static_cast<int>(joints.size()); }
};

// Whether two fingers have the same design: joints, links, tip, ik_start and knuckle (not
// their names, places or initial angles).
bool same_design(const FingerModel& a, const FingerModel& b);

// The finger has at least two joints, joints 1 and 2 share their anchor with perpendicular
// axes, and link 1 has no length and sits on that anchor (to 1e-9 m, 1e-9 rad).
bool universal_knuckle_fits(const FingerModel& f);
// What the world builds for this finger.
inline bool uses_universal_knuckle(const FingerModel& f) {
  return f.knuckle != Knuckle::kHinges && universal_knuckle_fits(f);
}

// Whether `shape`, on the finger's last link, lies wholly inside the fingertip's sphere
// (to kLengthTolerance): a URDF tip link's own collision sphere, for one. The world
// builds no geom for it: the fingertip stands for it, so that a touch of the tip is
// never a link's too.
bool within_tip(const FingerModel& f, const LinkShape& shape);

// A static block whose top face supports the object.
struct SupportModel {
  Eigen::Vector3d size = Eigen::Vector3d(0.2, 0.2, 0.017);
  Eigen::Vector3d position_W = Eigen::Vector3d(0, 0, 0.0085);  // centre
  double friction = 1.0;                                       // with the object
};

// ODE's dWorldStep (Dantzig LCP) or dWorldQuickStep (iterative); "step", "quickstep".
enum class Stepper { kStep, kQuickStep };
inline constexpr std::array<const char*, 2> kStepperNames = {"step", "quickstep"};

// The contacts' friction bound: ODE's pyramid, mu x normal force along each of two fixed
// axes, sqrt(2) mu N along a diagonal ("pyramid"), or Coulomb's cone, |tangential force|
// <= mu x normal force in every direction, its axes turned each step and its bounds
// consistent with the normal forces ("cone"; world_contacts.cpp's friction_axis() and
// friction_consistent() say how; docs/simulated-hand.md what each gives).
enum class FrictionModel { kCone, kPyramid };
inline constexpr std::array<const char*, 2> kFrictionModelNames = {"cone", "pyramid"};

struct PhysicsModel {
  double time_step = 0.001;           // s
  double gravity = 9.81;              // m/s^2, along -z
  double contact_stiffness = 2000.0;  // N/m: contact spring kp (ERP/CFM from kp, kd, h)
  double contact_damping = 20.0;      // N s/m: kd
  double surface_layer = 0.0002;      // m, dWorldSetContactSurfaceLayer
  // m/s: ODE's cap on a contact's correcting velocity. It also caps the spring's force at
  // v (h kp + kd) per contact (22 N with these defaults): beyond, a contact sinks steadily
  // and counts in Sensors::capped_contacts.
  double max_correcting_velocity = 1.0;
  Stepper stepper = Stepper::kStep;
  int quickstep_iterations = 50;
  int max_contacts_per_pair = 4;
  FrictionModel friction = FrictionModel::kCone;
  // Divergence: any body faster than this (m/s or rad/s) stops the run.
  double max_speed = 50.0;
};

// What collides besides the object with the support and the fingers: every finger with
// the support and with the other fingers, and a finger's links with each other unless
// adjacent. `exclude` names pairs that pass through each other: finger names, "support"
// or "object".
struct CollisionModel {
  std::vector<std::array<std::string, 2>> exclude;
  double finger_friction = 0.5;  // Coulomb coefficient between two fingers
};

struct WorldModel {
  PhysicsModel physics;
  SupportModel support;
  ObjectModel object;
  std::vector<FingerModel> fingers;
  // The hand's fixed part (a URDF's palm): shapes that collide with the object and the
  // fingers and are drawn, at rest, their position_F and rpy in world axes.
  std::vector<LinkShape> palm;
  CollisionModel collisions;
};

}  // namespace handsim::model
