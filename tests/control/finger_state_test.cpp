// The finger modes' transition table (finger_state.h), row by row, and every pair it
// leaves alone.
#include <array>

#include <gtest/gtest.h>

#include "handsim/control/finger_state.h"

namespace handsim::control {
namespace {

using M = FingerMode;
using T = FingerTrigger;

constexpr std::array<M, 6> kModes = {M::kApproach,  M::kClosing,   M::kGrasping,
                                     M::kReleasing, M::kWithdrawn, M::kMoving};
constexpr std::array<T, 6> kTriggers = {T::kGraspEvent, T::kBreakEvent, T::kRegraspEvent,
                                        T::kTouched,    T::kRampedOut,  T::kMoveEnded};

// The header's table: (from, trigger, after a regrasp?) -> to, every other pair a no-op.
M expected(M from, T trigger, bool regrasp) {
  if (trigger == T::kGraspEvent && from == M::kApproach) return M::kClosing;
  if (trigger == T::kBreakEvent) return M::kReleasing;
  if (trigger == T::kRegraspEvent && from == M::kGrasping) return M::kReleasing;
  if (trigger == T::kTouched && from == M::kClosing) return M::kGrasping;
  if (trigger == T::kRampedOut && from == M::kReleasing)
    return regrasp ? M::kMoving : M::kWithdrawn;
  if (trigger == T::kMoveEnded && from == M::kMoving) return M::kClosing;
  return from;
}

TEST(FingerState, EveryModeAndTriggerFollowsTheTable) {
  for (M from : kModes)
    for (T trigger : kTriggers)
      for (bool regrasp : {false, true})
        EXPECT_EQ(next_mode(from, trigger, regrasp), expected(from, trigger, regrasp))
            << static_cast<int>(from) << " " << static_cast<int>(trigger) << " " << regrasp;
}

// A finger's whole course: approach, grasp, a regrasp and its move, the grasp again, a
// break.
TEST(FingerState, AFingersCourseThroughARegraspAndABreak) {
  M m = M::kApproach;
  for (T t : {T::kTouched, T::kRampedOut, T::kMoveEnded, T::kRegraspEvent}) {
    EXPECT_EQ(next_mode(m, t, false), M::kApproach);  // nothing before the grasp event
  }
  m = next_mode(m, T::kGraspEvent, false);
  EXPECT_EQ(m, M::kClosing);
  EXPECT_EQ(next_mode(m, T::kRegraspEvent, false), M::kClosing);  // not grasping: a no-op
  m = next_mode(m, T::kTouched, false);
  EXPECT_EQ(m, M::kGrasping);
  m = next_mode(m, T::kRegraspEvent, false);
  EXPECT_EQ(m, M::kReleasing);
  m = next_mode(m, T::kRampedOut, true);
  EXPECT_EQ(m, M::kMoving);
  m = next_mode(m, T::kMoveEnded, true);
  EXPECT_EQ(m, M::kClosing);
  m = next_mode(next_mode(m, T::kTouched, true), T::kBreakEvent, true);
  EXPECT_EQ(m, M::kReleasing);
  EXPECT_EQ(next_mode(m, T::kRampedOut, false), M::kWithdrawn);
}

}  // namespace
}  // namespace handsim::control
