// control.grasp.gait in the scene file: the loader writes the plan into the resolved
// timeline, reports the planner's refusal at the key that asked for the plan, and checks
// turn events given by hand. The planner itself is tests/control/gait_planner_test.cpp's.
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "scene_fixture.h"

namespace handsim::scenario {
namespace {

std::string refusal(const std::vector<std::string>& overrides) {
  try {
    testing::load_scene("gaiting.yaml", overrides);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(SceneFileGait, ThePlanJoinsTheResolvedTimelineOnce) {
  const Scenario s = testing::load_scene("gaiting.yaml");
  EXPECT_FALSE(s.control.grasp.gait.plan) << "the resolved file must not plan again";
  EXPECT_TRUE(std::is_sorted(s.timeline.begin(), s.timeline.end(),
                             [](const auto& a, const auto& b) { return a.time < b.time; }));
  const auto turns = std::count_if(s.timeline.begin(), s.timeline.end(),
                                   [](const auto& e) { return e.event == control::Event::kTurn; });
  EXPECT_EQ(turns, 4);
  EXPECT_NEAR(s.control.grasp.turns_total, M_PI / 2, 1e-12) << "the lift itself turns nothing";
  // The resolved file reads back as the same scenario.
  EXPECT_EQ(resolved_yaml(parse_scenario(resolved_yaml(s), "resolved.yaml")), resolved_yaml(s));
}

TEST(SceneFileGait, APlanThatCannotBeMadeIsAnErrorAtItsKey) {
  const std::string message = refusal({"duration=8"});
  EXPECT_NE(message.find("gaiting.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find("key 'control.grasp.gait.plan'"), std::string::npos) << message;
  EXPECT_NE(message.find("the run needs a duration of at least 12.95 s"), std::string::npos)
      << message;
}

// Turn events given by hand: the scene file's checks.
TEST(SceneFileGait, TurnEventsGivenByHandAreChecked) {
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
  const Scenario s = testing::load_scene(
      "gaiting.yaml", {"control.grasp.gait.plan=false",
                       "timeline=[{time: 0.5, event: grasp}, {time: 0.8, event: lift}, {time: 3, "
                       "event: turn, yaw_deg: 30, duration: 1}]"});
  EXPECT_NEAR(s.control.grasp.turns_total, M_PI / 6, 1e-12);
}

}  // namespace
}  // namespace handsim::scenario
