// libFuzzer target: any bytes as a scenario file. Must end in a Scenario or a LoadError:
// never a crash, a hang or another exception. A scenario that loads must write a resolved
// form that loads back.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "handsim/scenario/load_error.h"
#include "handsim/scenario/scene_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsim::scenario;
  Scenario s;
  try {
    s = parse_scenario(std::string(reinterpret_cast<const char*>(data), size),
                       HANDSIM_SOURCE_DIR "/scenes/fuzz.yaml");
  } catch (const LoadError&) {
    return 0;
  }
  try {
    parse_scenario(resolved_yaml(s), "resolved.yaml");
  } catch (const LoadError&) {
    std::abort();  // what the runner writes next to a log must load back
  }
  return 0;
}
