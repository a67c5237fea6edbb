// What the frames show, checked on the scene description the renderer draws: the screwing
// task in the ODE world, stepped by its controller to the grasp and to the turn.
#include <algorithm>
#include <cmath>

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

// A link made of shapes is drawn as those shapes, where the link carries them: a
// cylinder turned onto the link's x axis, centred where the world's body puts it.
TEST(SceneView, LinksOfShapesAreDrawnAsTheirShapes) {
  Scenario sc = testing::load_scene("screwing.yaml");
  for (model::FingerModel& f : sc.world.fingers) {
    model::LinkModel& l = f.links[2];
    l.shapes = {{model::ShapeKind::kCylinder, Eigen::Vector3d(0.006, 0.042, 0),
                 Eigen::Vector3d(0.071, 0, 0), Eigen::Vector3d(0, M_PI / 2, 0)}};
    l.com = Eigen::Vector3d(0.071, 0, 0);
    l.inertia = Eigen::Vector3d(2.7e-7, 2.34e-6, 2.34e-6).asDiagonal();
  }
  sim::World world(sc.world);
  control::ControlOutput out;
  out.fingers.resize(4);
  render::Scene scene;
  describe(world, world.sensors(), out, 0, 0.01, scene);
  int cylinders = 0;
  for (const render::Shape& shape : scene.shapes) {
    if (shape.kind != render::Shape::Kind::kCylinder) continue;
    const int f = cylinders++;
    const Eigen::Isometry3d T = world.link_pose(f, 2);
    EXPECT_LT((shape.pose_W.translation() - T * Eigen::Vector3d(0.071, 0, 0)).norm(), 1e-12);
    // Its axis (local z) along the link's x.
    EXPECT_LT((shape.pose_W.linear().col(2) - T.linear().col(0)).norm(), 1e-12);
    EXPECT_EQ(shape.size.head<2>(), Eigen::Vector2d(0.006, 0.042));
  }
  EXPECT_EQ(cylinders, 4);
}

render::Image grey(int w, int h) {
  render::Image img;
  img.width = w;
  img.height = h;
  img.rgb.assign(static_cast<std::size_t>(w) * h * 3, 128);
  return img;
}

// The pixels of rows [y0, y1) and columns [x0, x1) that are dark (the caption's ink).
int dark_pixels(const render::Image& img, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) n += img.pixel(x, y)[0] < 100;
  return n;
}

// The caption is ink on a white box in the top-left corner and nothing else; another
// time changes only the digits; halved into a snapshot panel, its letters stay crisp
// (every pixel ink or white, none of the greys a blurred font would give).
TEST(SceneView, FramesCarryTheTimeAndThePhase) {
  render::Image a = grey(640, 480), b = grey(640, 480);
  draw_caption(1.3, "lift", a);
  draw_caption(1.4, "lift", b);
  EXPECT_GT(dark_pixels(a, 8, 10, 640, 30), 100);
  EXPECT_EQ(a.pixel(8, 10)[0], 255);  // the box's corner
  EXPECT_EQ(dark_pixels(a, 0, 30, 640, 480), 0);
  EXPECT_EQ(a.pixel(400, 200)[0], 128);  // the rest untouched
  // "t = 1.30 s  lift": characters 12 px apart from x = 12; the '3' is the 6th.
  int first = 640, last = 0;
  for (int x = 0; x < 640; ++x)
    for (int y = 10; y < 30; ++y)
      if (a.pixel(x, y)[0] != b.pixel(x, y)[0]) first = std::min(first, x), last = x;
  EXPECT_GE(first, 12 + 12 * 6);
  EXPECT_LT(last, 12 + 12 * 7);
  render::Image sheet = grey(640, 480);
  put_panel(a, 0, sheet);
  for (int y = 5; y < 15; ++y)
    for (int x = 4; x < 100; ++x) {  // the box: 16 characters at 12 px, halved
      const int v = sheet.pixel(x, y)[0];
      EXPECT_TRUE(v == 255 || v < 60) << x << ", " << y << ": " << v;
    }
  EXPECT_GT(dark_pixels(sheet, 4, 5, 320, 15), 25);
}

// With cones, each finger in contact has its friction cone: apex at the contact point,
// opening outward (against the inward normal) by atan of the object's friction, in the
// finger's colour; the measured force of a finger that holds lies within it. Without,
// none.
TEST(SceneView, FrictionConesOpenOutwardFromTheContacts) {
  Stepped s;
  s.run_to(1.0);
  const model::Sensors& sensors = s.world.sensors();
  render::Scene plain, with;
  describe(s.world, sensors, s.out, 0.5, 0.01, plain);
  describe(s.world, sensors, s.out, 0.5, 0.01, with, true);
  EXPECT_TRUE(plain.cones.empty());
  std::size_t next = 0;
  for (std::size_t f = 0; f < sensors.fingers.size(); ++f) {
    const model::FingerSensors& fs = sensors.fingers[f];
    if (!fs.in_contact) continue;
    ASSERT_LT(next, with.cones.size());
    const render::Cone& c = with.cones[next++];
    EXPECT_TRUE(c.apex_W.isApprox(fs.contact_point_W));
    EXPECT_TRUE(c.axis_W.isApprox(-fs.normal_W.normalized()));
    EXPECT_DOUBLE_EQ(c.half_angle, std::atan(s.sc.world.object.friction));
    EXPECT_DOUBLE_EQ(c.length, kConeLength);
    EXPECT_EQ(hex(c.color), hex(finger_color(static_cast<int>(f))));
    // The force on the object, seen from the contact: its tail lies within the cone.
    const double angle = std::acos(std::clamp((-fs.force_W).normalized().dot(c.axis_W), -1.0, 1.0));
    EXPECT_LT(angle, c.half_angle) << "finger " << f + 1;
  }
  EXPECT_EQ(next, with.cones.size());
  EXPECT_GE(next, 4u);
}

}  // namespace
}  // namespace handsim::scenario
