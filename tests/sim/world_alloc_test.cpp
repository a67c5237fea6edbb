// No heap allocation in our code on the physics step's path, nor in a controller's
// update: global operator new is replaced in this binary and counts calls. (ODE's own
// memory arena comes from malloc, not operator new, and is not what this checks.)

#include <optional>

#include <gtest/gtest.h>

#include "handsim/control/controller.h"
#include "handsim/sim/world.h"
#include "replay.h"
#include "scene_fixture.h"

#include "alloc_counter.h"

using handsim::testing::allocations;

namespace handsim {
namespace {

// The runner's inner loop: servo torques, a physics step, sensors; and once per 10 steps
// the controller (and, with `replay`, the 3D replay's recording). Returns what our code
// allocated from period `from` to `to` of the scene, run from the start.
long allocations_between(const char* scene, int from, int to, bool replay = false,
                         const std::vector<std::string>& overrides = {}) {
  const auto sc = testing::load_scene(scene, overrides);
  sim::World world(sc.world);
  std::optional<scenario::ReplayRecorder> recorder;
  if (replay) recorder.emplace(sc, world, world.sensors());
  auto controller = control::make_controller(sc.control, sc.world);
  control::ControlOutput out;
  const int fingers = static_cast<int>(sc.world.fingers.size());
  out.fingers.resize(fingers);
  std::size_t next_event = 0;
  auto period = [&](int p) {
    const double t = p * sc.control.period;
    while (next_event < sc.timeline.size() && sc.timeline[next_event].time <= t + 1e-12)
      controller->on_event(sc.timeline[next_event++]);
    controller->update(t, world.sensors(), out);
    world.begin_period();
    for (int f = 0; f < fingers; ++f) {
      const control::FingerCommand& c = out.fingers[f];
      world.set_servo(f, c.tau_ff, c.q_ref, c.qd_ref, c.kp, c.kd);
    }
    for (int k = 0; k < 10; ++k) EXPECT_EQ(world.step(), sim::StepStatus::kOk);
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
