// The 3D replay's script: src/scenario/replay/viewer.js bundled with three.js by the
// build, ready to inline into report.html. Empty in a build with HANDSIM_REPLAY off.
#pragma once

#include <string_view>

namespace handsim::scenario {

extern const std::string_view kReplayScript;

}  // namespace handsim::scenario
