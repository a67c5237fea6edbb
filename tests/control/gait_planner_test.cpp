// The gait planner on the paper's hand and box built in code (tests/support/paper_hand.h,
// the values of scenes/gaiting.yaml): the plan it writes, where it puts a regrasping
// fingertip, and every way it refuses a target, before any run. How the scene loader
// reports them is tests/scenario/scene_file_gait_test.cpp's.
#include "handsim/control/gait_planner.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "paper_hand.h"

namespace handsim::control {
namespace {

struct Gaiting {
  model::WorldModel world = testing::paper_world();
  ControlConfig control = testing::gaiting_control(world);
  std::vector<TimelineEvent> timeline = testing::gaiting_timeline();
  double duration = testing::kGaitingDuration;

  std::string plan(GaitPlan& plan) const {
    return plan_gait(control, world, timeline, duration, plan);
  }
  std::string refusal() const {
    GaitPlan p;
    return plan(p);
  }
};

TEST(GaitPlanner, TurnsInStepsOfAtMostMaxStepAndRegraspsEveryFingerOnTheControlGrid) {
  const Gaiting g;
  GaitPlan plan;
  ASSERT_EQ(g.plan(plan), "");
  const GaitConfig& gait = g.control.grasp.gait;
  double turned = 0, last = -1;
  int regrasp_events = 0;
  std::vector<int> regrasps(g.world.fingers.size(), 0);
  for (const TimelineEvent& e : plan.events) {
    EXPECT_GE(e.time, last);
    last = e.time;
    const double periods = e.time / g.control.period;
    EXPECT_NEAR(periods, std::round(periods), 1e-9) << "t = " << e.time;
    if (e.event == Event::kTurn) {
      EXPECT_LE(std::abs(e.yaw), gait.max_step + 1e-12);
      EXPECT_EQ(e.duration, gait.turn_duration);
      turned += e.yaw;
    }
    if (e.event == Event::kRegrasp) {
      ++regrasps[e.finger];
      ++regrasp_events;
    }
  }
  EXPECT_NEAR(turned, M_PI / 2, 1e-12);
  for (std::size_t f = 0; f < regrasps.size(); ++f)
    EXPECT_GE(regrasps[f], 1) << "finger " << f + 1 << " never walks";
  EXPECT_EQ(plan.turns, 4);
  EXPECT_EQ(plan.regrasps, regrasp_events);
  // The plan comes after the lift and its settling; the run holds 0.5 s after it.
  const double lift = 0.8;
  EXPECT_GE(plan.events.front().time, lift + g.control.grasp.lift_duration + gait.settle - 1e-9);
  EXPECT_LE(plan.end_time + 0.5, g.duration + 1e-9);
}

// On a box: the face that the next turn brings toward the finger, at -r phi along it
// (the point that rolls through the face's centre), and beside a fingertip already there.
TEST(GaitPlanner, ARegraspingTipLandsOnTheFaceAheadClearOfTheTipThere) {
  const Gaiting g;
  const model::ObjectGeometry geometry(g.world.object);
  const GraspConfig& grasp = g.control.grasp;
  const double r = 0.008, yaw = M_PI / 4;  // the box turned by 45 degrees
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d home(1, 0, 0);  // a finger on +x
  bool fits;
  const model::SurfacePoint alone = regrasp_contact(geometry, R, home, grasp, r, {}, fits);
  ASSERT_TRUE(fits);
  // The face whose normal is at -45 degrees (the box's -y face), phi = -pi/4.
  EXPECT_LT((alone.normal_O - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);
  EXPECT_NEAR(alone.point_O.y(), -0.015, 1e-12);
  EXPECT_NEAR(alone.point_O.x(), r * M_PI / 4, 1e-12);
  // A tip of the same size already at -6 mm on that face: the new one keeps 2r + gap.
  const model::SurfacePoint beside =
      regrasp_contact(geometry, R, home, grasp, r, {{Eigen::Vector3d(-0.006, -0.015, 0), r}}, fits);
  ASSERT_TRUE(fits);
  EXPECT_NEAR(beside.point_O.x(), -0.006 + 2 * r + kTipGap, 1e-12);
  // One in the middle leaves no room within the face's edges.
  regrasp_contact(geometry, R, home, grasp, r, {{Eigen::Vector3d(0, -0.015, 0), r}}, fits);
  EXPECT_FALSE(fits);
  // A tip on another face is no obstacle.
  const model::SurfacePoint elsewhere =
      regrasp_contact(geometry, R, home, grasp, r, {{Eigen::Vector3d(0.015, 0, 0), r}}, fits);
  EXPECT_TRUE(fits);
  EXPECT_NEAR(elsewhere.point_O.x(), alone.point_O.x(), 1e-12);
}

void expect_refused(const Gaiting& g, const std::string& why) {
  const std::string message = g.refusal();
  EXPECT_NE(message.find(why), std::string::npos) << message;
}

TEST(GaitPlanner, RefusesKnucklesThatCannotTurnFarEnough) {
  Gaiting g;
  for (model::FingerModel& f : g.world.fingers) {
    f.joints[0].lower = -5 * testing::kDeg;
    f.joints[0].upper = 5 * testing::kDeg;
  }
  expect_refused(g, "cannot reach");
}

TEST(GaitPlanner, RefusesARunTooShortForThePlan) {
  Gaiting g;
  g.duration = 8;
  expect_refused(g, "the run needs a duration of at least 12.95 s");
}

TEST(GaitPlanner, RefusesTimelinesItCannotPlanOn) {
  Gaiting g;
  g.timeline.push_back({3, Event::kBreak, 1});
  expect_refused(g, "the timeline breaks finger f2");
  g.timeline = {{0.5, Event::kGrasp, -1}};
  expect_refused(g, "the timeline has no lift event");
  g.timeline = testing::gaiting_timeline();
  g.timeline.push_back({3, Event::kRegrasp, 1});
  expect_refused(g, "give them or plan them, not both");
}

// Three fingers cannot walk: two would hold while one moves.
TEST(GaitPlanner, RefusesAHandOfThreeFingers) {
  Gaiting g;
  g.world.fingers.pop_back();
  expect_refused(g, "four fingers or more");
}

}  // namespace
}  // namespace handsim::control
