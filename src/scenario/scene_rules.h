// The scenario files' physical ranges and the value rules the field lists share.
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
#include "handsim/scenario/scene_file.h"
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
constexpr double kMaxRampTime = 10;  // s: the longest approach or break ramp

constexpr long kMaxPhysicsSteps = 10'000'000;  // minutes of wall time headless
// Steps x QuickStep iterations, what a step's cost grows with: 10^7 steps at 20.
constexpr double kMaxSolverSweeps = 2e8;
constexpr std::size_t kMaxCameras = 8;
constexpr double kMaxFps = 1000;
constexpr double kMaxFrames = 100'000;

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

}  // namespace
}  // namespace handsim::scenario
