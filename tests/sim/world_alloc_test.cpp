// No heap allocation in our code on the physics step's path, nor in a controller's
// update: global operator new is replaced in this binary and counts calls. (ODE's own
// memory arena comes from malloc, not operator new, and is not what this checks.)

#include <optional>

#include <gtest/gtest.h>

#include "handsim/control/controller.h"
#include "handsim/scenario/simulation_loop.h"
#include "handsim/sim/world.h"
#include "replay.h"
#include "scene_fixture.h"

#include "alloc_counter.h"

using handsim::testing::allocations;

namespace handsim {
namespace {

// The runner's period loop (SimulationLoop: events, pushes, sensor noise, the controller,
// the physics steps; and, with `replay`, the 3D replay's recording). Returns what our code
// allocated from period `from` to `to` of the scene, run from the start.
long allocations_between(const char* scene, int from, int to, bool replay = false,
                         const std::vector<std::string>& overrides = {}) {
  const auto sc = testing::load_scene(scene, overrides);
  sim::World world(sc.world);
  std::optional<scenario::ReplayRecorder> recorder;
  if (replay) recorder.emplace(sc, world, world.sensors());
  auto controller = control::make_controller(sc.control, sc.world);
  control::ControlOutput out;
  out.fingers.resize(sc.world.fingers.size());
  scenario::SimulationLoop loop(sc, world, *controller);
  auto period = [&](int p) {
    EXPECT_TRUE(loop.period(p * sc.control.period, out));
    if (recorder) recorder->record(world, world.sensors(), out);
  };
  int p = 0;
  for (; p < from; ++p) period(p);
  const long before = allocations();
  for (; p < to; ++p) period(p);
  return allocations() - before;
}

// After the grasp is established, nothing of ours allocates: from 1.0 s to 2.0 s of the
// screwing task (lifting, the break at 1.5 s), and through the gait's first regrasps,
// their moves and their force ramps (4.7 s to 7.5 s of scenes/gaiting.yaml).
TEST(StepPathAllocation, PhysicsStepAndControllerUpdateDoNotAllocate) {
  EXPECT_EQ(allocations_between("screwing.yaml", 100, 200), 0);
  EXPECT_EQ(allocations_between("gaiting.yaml", 470, 750), 0);
  // The cone's steps solved again too: at sweep point 0040 (mu 0.7, 0.05 kg) and through
  // the gait's regrasps, where the loads change.
  const std::vector<std::string> cone = {"physics.friction=cone"};
  EXPECT_EQ(
      allocations_between("screwing.yaml", 100, 300, false,
                          {"physics.friction=cone", "object.friction=0.7", "object.mass=0.05"}),
      0);
  EXPECT_EQ(allocations_between("gaiting.yaml", 470, 750, false, cone), 0);
  // A push during the hold and noisy sensors: the loop's own work.
  EXPECT_EQ(allocations_between(
                "screwing.yaml", 100, 300, false,
                {"timeline=[{time: 0.5, event: grasp}, {time: 0.8, event: lift}, {time: 1.5, "
                 "event: break, finger: 1}, {time: 2.35, event: push, force: [0.5, 0, 0], "
                 "duration: 0.1}]",
                 "sensors.force_noise=0.02", "sensors.position_noise=0.0002",
                 "sensors.orientation_noise=0.002"}),
            0);
  // The replay reserves its whole run when it is made: recording adds no allocation from
  // the first period on, contacts made and broken included (the controller's own, as it
  // starts, are counted on both sides).
  EXPECT_EQ(allocations_between("screwing.yaml", 0, 300, true),
            allocations_between("screwing.yaml", 0, 300));
  // The counter sees this binary's allocations: the checks above can fail.
  const long probe = allocations();
  ::operator delete(::operator new(16));  // a direct call: unlike new-expressions, not elided
  EXPECT_EQ(allocations() - probe, 1);
}

}  // namespace
}  // namespace handsim
