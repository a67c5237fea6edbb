// Scenario files: a scene (support, object, hand, physics), its controller settings, a
// timeline of scripted events and output options, in YAML (see scenes/*.yaml). Loading is
// strict and validates everything, so that a bad file fails before the run starts.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "handsim/sim/hand_model.h"

namespace handsim::scenario {

// A scripted event: at `time`, `name` happens to `finger` (0-based; -1 if none).
struct TimelineEvent {
  double time = 0;
  std::string name;  // press | release
  int finger = -1;
};

struct ControlConfig {
  double period = 0.01;       // s, a whole number of physics steps
  std::string controller = "hold";  // hold: every finger holds its pose; press: see below
  double joint_kp = 0.5;      // N m/rad, joint position servo
  double joint_kd = 0.005;    // N m s/rad
  // press: a finger pushes the object with this force (world frame, N) through
  // tau = J^T F + gravity compensation, ramped over `force_ramp` s from its event.
  Eigen::Vector3d press_force_W = Eigen::Vector3d::Zero();
  double force_ramp = 0.1;
};

struct Scenario {
  std::string name;
  std::string file;
  double duration = 1.0;  // s
  sim::WorldModel world;
  ControlConfig control;
  std::vector<TimelineEvent> timeline;  // sorted by time
  std::string output_dir;               // default runs/<name>
  std::string resolved_yaml;            // the file with the overrides applied
};

// Loads, applies `--set` overrides and validates. Throws LoadError.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace handsim::scenario
