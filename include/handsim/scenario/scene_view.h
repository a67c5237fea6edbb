// What a frame of a run shows: the render::Scene of the world now (support, box, every
// finger link and fingertip), the desired and measured contact forces as arrows, and the
// run's progress coloured by phase. Keeps ODE out of render/ and GL out of sim/.
#pragma once

#include <vector>

#include "handsim/control/controller.h"
#include "handsim/render/scene.h"
#include "handsim/sim/world.h"

namespace handsim::scenario {

struct RenderConfig {
  bool enabled = true;
  double fps = 30;            // frames per simulated second
  double arrow_scale = 0.05;  // m of arrow per N of force
  // One or more; the first one also gives snapshots.png and run.mp4.
  std::vector<render::Camera> cameras = {render::Camera{}};
  // Simulated times of the (up to four) panels of snapshots.png, e.g. the paper's Fig. 5:
  // before the grasp, lifted, turned, after the break. The loader's default is 10%, 40%,
  // 70% and 97% of the duration.
  std::vector<double> snapshots;
};

// Copies `frame` halved (2 x 2 averages) into quadrant `panel` (0..3, row-major) of
// `sheet`, which has the frame's size.
void put_panel(const render::Image& frame, int panel, render::Image& sheet);

// Fills `scene` (reused: no allocation once it has grown) from the world and the last
// period's sensors and controller output. Desired forces in blue, measured in red.
void describe(const sim::World& world, const model::Sensors& sensors,
              const control::ControlOutput& out, double progress, double arrow_scale,
              render::Scene& scene);

}  // namespace handsim::scenario
