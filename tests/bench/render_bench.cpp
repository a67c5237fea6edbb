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

struct Fixture {
  scenario::Scenario sc = scenario::load_scenario(std::string(HANDSIM_SOURCE_DIR) + "/scenes/screwing.yaml");
  sim::World world{sc.world};
  control::ControlOutput out;
  Fixture() {
    out.fingers.resize(sc.world.fingers.size());
    out.phase = "lift";
  }
};

void BM_SceneUpdate(benchmark::State& state) {
  Fixture fx;
  render::Scene scene;
  const sim::Sensors& s = fx.world.sensors();
  for (auto _ : state) {
    scenario::describe(fx.world, s, fx.out, 0.5, 0.05, scene);
    benchmark::DoNotOptimize(scene.shapes.data());
  }
}
BENCHMARK(BM_SceneUpdate);

void BM_DrawAndReadBack(benchmark::State& state) {
  Fixture fx;
  render::Scene scene;
  scenario::describe(fx.world, fx.world.sensors(), fx.out, 0.5, 0.05, scene);
  render::Renderer r(fx.sc.render.cameras[0].width, fx.sc.render.cameras[0].height);
  render::Image img;
  for (auto _ : state) {
    r.render(scene, fx.sc.render.cameras[0], img);
    benchmark::DoNotOptimize(img.rgb.data());
  }
}
BENCHMARK(BM_DrawAndReadBack)->Unit(benchmark::kMillisecond);

void BM_PngEncode(benchmark::State& state) {
  Fixture fx;
  render::Scene scene;
  scenario::describe(fx.world, fx.world.sensors(), fx.out, 0.5, 0.05, scene);
  render::Renderer r(fx.sc.render.cameras[0].width, fx.sc.render.cameras[0].height);
  render::Image img;
  r.render(scene, fx.sc.render.cameras[0], img);
  const std::string path = (std::filesystem::temp_directory_path() / "handsim_bench_frame.png").string();
  for (auto _ : state) render::write_png(path, img);
}
BENCHMARK(BM_PngEncode)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace handsim
