// The grasp monitor on made-up finger states: which counts lose the grasp, which reason
// stays, and the one stop.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "handsim/control/grasp_monitor.h"

namespace handsim::control {
namespace {

// Four fingers: the first `grasping` in kGrasping, the rest released; every grasping
// fingertip touched `apart` periods ago.
std::vector<FingerState> fingers(int grasping, int apart = 0) {
  std::vector<FingerState> f(4);
  for (int i = 0; i < 4; ++i) {
    f[i].mode = i < grasping ? FingerMode::kGrasping : FingerMode::kReleasing;
    f[i].periods_apart = apart;
  }
  return f;
}

LossReason check(const std::vector<FingerState>& f, bool had_solution) {
  GraspMonitor m;
  m.check_fingers(f, had_solution);
  return m.reason();
}

TEST(GraspMonitor, LosesTheGraspOnFewerThanThreeFingersOnceSolved) {
  EXPECT_EQ(check(fingers(4), true), LossReason::kNone);
  EXPECT_EQ(check(fingers(3), true), LossReason::kNone);
  EXPECT_EQ(check(fingers(2), true), LossReason::kFewGrasping);
  // Before the first solution the fingers are still closing in.
  EXPECT_EQ(check(fingers(2), false), LossReason::kNone);
  EXPECT_EQ(check(fingers(0), false), LossReason::kNone);
}

TEST(GraspMonitor, AFingertipApartForKContactLostPeriodsNoLongerTouches) {
  EXPECT_EQ(check(fingers(3, kContactLostPeriods - 1), true), LossReason::kNone);
  EXPECT_EQ(check(fingers(3, kContactLostPeriods), true), LossReason::kFewTouching);
  std::vector<FingerState> f = fingers(4);
  f[0].periods_apart = f[1].periods_apart = kContactLostPeriods;
  EXPECT_EQ(check(f, true), LossReason::kFewTouching);
  f[1].periods_apart = 0;
  EXPECT_EQ(check(f, true), LossReason::kNone);
}

TEST(GraspMonitor, TheFirstReasonStays) {
  GraspMonitor m;
  EXPECT_FALSE(m.lost());
  m.lose(LossReason::kNone);
  EXPECT_FALSE(m.lost());
  m.lose(LossReason::kDegenerate);
  m.lose(LossReason::kInfeasible);
  m.check_fingers(fingers(1), true);
  EXPECT_TRUE(m.lost());
  EXPECT_EQ(m.reason(), LossReason::kDegenerate);
}

TEST(GraspMonitor, StopsOnceAfterTheLoss) {
  GraspMonitor m;
  EXPECT_FALSE(m.begin_stop());
  EXPECT_FALSE(m.stopped());
  m.lose(LossReason::kFewGrasping);
  EXPECT_TRUE(m.begin_stop());
  EXPECT_TRUE(m.stopped());
  EXPECT_FALSE(m.begin_stop());
  EXPECT_TRUE(m.stopped());
}

// The words are the log's and summary.json's: a run's message says them.
TEST(GraspMonitor, ReasonsReadAsTheLogWritesThem) {
  EXPECT_STREQ(to_string(LossReason::kNone), "");
  EXPECT_STREQ(to_string(LossReason::kFewGrasping), "fewer than three fingers grasp the object");
  EXPECT_STREQ(to_string(LossReason::kInfeasible),
               "no contact forces within the friction cones hold the object (exact solver)");
  for (int r = 1; r < static_cast<int>(kLossReasonTexts.size()); ++r)
    EXPECT_GT(std::string(kLossReasonTexts[r]).size(), 0u) << r;
}

}  // namespace
}  // namespace handsim::control
