// The shipped scenes as test fixtures: tests exercise the hand that the scenes describe.
#pragma once

#include <string>

#include "handsim/scenario/scene_file.h"

namespace handsim::testing {

inline std::string scene_path(const std::string& name) {
  return std::string(HANDSIM_SOURCE_DIR) + "/scenes/" + name;
}

inline scenario::Scenario load_scene(const std::string& name,
                                     const std::vector<std::string>& overrides = {}) {
  return scenario::load_scenario(scene_path(name), overrides);
}

}  // namespace handsim::testing
