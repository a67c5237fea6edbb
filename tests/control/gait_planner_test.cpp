// The gait planner on scenes/gaiting.yaml: the plan it writes, where it puts a
// regrasping fingertip, and every way it refuses a target, before any run.
#include "handsim/control/gait_planner.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "scene_fixture.h"

namespace handsim::control {
namespace {

// The gaiting scene with its planned events, and its timeline as written (grasp, lift).
struct Gaiting {
  scenario::Scenario planned, unplanned;
  explicit Gaiting(const std::vector<std::string>& overrides = {})
      : planned(testing::load_scene("gaiting.yaml", overrides)), unplanned(with(overrides)) {}
  static scenario::Scenario with(std::vector<std::string> overrides) {
    overrides.push_back("control.grasp.gait.plan=false");
    return testing::load_scene("gaiting.yaml", overrides);
  }
};

std::string refusal(const std::vector<std::string>& overrides) {
  try {
    testing::load_scene("gaiting.yaml", overrides);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(GaitPlanner, TurnsInStepsOfAtMostMaxStepAndRegraspsEveryFingerOnTheControlGrid) {
  const Gaiting g;
  const GraspConfig& grasp = g.planned.control.grasp;
  EXPECT_FALSE(grasp.gait.plan) << "the resolved file must not plan again";
  double turned = 0, last = -1;
  std::vector<int> regrasps(g.planned.world.fingers.size(), 0);
  for (const TimelineEvent& e : g.planned.timeline) {
    EXPECT_GE(e.time, last);
    last = e.time;
    const double periods = e.time / g.planned.control.period;
    EXPECT_NEAR(periods, std::round(periods), 1e-9) << "t = " << e.time;
    if (e.event == Event::kTurn) {
      EXPECT_LE(std::abs(e.yaw), grasp.gait.max_step + 1e-12);
      EXPECT_EQ(e.duration, grasp.gait.turn_duration);
      turned += e.yaw;
    }
    if (e.event == Event::kRegrasp) ++regrasps[e.finger];
  }
  EXPECT_NEAR(turned, M_PI / 2, 1e-12);
  EXPECT_NEAR(grasp.turns_total, M_PI / 2, 1e-12) << "the lift itself turns nothing";
  for (std::size_t f = 0; f < regrasps.size(); ++f)
    EXPECT_GE(regrasps[f], 1) << "finger " << f + 1 << " never walks";
  // The plan comes after the lift and its settling; the run holds 0.5 s after it.
  GaitPlan plan;
  ASSERT_EQ(plan_gait(g.unplanned.control, g.unplanned.world, g.unplanned.timeline,
                      g.unplanned.duration, plan),
            "");
  EXPECT_EQ(plan.turns, 4);
  EXPECT_EQ(plan.regrasps, static_cast<int>(std::count_if(
                               g.planned.timeline.begin(), g.planned.timeline.end(),
                               [](const auto& e) { return e.event == Event::kRegrasp; })));
  EXPECT_GE(plan.events.front().time, 0.8 + grasp.lift_duration + grasp.gait.settle - 1e-9);
  EXPECT_LE(plan.end_time + 0.5, g.planned.duration + 1e-9);
}

// On a box: the face that the next turn brings toward the finger, at -r phi along it
// (the point that rolls through the face's centre), and beside a fingertip already there.
TEST(GaitPlanner, ARegraspingTipLandsOnTheFaceAheadClearOfTheTipThere) {
  const Gaiting g;
  const model::ObjectGeometry geometry(g.planned.world.object);
  const GraspConfig& grasp = g.planned.control.grasp;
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

TEST(GaitPlanner, RefusesWhatItCannotDoBeforeTheRun) {
  const auto refused = [](const std::vector<std::string>& overrides, const std::string& why) {
    const std::string message = refusal(overrides);
    EXPECT_NE(message.find("key 'control.grasp.gait.plan'"), std::string::npos) << message;
    EXPECT_NE(message.find(why), std::string::npos) << message;
  };
  // The knuckles cannot turn far enough.
  refused({"hand.finger.joints=[{anchor: [0, 0, 0], axis: [0, 0, 1], limits_deg: [-5, 5], "
           "torque_limit: 0.5}, {anchor: [0, 0, 0], axis: [0, 1, 0], limits_deg: [-90, 120], "
           "torque_limit: 0.5}, {anchor: [0.05, 0, 0], axis: [0, 1, 0], limits_deg: [-10, 170], "
           "torque_limit: 0.5}]"},
          "cannot reach");
  refused({"duration=8"}, "the run needs a duration of at least 12.95 s");
  refused({"timeline=[{time: 0.5, event: grasp}, {time: 0.8, event: lift}, {time: 3, event: "
           "break, finger: 2}]"},
          "the timeline breaks finger f2");
  refused({"timeline=[{time: 0.5, event: grasp}]"}, "the timeline has no lift event");
  refused({"timeline=[{time: 0.5, event: grasp}, {time: 0.8, event: lift}, {time: 3, event: "
           "regrasp, finger: 2}]"},
          "give them or plan them, not both");
  // Three fingers cannot walk: two would hold while one moves.
  const scenario::Scenario s = testing::load_scene("gaiting.yaml");
  std::string three = "hand.fingers=[";
  for (int f = 0; f < 3; ++f) {
    const model::FingerModel& fm = s.world.fingers[f];
    three += std::string(f ? ", " : "") + "{name: " + fm.name + ", base: [" +
             std::to_string(fm.base_W.x()) + ", " + std::to_string(fm.base_W.y()) + ", " +
             std::to_string(fm.base_W.z()) + "], yaw_deg: " + std::to_string(fm.yaw * 180 / M_PI) +
             ", initial_tip: [" + std::to_string(0.05 * std::cos(fm.yaw + M_PI)) + ", " +
             std::to_string(0.05 * std::sin(fm.yaw + M_PI)) + ", 0.06]}";
  }
  refused({three + "]"}, "four fingers or more");
}

// Turn events given by hand: the scene file's checks.
TEST(GaitPlanner, TurnEventsGivenByHandAreChecked) {
  const auto bad = [](const std::string& timeline, const std::string& why) {
    const std::string message =
        refusal({"control.grasp.gait.plan=false", "timeline=[" + timeline + "]"});
    EXPECT_NE(message.find(why), std::string::npos) << message;
  };
  bad("{time: 3, event: turn, duration: 1}", "missing required key 'yaw_deg'");
  bad("{time: 3, event: turn, yaw_deg: 10}", "missing required key 'duration'");
  bad("{time: 3, event: lift, yaw_deg: 10}", "'yaw_deg' belongs to a turn event, not to 'lift'");
  bad("{time: 3, event: grasp, duration: 1}", "'duration' belongs to a push or turn event");
  bad("{time: 3, event: turn, yaw_deg: 10, duration: 1}, {time: 3.5, event: turn, yaw_deg: 10, "
      "duration: 1}",
      "a turn starts before the turn at t = 3 s has ended");
  // Turns given by hand count toward the target: the lift turns the rest.
  const scenario::Scenario s = testing::load_scene(
      "gaiting.yaml", {"control.grasp.gait.plan=false",
                       "timeline=[{time: 0.5, event: grasp}, {time: 0.8, event: lift}, {time: 3, "
                       "event: turn, yaw_deg: 30, duration: 1}]"});
  EXPECT_NEAR(s.control.grasp.turns_total, M_PI / 6, 1e-12);
}

}  // namespace
}  // namespace handsim::control
