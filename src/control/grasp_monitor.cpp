#include "handsim/control/grasp_monitor.h"

#include "handsim/gfo/contact.h"

namespace handsim::control {

void GraspMonitor::lose(LossReason reason) {
  if (reason_ == LossReason::kNone) reason_ = reason;
}

void GraspMonitor::check_fingers(std::span<const FingerState> fingers, bool had_solution) {
  int grasping = 0, touching = 0;
  for (const FingerState& f : fingers) {
    grasping += f.mode == FingerMode::kGrasping;
    touching += f.mode == FingerMode::kGrasping && f.periods_apart < kContactLostPeriods;
  }
  const int needed = gfo::min_contacts(gfo::ContactModel::kPoint);
  if (had_solution && grasping < needed) lose(LossReason::kFewGrasping);
  if (had_solution && touching < needed) lose(LossReason::kFewTouching);
}

bool GraspMonitor::begin_stop() {
  if (!lost() || stopped_) return false;
  stopped_ = true;
  return true;
}

}  // namespace handsim::control
