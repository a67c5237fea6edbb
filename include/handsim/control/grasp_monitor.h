// Whether the grasp still holds the object: the first reason it was lost, for the rest
// of the run. The grasp is lost when, once the forces have been solved for once,
// - fewer than three fingers grasp the object (two broken), or
// - fewer than three grasping fingertips have touched it within the last
//   kContactLostPeriods periods (it slid or bounced out);
// or, at any time, when the force distribution reports that the contacts left are
// collinear or coincident, that no forces within the friction cones hold the object
// (the exact solver's proof), or when a finger cannot reach its pre-grasp point at the
// grasp event. A lost grasp stops the fingers once (begin_stop()): each then holds its
// joints where they were.
#pragma once

#include <array>
#include <span>

#include "handsim/control/controller.h"  // LossReason
#include "handsim/control/finger_state.h"

namespace handsim::control {

// A grasping fingertip that has not touched the object for this many periods no longer
// holds it (a contact flickers for a period or two as a tip rolls over a face).
inline constexpr int kContactLostPeriods = 5;

class GraspMonitor {
 public:
  // The first reason stays; kNone changes nothing.
  void lose(LossReason reason);
  // Counts the fingers that grasp and touch the object; `had_solution`: the forces have
  // been solved for at least once.
  void check_fingers(std::span<const FingerState> fingers, bool had_solution);
  bool lost() const { return reason_ != LossReason::kNone; }
  LossReason reason() const { return reason_; }
  // True once, in the first period after the loss: the caller stops the fingers then.
  bool begin_stop();
  bool stopped() const { return stopped_; }

 private:
  LossReason reason_ = LossReason::kNone;
  bool stopped_ = false;
};

}  // namespace handsim::control
