// The message of the LoadError that a callable throws, for tests of loading.
#pragma once

#include <string>

#include "handsim/scenario/load_error.h"

namespace handsim::scenario::testing {

// "" if `f` throws no LoadError.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const LoadError& e) {
    return e.what();
  }
  return "";
}

}  // namespace handsim::scenario::testing
