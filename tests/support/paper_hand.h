// The paper's hand, its world and its tasks built in code, for control's tests, which need
// no scene file and no scenario layer:
//   paper_finger(), paper_hand()  config/hands/paper_hand.yaml (redundant: redundant_hand.yaml);
//   paper_world()                 the world of scenes/screwing.yaml, gaiting.yaml,
//   box_on_table.yaml; screwing_control(), ...       their control blocks and timelines.
// tests/scenario/paper_hand_test.cpp checks that each is what the files say, to the byte
// of the resolved scenario.
#pragma once

#include <array>
#include <stdexcept>
#include <vector>

#include "handsim/control/controller.h"
#include "handsim/control/grasp_model.h"
#include "handsim/model/finger_kinematics.h"
#include "handsim/model/hand_model.h"

namespace handsim::testing {

inline constexpr double kDeg = 3.14159265358979323846 / 180;

// The design of every finger of the hand: finger frame x toward the object, z up, origin
// at joint 1. The redundant twin has a fourth joint at 7 cm.
inline model::FingerModel paper_finger_design(bool redundant = false) {
  model::FingerModel f;
  const auto joint = [&](Eigen::Vector3d anchor, Eigen::Vector3d axis, double lo, double hi) {
    model::JointModel j;
    j.anchor = anchor;
    j.axis = axis;
    j.lower = lo * kDeg;
    j.upper = hi * kDeg;
    j.torque_limit = 0.5;
    return j;
  };
  const auto link = [](Eigen::Vector3d from, Eigen::Vector3d to, double radius, double mass) {
    model::LinkModel l;
    l.from = from;
    l.to = to;
    l.radius = radius;
    l.mass = mass;
    return l;
  };
  f.joints = {joint({0, 0, 0}, {0, 0, 1}, -60, 60), joint({0, 0, 0}, {0, 1, 0}, -90, 120),
              joint({0.05, 0, 0}, {0, 1, 0}, -10, 170)};
  f.links = {link({0, 0, 0}, {0, 0, 0}, 0.008, 0.01), link({0, 0, 0}, {0.05, 0, 0}, 0.006, 0.02),
             link({0.05, 0, 0}, {0.092, 0, 0}, 0.006, 0.015)};
  f.ik_start = model::JointVector::Zero(3);
  f.ik_start << 0, -17.188733853924695 * kDeg, 103.13240312354819 * kDeg;
  if (redundant) {
    f.joints.push_back(joint({0.07, 0, 0}, {0, 1, 0}, -30, 90));
    f.links[2] = link({0.05, 0, 0}, {0.07, 0, 0}, 0.006, 0.008);
    f.links.push_back(link({0.07, 0, 0}, {0.092, 0, 0}, 0.006, 0.008));
    f.ik_start = model::JointVector::Zero(4);
    f.ik_start << 0, -17 * kDeg, 80 * kDeg, 20 * kDeg;
  }
  f.tip_F = Eigen::Vector3d(0.1, 0, 0);
  f.tip_radius = 0.008;
  f.tip_mass = 0.005;
  f.initial_joints = f.ik_start;
  return f;
}

// Finger `k` (0-3) of the hand: one per vertical face of the box, bases 9 cm out and 10 cm
// up, the fingertip starting 5 cm out and 6 cm up, solved from ik_start as the loader does.
inline model::FingerModel paper_finger(int k = 0, bool redundant = false) {
  static constexpr std::array<const char*, 4> kNames = {"f1", "f2", "f3", "f4"};
  static constexpr std::array<double, 4> kYawDeg = {180, 270, 0, 90};
  const Eigen::Vector3d out[4] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  model::FingerModel f = paper_finger_design(redundant);
  f.name = kNames[k];
  f.base_W = 0.09 * out[k] + Eigen::Vector3d(0, 0, 0.1);
  f.yaw = kYawDeg[k] * kDeg;
  const Eigen::Vector3d tip = 0.05 * out[k] + Eigen::Vector3d(0, 0, 0.06);
  if (!model::FingerKinematics(f).inverse(tip, f.ik_start, f.initial_joints, control::kIkTolerance))
    throw std::logic_error("the paper's fingertip cannot reach its start");
  return f;
}

inline std::vector<model::FingerModel> paper_hand(bool redundant = false) {
  std::vector<model::FingerModel> hand;
  for (int k = 0; k < 4; ++k) hand.push_back(paper_finger(k, redundant));
  return hand;
}

// The paper's box (3 x 3 x 6 cm, 0.1 kg, centre at 4.7 cm) on its support, in the
// hand; physics at its defaults, which are the scenes' values.
inline model::WorldModel paper_world(bool redundant = false) {
  model::WorldModel w;
  w.object.size = Eigen::Vector3d(0.03, 0.03, 0.06);
  w.object.mass = 0.1;
  w.object.position_W = Eigen::Vector3d(0, 0, 0.047);
  w.object.friction = 1.0;
  w.fingers = paper_hand(redundant);
  return w;
}

// box_on_table.yaml's: every finger holds its initial pose.
inline control::ControlConfig hold_control(const model::WorldModel& world) {
  control::ControlConfig c;
  c.period = 0.01;
  c.controller = control::ControllerKind::kHold;
  c.joint_kp = 0.5;
  c.joint_kd = 0.005;
  c.model = control::true_object_model(world.object);
  return c;
}

// screwing.yaml's grasp controller: lift to 8 cm turning by 22.5 degrees.
inline control::ControlConfig screwing_control(const model::WorldModel& world) {
  control::ControlConfig c = hold_control(world);
  c.controller = control::ControllerKind::kGrasp;
  control::GraspConfig& g = c.grasp;
  g.target_position_W = Eigen::Vector3d(0, 0, 0.08);
  g.target_yaw = 22.5 * kDeg;
  g.lift_duration = 1.5;
  g.kp = 900;
  g.kv = 60;
  g.ki = 8000;
  g.kr = 900;
  g.kw = 60;
  g.friction_margin = 0.8;
  g.alpha = 0.95;
  g.dead_band = 0.7;
  g.warm_start = true;
  g.solver = control::SolverPolicy::kSigmaExact;
  return c;
}

// Grasp at 0.5 s, lift at 0.8 s, finger 1 breaks at 1.5 s.
inline std::vector<control::TimelineEvent> screwing_timeline() {
  return {{0.5, control::Event::kGrasp, -1},
          {0.8, control::Event::kLift, -1},
          {1.5, control::Event::kBreak, 0}};
}

// gaiting.yaml's, before its plan: the lift turns nothing, the gait turns by 90 degrees.
inline control::ControlConfig gaiting_control(const model::WorldModel& world) {
  control::ControlConfig c = screwing_control(world);
  c.grasp.target_yaw = 90 * kDeg;
  c.grasp.sigma_min_normal_force = 0.1;
  c.grasp.gait.plan = true;
  c.grasp.gait.max_step = 22.5 * kDeg;
  c.grasp.gait.turn_duration = 1.0;
  c.grasp.gait.move_duration = 0.45;
  c.grasp.gait.settle = 0.15;
  return c;
}
inline constexpr double kGaitingDuration = 13.0;  // s

inline std::vector<control::TimelineEvent> gaiting_timeline() {
  return {{0.5, control::Event::kGrasp, -1}, {0.8, control::Event::kLift, -1}};
}

}  // namespace handsim::testing
