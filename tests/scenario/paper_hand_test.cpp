// The paper's hand, world and tasks that control's tests build in code
// (tests/support/paper_hand.h) are the shipped files' values: each scenario below, with
// its world, control block and timeline replaced by the code's, resolves to the same
// YAML, byte for byte, as the file.
#include <gtest/gtest.h>

#include "paper_hand.h"
#include "scene_fixture.h"

namespace handsim::scenario {
namespace {

void expect_same_resolved(const Scenario& loaded, const model::WorldModel& world,
                          const control::ControlConfig& control,
                          const std::vector<control::TimelineEvent>& timeline) {
  Scenario built = loaded;
  built.world = world;
  built.control = control;
  built.timeline = timeline;
  EXPECT_EQ(resolved_yaml(built), resolved_yaml(loaded));
}

TEST(PaperHandInCode, IsTheScrewingScene) {
  const model::WorldModel world = testing::paper_world();
  expect_same_resolved(testing::load_scene("screwing.yaml"), world,
                       testing::screwing_control(world), testing::screwing_timeline());
}

TEST(PaperHandInCode, IsTheBoxOnTheTable) {
  const model::WorldModel world = testing::paper_world();
  const Scenario loaded = testing::load_scene("box_on_table.yaml");
  expect_same_resolved(loaded, world, testing::hold_control(world), loaded.timeline);
}

TEST(PaperHandInCode, IsTheRedundantHand) {
  const model::WorldModel world = testing::paper_world(/*redundant=*/true);
  expect_same_resolved(
      testing::load_scene("screwing.yaml", {"hand.file=" + std::string(HANDSIM_SOURCE_DIR) +
                                            "/config/hands/redundant_hand.yaml"}),
      world, testing::screwing_control(world), testing::screwing_timeline());
}

// Before its plan: the planner itself is control's test's to run.
TEST(PaperHandInCode, IsTheGaitingSceneBeforeItsPlan) {
  const model::WorldModel world = testing::paper_world();
  control::ControlConfig control = testing::gaiting_control(world);
  control.grasp.gait.plan = false;
  const Scenario loaded = testing::load_scene("gaiting.yaml", {"control.grasp.gait.plan=false"});
  EXPECT_EQ(loaded.duration, testing::kGaitingDuration);
  expect_same_resolved(loaded, world, control, testing::gaiting_timeline());
}

}  // namespace
}  // namespace handsim::scenario
