// What a frame of a run shows: the render::Scene of the world now (support, box, every
// finger link and fingertip), the desired and measured contact forces as arrows, and the
// run's progress coloured by phase. Keeps ODE out of render/ and GL out of sim/.
#pragma once

#include "handsim/control/controller.h"
#include "handsim/render/scene.h"
#include "handsim/sim/world.h"

namespace handsim::scenario {

struct RenderConfig {
  bool enabled = true;
  double fps = 30;             // frames per simulated second
  double arrow_scale = 0.05;   // m of arrow per N of force
  render::Camera camera;
};

// Fills `scene` (reused: no allocation once it has grown) from the world and the last
// period's sensors and controller output. Desired forces in blue, measured in red.
void describe(const sim::World& world, const sim::Sensors& sensors,
              const control::ControlOutput& out, double progress, double arrow_scale,
              render::Scene& scene);

}  // namespace handsim::scenario
