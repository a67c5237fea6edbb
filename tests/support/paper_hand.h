// The paper's finger built in code, for tests that need kinematics without a scene file:
// config/hands/paper_hand.yaml's finger f1 (base at (0.09, 0, 0.1), turned to face -x),
// and its redundant twin of config/hands/redundant_hand.yaml (a fourth joint at 7 cm).
#pragma once

#include <cmath>

#include "handsim/model/hand_model.h"

namespace handsim::testing {

inline model::FingerModel paper_finger(bool redundant = false) {
  constexpr double kDeg = 3.14159265358979323846 / 180;
  model::FingerModel f;
  f.name = "f1";
  f.base_W = Eigen::Vector3d(0.09, 0, 0.1);
  f.yaw = 180 * kDeg;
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
  f.initial_joints = model::JointVector::Zero(3);
  f.initial_joints << 0, -0.3, 1.8;
  if (redundant) {
    f.joints.push_back(joint({0.07, 0, 0}, {0, 1, 0}, -30, 90));
    f.links[2].to = Eigen::Vector3d(0.07, 0, 0);
    f.links[2].mass = 0.008;
    f.links.push_back(link({0.07, 0, 0}, {0.092, 0, 0}, 0.006, 0.008));
    f.initial_joints = model::JointVector::Zero(4);
    f.initial_joints << 0, -0.3, 1.4, 0.35;
  }
  f.ik_start = f.initial_joints;
  f.tip_F = Eigen::Vector3d(0.1, 0, 0);
  f.tip_radius = 0.008;
  f.tip_mass = 0.005;
  return f;
}

}  // namespace handsim::testing
