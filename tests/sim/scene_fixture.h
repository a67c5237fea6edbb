// The shipped scenes as test fixtures: tests exercise the hand that the scenes describe.
#pragma once

#include <fstream>
#include <sstream>
#include <string>

#include "handsim/control/controller.h"
#include "handsim/scenario/scene_file.h"
#include "handsim/sim/world.h"

namespace handsim::testing {

inline std::string scene_path(const std::string& name) {
  return std::string(HANDSIM_SOURCE_DIR) + "/scenes/" + name;
}

inline scenario::Scenario load_scene(const std::string& name,
                                     const std::vector<std::string>& overrides = {}) {
  return scenario::load_scenario(scene_path(name), overrides);
}

// The text of shipped scene `name` with its `hand: {file: ...}` line replaced by the hand
// file's lines indented under `hand:`: a scene that can be written anywhere, whose hand
// errors have places in it.
inline std::string scene_with_hand_inlined(const std::string& name) {
  auto slurp = [](const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  std::string s = slurp(scene_path(name));
  std::string inlined = "hand:\n";
  std::istringstream lines(slurp(scene_path("../config/hands/paper_hand.yaml")));
  for (std::string line; std::getline(lines, line);)
    if (!line.empty() && line[0] != '#') inlined += "  " + line + "\n";
  const auto start = s.find("hand: {file:");
  if (start == std::string::npos) return s;
  s.replace(start, s.find('\n', start) - start + 1, inlined);
  return s;
}

// Runs `world` from its start to `until` under the scenario's controller and timeline,
// as the runner does (no pushes, no sensor noise); `out` holds the last commands.
inline void step_scene_to(const scenario::Scenario& sc, sim::World& world,
                          control::ControlOutput& out, double until) {
  auto controller = control::make_controller(sc.control, sc.world);
  out.fingers.resize(sc.world.fingers.size());
  std::size_t next = 0;
  for (long p = 0; p * sc.control.period < until - 1e-9; ++p) {
    const double t = p * sc.control.period;
    while (next < sc.timeline.size() && sc.timeline[next].time <= t + 1e-9)
      controller->on_event(sc.timeline[next++]);
    controller->update(t, world.sensors(), out);
    world.begin_period();
    for (std::size_t f = 0; f < out.fingers.size(); ++f) {
      const control::FingerCommand& c = out.fingers[f];
      world.set_servo(static_cast<int>(f), c.tau_ff, c.q_ref, c.qd_ref, c.kp, c.kd);
    }
    for (int k = 0; k < sc.steps_per_period(); ++k) world.step();
  }
}

}  // namespace handsim::testing
