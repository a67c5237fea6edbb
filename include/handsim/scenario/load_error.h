// The error every loader of a configuration file throws (grasp files, scenarios,
// `--set` overrides): one message, already formatted as `file:line:col: key 'path': what`.
#pragma once

#include <stdexcept>

namespace handsim::scenario {

class LoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace handsim::scenario
