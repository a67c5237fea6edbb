// Per-frame cost of rendering a run at 640 x 480, split as the runner spends it: scene
// update (from the world), draw with read-back, PNG encoding. Ratios within one run.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "handsim/render/renderer.h"
#include "handsim/scenario/scene_file.h"
#include "handsim/scenario/scene_view.h"
#include "handsim/sim/world.h"

namespace handsim {
namespace {

// The screwing scene at its start, described once, with a renderer for its main camera.
struct Fixture {
  scenario::Scenario sc =
      scenario::load_scenario(std::string(HANDSIM_SOURCE_DIR) + "/scenes/screwing.yaml");
  sim::World world{sc.world};
  control::ControlOutput out;
  render::Scene scene;
  const render::Camera& camera = sc.render.cameras[0];
  render::Renderer renderer{camera.width, camera.height};
  render::Image img;
  Fixture() {
    out.fingers.resize(sc.world.fingers.size());
    out.phase = control::Phase::kLift;
    scenario::describe(world, world.sensors(), out, 0.5, 0.05, scene);
  }
};

void BM_SceneUpdate(benchmark::State& state) {
  Fixture fx;
  render::Scene scene;
  const model::Sensors& s = fx.world.sensors();
  for (auto _ : state) {
    scenario::describe(fx.world, s, fx.out, 0.5, 0.05, scene);
    benchmark::DoNotOptimize(scene.shapes.data());
  }
}
BENCHMARK(BM_SceneUpdate);

void BM_DrawAndReadBack(benchmark::State& state) {
  Fixture fx;
  for (auto _ : state) {
    fx.renderer.render(fx.scene, fx.camera, fx.img);
    benchmark::DoNotOptimize(fx.img.rgb.data());
  }
}
BENCHMARK(BM_DrawAndReadBack)->Unit(benchmark::kMillisecond);

void BM_PngEncode(benchmark::State& state) {
  Fixture fx;
  fx.renderer.render(fx.scene, fx.camera, fx.img);
  const std::string path =
      (std::filesystem::temp_directory_path() / "handsim_bench_frame.png").string();
  for (auto _ : state) render::write_png(path, fx.img);
}
BENCHMARK(BM_PngEncode)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace handsim
