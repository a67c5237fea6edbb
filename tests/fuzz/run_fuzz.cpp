// libFuzzer target: any bytes as a scenario, and what loads is run, headless, for at most
// kMaxSteps physics steps into a temporary directory. Must end completed or diverged with
// a log that parses (one row per period) and a summary.json that parses, or with one of
// the documented errors (an output error, a controller that cannot work in the scene):
// never a crash, an ODE assertion, a hang or another exception.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "handsim/scenario/csv.h"
#include "handsim/scenario/load_error.h"
#include "handsim/scenario/run_dir.h"
#include "handsim/scenario/runner.h"
#include "handsim/scenario/scene_file.h"

namespace {

constexpr long kMaxSteps = 300;

const std::filesystem::path& out_dir() {
  static const std::filesystem::path dir = [] {
    char tmpl[] = "/tmp/handsim_run_fuzz_XXXXXX";
    if (mkdtemp(tmpl) == nullptr) std::abort();
    return std::filesystem::path(tmpl) / "run";
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsim::scenario;
  Scenario s;
  try {
    s = parse_scenario(std::string(reinterpret_cast<const char*>(data), size),
                       HANDSIM_SOURCE_DIR "/scenes/fuzz.yaml");
  } catch (const LoadError&) {
    return 0;
  }
  // A few hundred steps: whole periods, at least one.
  const long periods =
      std::max(1L, std::min(s.control_periods(), kMaxSteps / s.steps_per_period()));
  s.duration = periods * s.control.period;
  RunOptions options;
  options.out_dir = out_dir().string();
  options.force = true;
  options.render = false;
  RunSummary r;
  try {
    r = run_scenario(s, options);
  } catch (const OutputError&) {
    std::abort();  // the directory is the fuzzer's own: writing there must work
  } catch (const std::invalid_argument&) {
    return 0;  // e.g. a grasp whose pre-grasp points no finger reaches
  }
  const CsvTable log = read_csv((out_dir() / "log.csv").string());
  // Only a divergence ends a run early.
  if (r.status != handsim::scenario::RunStatus::kDiverged &&
      static_cast<long>(log.rows.size()) != periods)
    std::abort();
  std::ifstream in(out_dir() / "summary.json");
  std::stringstream text;
  text << in.rdbuf();
  const auto summary = nlohmann::json::parse(text.str());  // throws, and so fails, if invalid
  if (summary.at("status") != to_string(r.status)) std::abort();
  return 0;
}
