// A run's period loop, the one the runner runs and the allocation test steps: each control
// period, the timeline's events due (to the controller; pushes to the world), the
// controller's update on what it senses (the world's readings with the scenario's sensor
// noise), the finger servos set, and the period's physics steps with the pushes acting.
#pragma once

#include <cstddef>
#include <random>
#include <vector>

#include "handsim/control/controller.h"
#include "handsim/model/sensors.h"
#include "handsim/scenario/scene_file.h"
#include "handsim/sim/world.h"

namespace handsim::scenario {

// The world's readings with SensorNoise added, from one generator seeded per run: the
// same seed, the same noise. The copy is sized once, so that a period never allocates.
class NoisySensors {
 public:
  NoisySensors(const model::SensorNoise& noise, int num_fingers);
  const model::Sensors& read(const model::Sensors& truth);

 private:
  Eigen::Vector3d gaussian(double sigma);
  model::SensorNoise noise_;
  std::mt19937_64 rng_;
  model::Sensors noisy_;
};

class SimulationLoop {
 public:
  // `sc`, `world` and `controller` outlive the loop; `out` has a command per finger.
  SimulationLoop(const Scenario& sc, sim::World& world, control::Controller& controller);
  // The control period that starts at t. False if the world diverged.
  bool period(double t, control::ControlOutput& out);
  // s: the wall time the controller's updates took so far (timing, not deterministic).
  double controller_s() const { return controller_s_; }

 private:
  const Scenario& sc_;
  sim::World& world_;
  control::Controller& controller_;
  NoisySensors sensors_;
  std::vector<control::TimelineEvent> pushes_;  // the world's: each at every step of its span
  std::size_t next_event_ = 0;
  double controller_s_ = 0;
};

}  // namespace handsim::scenario
