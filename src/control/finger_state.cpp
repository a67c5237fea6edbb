#include "handsim/control/finger_state.h"

namespace handsim::control {

FingerMode next_mode(FingerMode mode, FingerTrigger trigger, bool release_is_regrasp) {
  switch (trigger) {
    case FingerTrigger::kGraspEvent:
      return mode == FingerMode::kApproach ? FingerMode::kClosing : mode;
    case FingerTrigger::kBreakEvent:
      return FingerMode::kReleasing;
    case FingerTrigger::kRegraspEvent:
      return mode == FingerMode::kGrasping ? FingerMode::kReleasing : mode;
    case FingerTrigger::kTouched:
      return mode == FingerMode::kClosing ? FingerMode::kGrasping : mode;
    case FingerTrigger::kRampedOut:
      if (mode != FingerMode::kReleasing) return mode;
      return release_is_regrasp ? FingerMode::kMoving : FingerMode::kWithdrawn;
    case FingerTrigger::kMoveEnded:
      return mode == FingerMode::kMoving ? FingerMode::kClosing : mode;
  }
  return mode;
}

}  // namespace handsim::control
