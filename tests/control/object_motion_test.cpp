// The object's path and wrench on made-up sensor readings: the minimum-jerk blend, the
// wrench at rest on target, the integral's cap, the turns and the frozen start.
#include <cmath>

#include <gtest/gtest.h>

#include "handsim/control/object_motion.h"

namespace handsim::control {
namespace {

using Eigen::Vector3d;

constexpr double kG = 9.81, kPeriod = 0.01;

ObjectBelief box() {
  ObjectBelief b;
  b.mass = 0.1;
  b.inertia = Eigen::Vector3d(4e-5, 4e-5, 1.5e-5).asDiagonal();
  return b;
}

// The object sensed at p, turned by yaw about z, at rest.
model::Sensors at(const Vector3d& p, double yaw) {
  model::Sensors s;
  s.p_WO = p;
  s.q_WO = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()));
  return s;
}

TEST(ObjectMotion, MinJerkGoesFromZeroToOneAtRestAndItsRatesAreItsDerivatives) {
  const double d = 1.5;
  for (double t : {-0.1, 0.0}) {
    const Blend b = min_jerk(t, d);
    EXPECT_EQ(b.s, 0);
    EXPECT_EQ(b.ds, 0);
    EXPECT_EQ(b.dds, 0);
  }
  for (double t : {d, d + 1}) {
    const Blend b = min_jerk(t, d);
    EXPECT_EQ(b.s, 1);
    EXPECT_EQ(b.ds, 0);
    EXPECT_EQ(b.dds, 0);
  }
  EXPECT_DOUBLE_EQ(min_jerk(d / 2, d).s, 0.5);
  const double h = 1e-6;
  for (double t = 0.1; t < d; t += 0.2) {
    const Blend b = min_jerk(t, d);
    EXPECT_NEAR(b.ds, (min_jerk(t + h, d).s - min_jerk(t - h, d).s) / (2 * h), 1e-6) << t;
    EXPECT_NEAR(b.dds, (min_jerk(t + h, d).ds - min_jerk(t - h, d).ds) / (2 * h), 1e-5) << t;
  }
}

// Lifted to the target and held there at rest: the fingers carry the weight, no moment.
TEST(ObjectMotion, AtRestOnTargetTheWrenchIsTheWeight) {
  GraspConfig g;
  g.target_position_W = Vector3d(0, 0, 0.08);
  g.target_yaw = 0.3;
  ObjectMotion m(g, box(), kG, kPeriod, g.target_position_W, g.target_yaw);
  const model::Sensors s = at(g.target_position_W, g.target_yaw);
  m.lift(0.5);
  for (double t : {0.0, 0.5, 1.0, 5.0}) {
    m.follow_sensed_pose(s);
    const ObjectTarget target = m.target(t, s, true);
    EXPECT_NEAR((target.p_d - g.target_position_W).norm(), 0, 1e-15) << t;
    EXPECT_NEAR(target.Q.head<3>().x(), 0, 1e-12);
    EXPECT_NEAR(target.Q.head<3>().y(), 0, 1e-12);
    EXPECT_NEAR(target.Q.head<3>().z(), 0.1 * kG, 1e-12) << t;
    EXPECT_NEAR(target.Q.tail<3>().norm(), 0, 1e-12) << t;
  }
}

// A lasting error below the target: the integral adds at most kIntegralShare x gravity,
// and not while `integrate` is false.
TEST(ObjectMotion, TheIntegralIsCappedAndStopsWhenAsked) {
  GraspConfig g;
  g.ki = 8000;
  g.kp = g.kv = 0;
  g.target_position_W = Vector3d(0, 0, 0.08);
  g.target_yaw = 0;
  ObjectMotion m(g, box(), kG, kPeriod, g.target_position_W, 0);
  const model::Sensors low = at(g.target_position_W - Vector3d(0, 0, 0.01), 0);
  m.lift(0);
  double last = 0;
  for (int k = 0; k < 200; ++k) last = m.target(k * kPeriod, low, true).Q.z();
  EXPECT_NEAR(last, 0.1 * kG * (1 + kIntegralShare), 1e-12);
  EXPECT_EQ(m.target(2.0, low, false).Q.z(), last);
}

// The lift turns the object by what the turn events leave of the target yaw; at the end
// of the last turn the desired yaw is the target's.
TEST(ObjectMotion, TheLiftAndTheTurnsAddUpToTheTargetYaw) {
  GraspConfig g;
  g.target_yaw = 1.0;
  g.turns_total = 0.6;
  g.lift_duration = 1.0;
  ObjectMotion m(g, box(), kG, kPeriod, Vector3d::Zero(), 0.1);
  const model::Sensors s = at(Vector3d::Zero(), 0.1);
  m.lift(0);
  const auto yaw = [&](double t) {
    const Eigen::AngleAxisd a(m.target(t, s, true).q_d);
    return a.angle() * a.axis().z();
  };
  EXPECT_NEAR(yaw(1.0), 0.4, 1e-12);  // 0.1 + (1.0 - 0.6 - 0.1)
  m.turn(1.0, 0.25, 0.5);
  EXPECT_TRUE(m.turning(1.2));
  EXPECT_NEAR(yaw(1.5), 0.65, 1e-12);
  m.turn(2.0, 0.35, 0.5);
  EXPECT_NEAR(yaw(2.5), 1.0, 1e-12);
  EXPECT_FALSE(m.turning(2.5));
}

// The start follows the sensed pose up to the lift's first period, then stays.
TEST(ObjectMotion, TheStartIsFrozenAtTheLift) {
  GraspConfig g;
  ObjectMotion m(g, box(), kG, kPeriod, Vector3d::Zero(), 0);
  EXPECT_TRUE(m.follow_sensed_pose(at(Vector3d(0.01, 0, 0), 0.2)));
  EXPECT_EQ(m.p_start(), Vector3d(0.01, 0, 0));
  EXPECT_NEAR(m.yaw_start(), 0.2, 1e-15);
  m.lift(0.8);
  EXPECT_TRUE(m.follow_sensed_pose(at(Vector3d(0.02, 0, 0), 0.3)));
  EXPECT_FALSE(m.follow_sensed_pose(at(Vector3d(0.05, 0, 0), 0.5)));
  EXPECT_EQ(m.p_start(), Vector3d(0.02, 0, 0));
  EXPECT_NEAR(m.yaw_start(), 0.3, 1e-15);
  EXPECT_TRUE(m.lifting(0.9));
  EXPECT_FALSE(m.lifting(0.8 + g.lift_duration + 1e-9));
}

}  // namespace
}  // namespace handsim::control
