// The world tests' hand: the paper's hand and box of scenes/box_on_table.yaml, and a step
// that holds every finger against gravity alone.
#pragma once

#include "handsim/sim/world.h"
#include "scene_fixture.h"

namespace handsim::sim {

inline model::WorldModel hand(model::Knuckle knuckle = model::Knuckle::kAuto) {
  model::WorldModel m = handsim::testing::load_scene("box_on_table.yaml").world;
  for (model::FingerModel& f : m.fingers) f.knuckle = knuckle;
  return m;
}

// One step with every finger's torques from gravity compensation alone (no feedback).
inline StepStatus step_compensated(World& w) {
  for (int f = 0; f < 4; ++f) {
    model::JointVector q, qd;
    w.joint_state(f, q, qd);
    w.set_torques(f, w.kinematics(f).gravity_torques(q, w.model().physics.gravity));
  }
  return w.step();
}

}  // namespace handsim::sim
