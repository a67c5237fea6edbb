// libFuzzer target: `--set` overrides (one KEY=VALUE per line of the input) applied to the
// shipped screwing scenario. Must end in a Scenario or a LoadError: never a crash, a hang
// or another exception. A scenario that loads writes a resolved form that loads back to
// the same resolved form.
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "handsim/scenario/load_error.h"
#include "handsim/scenario/scene_file.h"

namespace {

const std::string& base_scene() {
  static const std::string text = [] {
    std::ifstream in(HANDSIM_SOURCE_DIR "/scenes/screwing.yaml");
    std::stringstream s;
    s << in.rdbuf();
    if (s.str().empty()) std::abort();
    return s.str();
  }();
  return text;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsim::scenario;
  std::vector<std::string> overrides;
  std::stringstream lines(std::string(reinterpret_cast<const char*>(data), size));
  for (std::string line; std::getline(lines, line);) overrides.push_back(line);
  Scenario s;
  try {
    s = parse_scenario(base_scene(), HANDSIM_SOURCE_DIR "/scenes/screwing.yaml", overrides);
  } catch (const LoadError&) {
    return 0;
  }
  const std::string resolved = resolved_yaml(s);
  try {
    if (resolved_yaml(parse_scenario(resolved, "resolved.yaml")) != resolved) std::abort();
  } catch (const LoadError&) {
    std::abort();
  }
  return 0;
}
