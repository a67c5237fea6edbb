// What a frame of a run shows: the render::Scene of the world now (support, box, every
// finger link and fingertip), the desired and measured contact forces as arrows, and the
// run's progress coloured by phase. Keeps ODE out of render/ and GL out of sim/.
#pragma once

#include <string>
#include <vector>

#include "handsim/control/controller.h"
#include "handsim/render/scene.h"
#include "handsim/sim/world.h"

namespace handsim::scenario {

struct RenderConfig {
  bool enabled = true;
  double fps = 30;  // frames per simulated second
  // m of arrow per N of force; 0: chosen after the run, so that its largest force is
  // kAutoArrowLength long.
  double arrow_scale = 0;
  // One or more; the first one also gives snapshots.png and run.mp4.
  std::vector<render::Camera> cameras = {render::Camera{}};
  // Simulated times of the (up to four) panels of snapshots.png, e.g. the paper's Fig. 5:
  // before the grasp, lifted, turned, after the break. The loader's default is 10%, 40%,
  // 70% and 97% of the duration.
  std::vector<double> snapshots;
  bool cones = false;  // each contact's friction cone (the object's friction) in the frames
};

inline constexpr double kAutoArrowLength = 0.03;  // m

// The arrows' scale (m per N): `configured` (render.arrow_scale) where positive, else the
// one that draws `largest` (N) kAutoArrowLength long, else 1.
inline double arrow_scale_for(double configured, double largest) {
  if (configured > 0) return configured;
  return largest > 0 ? kAutoArrowLength / largest : 1.0;
}

// Finger k's colour (cycling past eight fingers): its fingertip and force arrows in the
// frames, and its curves in the plots (summary.json lists them).
render::Color finger_color(int k);
// The same as #rrggbb.
std::string hex(const render::Color& c);

// Writes "t = 1.23 s  lift" (the simulated time and the controller's phase) in dark
// letters on white into the top-left corner of `frame`, large enough to stay readable
// in a snapshot panel (half size).
void draw_caption(double t, const char* phase, render::Image& frame);

// Copies `frame` halved (2 x 2 averages) into quadrant `panel` (0..3, row-major) of
// `sheet`, which has the frame's size.
void put_panel(const render::Image& frame, int panel, render::Image& sheet);

// Draws the key of the frames into the bottom-left corner of `sheet`: each finger's
// colour, desired (thick) against measured (thin, darker), and how many N one centimetre
// of arrow is at `arrow_scale` (m per N).
void draw_legend(int fingers, double arrow_scale, render::Image& sheet);

// Fills `scene` (reused: no allocation once it has grown) from the world and the last
// period's sensors and controller output. Each finger in contact gets two arrows in its
// colour, both ending at the contact point with the force the finger applies (so they
// start outside the object and point into it): the desired force thick, the measured one
// thin and darker, `arrow_scale` m per N. With `cones`, each contact also gets its friction
// cone at the object's friction, opening outward from the contact point: a force is within
// friction where its arrow lies inside its cone.
void describe(const sim::World& world, const model::Sensors& sensors,
              const control::ControlOutput& out, double progress, double arrow_scale,
              render::Scene& scene, bool cones = false);

inline constexpr double kConeLength = 0.016;  // m, along the cone's axis

}  // namespace handsim::scenario
