#include "handsim/model/hand_model.h"

#include <cmath>

namespace handsim::model {

bool universal_knuckle_fits(const FingerModel& f) {
  constexpr double kTol = 1e-9;
  if (f.dof() < 2) return false;
  const JointModel& j1 = f.joints[0];
  const JointModel& j2 = f.joints[1];
  const LinkModel& l1 = f.links[0];
  return (j1.anchor - j2.anchor).norm() <= kTol &&
         std::abs(j1.axis.normalized().dot(j2.axis.normalized())) <= kTol &&
         (l1.to - l1.from).norm() <= kTol && (l1.from - j1.anchor).norm() <= kTol;
}

}  // namespace handsim::model
