// Physics cost per step and the real-time factor of the shipped scenes, headless.
// Compare ratios within one run: absolute times on a shared machine are not stable.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "handsim/scenario/runner.h"
#include "handsim/scenario/scene_file.h"
#include "handsim/sim/world.h"

namespace handsim {
namespace {

scenario::Scenario scene(const char* name) {
  return scenario::load_scenario(std::string(HANDSIM_SOURCE_DIR) + "/scenes/" + name);
}

// One physics step of the box_on_table world, fingers holding by gravity compensation.
// Argument 0: the friction cone (the default); 1: ODE's pyramid.
void BM_PhysicsStepBoxOnTable(benchmark::State& state) {
  auto sc = scene("box_on_table.yaml");
  sc.world.physics.friction =
      state.range(0) ? model::FrictionModel::kPyramid : model::FrictionModel::kCone;
  sim::World w(sc.world);
  for (auto _ : state) {
    for (int f = 0; f < 4; ++f) {
      handsim::model::JointVector q, qd;
      w.joint_state(f, q, qd);
      w.set_torques(f, w.kinematics(f).gravity_torques(q, 9.81));
    }
    benchmark::DoNotOptimize(w.step());
  }
}
BENCHMARK(BM_PhysicsStepBoxOnTable)->Arg(0)->Arg(1);

// A whole headless run (1.5 s simulated): real-time factor = 1.5 s / time per run.
void BM_FingerPressRun(benchmark::State& state) {
  const auto sc = scene("finger_press.yaml");
  const std::string dir = (std::filesystem::temp_directory_path() / "handsim_bench_press").string();
  for (auto _ : state) {
    const auto s = scenario::run_scenario(sc, {dir, true, false, false});
    benchmark::DoNotOptimize(s.physics_steps);
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(sc.duration * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FingerPressRun)->Unit(benchmark::kMillisecond);

// The screwing task headless (3 s simulated): its real-time factor. Argument 1:
// the shipped scene (universal knuckles); 0: joints 1 and 2 as two hinges, as a baseline.
void BM_ScrewingRun(benchmark::State& state) {
  const auto sc = scenario::load_scenario(
      std::string(HANDSIM_SOURCE_DIR) + "/scenes/screwing.yaml",
      {state.range(0) ? "hand.finger.knuckle=auto" : "hand.finger.knuckle=hinges"});
  const std::string dir =
      (std::filesystem::temp_directory_path() / "handsim_bench_screwing").string();
  for (auto _ : state) {
    const auto s = scenario::run_scenario(sc, {dir, true, false, false});
    benchmark::DoNotOptimize(s.physics_steps);
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(sc.duration * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScrewingRun)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace handsim
