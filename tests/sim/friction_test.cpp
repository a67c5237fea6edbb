// The simulated friction is Coulomb's cone: a box on its support, pushed horizontally in
// any direction, sticks below mu m g and slides above it.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "handsim/sim/world.h"
#include "scene_fixture.h"

namespace handsim::sim {
namespace {

using namespace handsim::model;

constexpr double kPi = 3.14159265358979323846;

// The paper's box alone on its support, both surfaces of friction mu.
WorldModel box(double mu) {
  WorldModel m = testing::load_scene("box_on_table.yaml").world;
  m.fingers.clear();
  m.support.friction = mu;
  m.object.friction = mu;
  return m;
}

// The box's horizontal displacement (m) in `seconds` under a horizontal push of ratio x
// mu m g at `degrees` from the x axis. The push acts 1 mm above the box's base, so that it
// tilts the box as little as a push can; the box settles first.
Eigen::Vector2d displacement(double mu, double degrees, double ratio, double seconds,
                             FrictionModel model = FrictionModel::kCone) {
  WorldModel m = box(mu);
  m.physics.friction = model;
  World w(m);
  const double h = w.model().physics.time_step;
  for (int k = 0; k < 200; ++k) EXPECT_EQ(w.step(), StepStatus::kOk);
  w.begin_period();
  const Eigen::Vector3d start = w.sensors().p_WO;
  const ObjectModel& o = w.model().object;
  const double a = degrees * kPi / 180;
  const Eigen::Vector3d push = ratio * mu * o.mass * w.model().physics.gravity *
                               Eigen::Vector3d(std::cos(a), std::sin(a), 0);
  const Eigen::Vector3d at(0, 0, -0.5 * o.size.z() + 0.001);
  for (int k = 0; k * h < seconds; ++k) {
    w.push_object(push, at);
    EXPECT_EQ(w.step(), StepStatus::kOk) << w.divergence_message();
  }
  w.begin_period();
  const Eigen::Vector3d d = w.sensors().p_WO - start;
  return {d.x(), d.y()};
}

double slide(double mu, double degrees, double ratio, double seconds = 0.3) {
  return displacement(mu, degrees, ratio, seconds).norm();
}

// The push ratio (of mu m g) where the box starts to slide, by bisection: a slide of
// 0.1 mm in 0.3 s separates the two (above the threshold by 1 % the box travels 1.3 mm
// at mu 0.3, below it the box does not move).
double threshold(double mu, double degrees) {
  double lo = 0.5, hi = 2.0;
  for (int i = 0; i < 12; ++i) {
    const double mid = 0.5 * (lo + hi);
    (slide(mu, degrees, mid) > 1e-4 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

class FrictionCone : public ::testing::TestWithParam<double> {};
INSTANTIATE_TEST_SUITE_P(Mu, FrictionCone, ::testing::Values(0.3, 0.8),
                         [](const auto& info) { return info.param < 0.5 ? "Mu0_3" : "Mu0_8"; });

TEST_P(FrictionCone, ABoxSticksBelowMuMgAndSlidesAboveItInEveryDirection) {
  const double mu = GetParam();
  for (const double degrees : {0.0, 22.5, 45.0, 67.5}) {
    SCOPED_TRACE(degrees);
    EXPECT_LT(slide(mu, degrees, 0.98), 1e-4) << "slid below mu m g";
    EXPECT_GT(slide(mu, degrees, 1.02), 1e-3) << "held above mu m g";
    const double t = threshold(mu, degrees);
    std::printf("mu %.1f, push at %4.1f degrees: slides above %.4f mu m g\n", mu, degrees, t);
    EXPECT_NEAR(t, 1.0, 0.02);
  }
}

// A box that slides goes where the push goes, as far as the push less mu m g takes it:
// the friction is mu m g against the slip. The pyramid fails both: at 18.4 degrees its x
// axis gives way and its y axis holds, and the box slides nearly along x. At mu 0.8 the
// box also turns about z as it slides, with the pyramid as with the cone (ODE splits the
// load among the four corners unevenly), which takes 9 % off its slide and 1.3 degrees
// off its heading.
TEST_P(FrictionCone, ABoxSlidesAlongThePushAgainstMuMg) {
  const double mu = GetParam(), ratio = 1.3, seconds = 0.2;
  const double length = mu < 0.5 ? 0.02 : 0.10, heading = mu < 0.5 ? 0.5 : 1.5;
  const double degrees = std::atan2(1.0, 3.0) * 180 / kPi;
  const Eigen::Vector2d d = displacement(mu, degrees, ratio, seconds);
  const double g = 9.81;
  const double expected = 0.5 * (ratio - 1) * mu * g * seconds * seconds;
  EXPECT_NEAR(d.norm(), expected, length * expected);
  EXPECT_NEAR(std::atan2(d.y(), d.x()) * 180 / kPi, degrees, heading);
  const Eigen::Vector2d pyramid =
      displacement(mu, degrees, ratio, seconds, FrictionModel::kPyramid);
  EXPECT_LT(std::atan2(pyramid.y(), pyramid.x()) * 180 / kPi, degrees - 10)
      << "the pyramid's y axis held";
}

}  // namespace
}  // namespace handsim::sim
