// replay.json: what the 3D replay of report.html shows, recorded every control period.
// The scene's shapes (support, object, palm, links, fingertips: render::Scene as frames
// describe it) are written once; then per period every shape's pose, each finger's
// contact point with its desired and measured force, and the controller's phase. The
// arrays are little-endian float32 (times float64), base64-encoded:
//
//   {"format": "handsim-replay 1", "scenario": name, "periods": P, "period_s": dt,
//    "t": float64[P], "phases": [names], "phase": uint8[P] (index into phases),
//    "shapes": [{"kind": "box"|"sphere"|"capsule"|"cylinder"|"mesh", "size": [3],
//                "color": "#rrggbb", "vertices": [x, y, z, ...], "triangles": [i, ...]}],
//    "object": index of the object in shapes,
//    "poses": float32[P][shapes][7] (x, y, z, qx, qy, qz, qw; the shape's frame in W),
//    "fingers": [{"name": "f1", "color": "#rrggbb"}],
//    "forces": float32[P][fingers][13] (contact point, desired force (NaN where none),
//              measured force, in contact 0/1, the contact's inward normal; W, m and N),
//    "friction": the object's friction coefficient (the cones' half-angle, atan mu),
//    "cone_length": the cones' length along their axis (m, the frames' kConeLength),
//    "arrow_scale": m per N, "cameras": [{"name", "position", "target", "fov_deg"}]}
//
// A mesh's vertices are in its shape's frame, triangles counter-clockwise from outside.
#pragma once

#include <string>
#include <vector>

#include "handsim/control/controller.h"
#include "handsim/render/scene.h"
#include "handsim/scenario/scene_file.h"
#include "handsim/sim/world.h"

namespace handsim::scenario {

class ReplayRecorder {
 public:
  // Takes the scene's shapes from `world` as it starts (`sensors`: its readings), and
  // reserves every period of the scenario: record() then never allocates.
  ReplayRecorder(const Scenario& sc, const sim::World& world, const model::Sensors& sensors);
  // The period that ended at world.time().
  void record(const sim::World& world, const model::Sensors& sensors,
              const control::ControlOutput& out);
  // replay.json's text. `arrow_scale` > 0: the frames' (m per N), else the scenario's
  // render.arrow_scale, else the one that draws the largest recorded force
  // kAutoArrowLength long.
  std::string json(double arrow_scale) const;

 private:
  static constexpr int kForceFloats = 13;
  const Scenario& sc_;
  render::Scene scene_;  // each period's description, reused
  std::string shapes_json_;
  int object_ = 1;
  std::size_t shapes_ = 0, fingers_ = 0;
  std::vector<double> t_;
  std::vector<unsigned char> phase_;
  std::vector<float> poses_, forces_;
  double largest_force_ = 0;  // N
};

}  // namespace handsim::scenario
