// What the frames show, checked on the scene description the renderer draws: the screwing
// task in the ODE world, stepped by its controller to the grasp and to the turn.
#include <gtest/gtest.h>

#include "handsim/control/controller.h"
#include "handsim/scenario/scene_view.h"
#include "handsim/sim/world.h"
#include "scene_fixture.h"

namespace handsim::scenario {
namespace {

// The screwing scene's world, stepped by its controller.
struct Stepped {
  Scenario sc = testing::load_scene("screwing.yaml");
  sim::World world{sc.world};
  control::ControlOutput out;
  void run_to(double until) { testing::step_scene_to(sc, world, out, until); }
};

// Every finger in contact has its two arrows (desired, then measured), in its colour, each
// ending at the contact point and lying outside the object all along, up to the surface
// layer the contact sinks into it.
TEST(SceneView, ForceArrowsEndAtTheirContactsAndLieOutsideTheObject) {
  for (const double t : {1.0, 2.0}) {
    SCOPED_TRACE(t);
    Stepped s;
    s.run_to(t);
    const model::Sensors& sensors = s.world.sensors();
    render::Scene scene;
    describe(s.world, sensors, s.out, 0.5, 0.01, scene);
    const Eigen::Vector3d half = 0.5 * s.sc.world.object.size;
    std::size_t next = 0;
    int in_contact = 0;
    for (std::size_t f = 0; f < sensors.fingers.size(); ++f) {
      const model::FingerSensors& fs = sensors.fingers[f];
      if (!fs.in_contact) continue;
      ++in_contact;
      for (int kind = 0; kind < 2; ++kind) {
        ASSERT_LT(next, scene.arrows.size());
        const render::Arrow& a = scene.arrows[next++];
        EXPECT_LT((a.tip_W - fs.contact_point_W).norm(), 1e-12) << "finger " << f + 1;
        EXPECT_GT(a.vector_W.norm(), 1e-4) << "finger " << f + 1;
        const render::Color c = finger_color(static_cast<int>(f));
        const float sum = a.color.r + a.color.g + a.color.b, full = c.r + c.g + c.b;
        EXPECT_EQ(sum > 0.8f * full, kind == 0)
            << "desired in the finger's colour, measured darker";
        EXPECT_GT(sum, 0.5f * full) << "a shade of the finger's colour";
        // Points from the tail to the tip, in the object's frame: outside the box (the
        // largest of |p_i| - half_i is the distance outside a face, to first order).
        for (int i = 0; i <= 20; ++i) {
          const Eigen::Vector3d p_W = a.tip_W - (1.0 - i / 20.0) * a.vector_W;
          const Eigen::Vector3d p_O = sensors.q_WO.conjugate() * (p_W - sensors.p_WO);
          EXPECT_GT((p_O.cwiseAbs() - half).maxCoeff(), -1e-3)
              << "finger " << f + 1 << ", point " << i << " of 20 inside the object";
        }
      }
    }
    EXPECT_GE(in_contact, 3);
    EXPECT_EQ(next, scene.arrows.size());
  }
}

}  // namespace
}  // namespace handsim::scenario
