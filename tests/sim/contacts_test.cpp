// Contacts no controller plans, in the world: fingers on the support, on each other and on
// the palm, the object on the palm, a link on the object, each named by its finger and
// link in the sensors; and a last link's shape inside the fingertip is the fingertip.
#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "world_fixture.h"

namespace handsim::sim {
namespace {

using namespace handsim::model;

// A finger swung down onto the support stops on it; excluded from the support, it passes
// through. Either way the object's sensors count no such contact as the object's.
TEST(World, FingersStandOnTheSupportUnlessExcluded) {
  for (const bool excluded : {false, true}) {
    SCOPED_TRACE(excluded ? "excluded" : "colliding");
    WorldModel m = hand();
    if (excluded) m.collisions.exclude.push_back({"f3", "support"});
    World w(m);
    const double top = m.support.position_W.z() + 0.5 * m.support.size.z();
    double lowest = 1e9;
    int contacts = 0;
    std::array<int, 4> on_support{};  // steps, per finger
    int support_steps = 0;            // steps with any finger on the support
    // Finger 3 is driven to point straight down from its base, through the support's top;
    // the others hold their pose.
    const Eigen::Vector3d down(0, 1.45, 0.1);
    for (int k = 0; k < 1500; ++k) {
      model::JointVector q, qd;
      for (int f = 0; f < 4; ++f) {
        w.joint_state(f, q, qd);
        const model::JointVector target =
            f == 2 ? model::JointVector(down) : m.fingers[f].initial_joints;
        w.set_torques(f, 0.03 * (target - q) - 0.003 * qd +
                             w.kinematics(f).gravity_torques(q, m.physics.gravity));
      }
      ASSERT_EQ(w.step(), StepStatus::kOk) << w.divergence_message();
      w.joint_state(2, q, qd);
      lowest = std::min(lowest, w.kinematics(2).tip_W(q).z() - m.fingers[2].tip_radius);
      contacts += w.sensors().finger_support_contacts;
      for (int f = 0; f < 4; ++f) on_support[f] += w.sensors().fingers[f].on_support;
      support_steps += w.sensors().finger_support_contacts > 0;
    }
    EXPECT_EQ(on_support[2], support_steps) << "finger 3's are the support's contacts";
    EXPECT_EQ(on_support[0] + on_support[1] + on_support[3], 0) << "only finger 3 goes down";
    if (excluded) {
      EXPECT_EQ(contacts, 0);
      EXPECT_LT(lowest, top - 0.005) << "passes through";
    } else {
      EXPECT_GT(contacts, 0);
      EXPECT_GT(lowest, top - 0.002) << "stands on the support, a spring's depth at most";
    }
    EXPECT_FALSE(w.sensors().fingers[2].in_contact);
  }
}

// Two fingers placed through each other push apart, unless their pair is excluded.
TEST(World, FingersMeetEachOtherUnlessExcluded) {
  for (const bool excluded : {false, true}) {
    SCOPED_TRACE(excluded ? "excluded" : "colliding");
    WorldModel m = hand();
    m.fingers[1].base_W = m.fingers[0].base_W + Eigen::Vector3d(0, 0.012, 0);
    m.fingers[1].yaw = m.fingers[0].yaw;
    m.fingers[1].initial_joints = m.fingers[0].initial_joints;
    if (excluded) m.collisions.exclude.push_back({"f2", "f1"});
    World w(m);
    int contacts = 0;
    std::uint32_t on_f1 = 0, on_f2 = 0;  // who touched fingers 1 and 2
    for (int k = 0; k < 5; ++k) {
      ASSERT_EQ(w.step(), StepStatus::kOk);
      contacts += w.sensors().finger_finger_contacts;
      on_f1 |= w.sensors().fingers[0].fingers_touching;
      on_f2 |= w.sensors().fingers[1].fingers_touching;
    }
    if (excluded) {
      EXPECT_EQ(contacts, 0);
      EXPECT_EQ(on_f1 | on_f2, 0u);
    } else {
      EXPECT_GT(contacts, 0);
      EXPECT_EQ(on_f1, 1u << 1) << "finger 2, and no other, touched finger 1";
      EXPECT_EQ(on_f2, 1u << 0) << "finger 1 touched finger 2";
    }
  }
}

// The palm is fixed: the box rests on a palm plate put under it in place of the
// support, unless the pair is excluded. A palm-object contact is a link's, unplanned.
TEST(World, TheBoxRestsOnThePalmUnlessExcluded) {
  for (const bool excluded : {false, true}) {
    SCOPED_TRACE(excluded ? "excluded" : "colliding");
    WorldModel m = hand();
    const double bottom = m.object.position_W.z() - 0.5 * m.object.size.z();
    m.support.position_W.z() -= 0.5;  // out of the way
    LinkShape plate;
    plate.kind = ShapeKind::kBox;
    plate.size = Eigen::Vector3d(0.04, 0.04, 0.01);
    plate.position_F = Eigen::Vector3d(m.object.position_W.x(), m.object.position_W.y(),
                                       bottom - 0.5 * plate.size.z());
    m.palm.push_back(plate);
    if (excluded) m.collisions.exclude.push_back({"object", "palm"});
    World w(m);
    int link_contacts = 0, palm_steps = 0;
    for (int k = 0; k < 300; ++k) {
      ASSERT_EQ(step_compensated(w), StepStatus::kOk) << w.divergence_message();
      link_contacts += w.sensors().link_contacts;
      palm_steps += w.sensors().palm_on_object;
      for (const FingerSensors& fs : w.sensors().fingers) EXPECT_EQ(fs.links_on_object, 0u);
    }
    EXPECT_EQ(palm_steps > 0, link_contacts > 0) << "the palm's are the link contacts";
    const double drop = m.object.position_W.z() - w.sensors().p_WO.z();
    if (excluded) {
      EXPECT_EQ(link_contacts, 0);
      EXPECT_GT(drop, 0.1) << "falls through";
    } else {
      EXPECT_GT(link_contacts, 0);
      EXPECT_LT(drop, 1e-3) << "rests on the plate, a spring's depth at most";
    }
  }
}

// A finger meets the palm with every link but the one jointed to it: a palm sphere put on
// finger 1's tip touches it, one on its first body (link 2, on the universal knuckle)
// does not.
TEST(World, FingersMeetThePalmExceptWhereTheyHangFromIt) {
  for (const bool on_tip : {true, false}) {
    SCOPED_TRACE(on_tip ? "on the tip" : "on the first body");
    WorldModel m = hand();
    const FingerKinematics kin(m.fingers[0]);
    const JointVector& q0 = m.fingers[0].initial_joints;
    const LinkModel& first = m.fingers[0].links[1];
    LinkShape ball;
    ball.kind = ShapeKind::kSphere;
    ball.size = Eigen::Vector3d(0.004, 0, 0);
    ball.position_F = on_tip
                          ? kin.tip_W(q0)
                          : Eigen::Vector3d(kin.link_pose(q0, 1) * (0.5 * (first.from + first.to)));
    m.palm.push_back(ball);
    World w(m);
    ASSERT_EQ(w.step(), StepStatus::kOk);
    EXPECT_EQ(w.sensors().finger_finger_contacts > 0, on_tip);
    EXPECT_EQ(w.sensors().fingers[0].touches_palm, on_tip);
    EXPECT_FALSE(w.sensors().fingers[1].touches_palm);
  }
}

// The hand with a 1 cm box at the middle of finger 1's second link (the one joint 2
// moves), moved `across` it along the link's y axis, and the support out of the way.
WorldModel box_at_second_link(double across) {
  WorldModel m = hand();
  const FingerKinematics kin(m.fingers[0]);
  const Eigen::Isometry3d X = kin.link_pose(m.fingers[0].initial_joints, 1);
  const LinkModel& second = m.fingers[0].links[1];
  m.support.position_W.z() -= 0.5;
  m.object.size = Eigen::Vector3d(0.01, 0.01, 0.01);
  m.object.position_W =
      X * (0.5 * (second.from + second.to)) + X.linear() * Eigen::Vector3d::UnitY() * across;
  return m;
}

// A link on the object is named by its finger and its number: the box put across finger
// 1's second link is on bit 1 of that finger's links_on_object, and on no other finger's;
// the fingertip is not a link.
TEST(World, ALinkOnTheObjectIsNamedByFingerAndLink) {
  World w(box_at_second_link(0));
  ASSERT_EQ(w.step(), StepStatus::kOk);
  EXPECT_EQ(w.sensors().fingers[0].links_on_object, 1u << 1);
  EXPECT_FALSE(w.sensors().fingers[0].in_contact) << "the tip is elsewhere";
  for (int f = 1; f < 4; ++f) EXPECT_EQ(w.sensors().fingers[f].links_on_object, 0u) << f + 1;
  EXPECT_GT(w.sensors().link_contacts, 0);
}

// What no controller plans is gathered over a period's steps, not read at its last one: a
// box dropped beside finger 1's second link grazes it in its first step and falls clear;
// read step by step the touch is gone long before a period of the same steps ends, read
// over the period it is still there.
TEST(World, ATouchShorterThanAPeriodIsCounted) {
  // Beside the link, 0.5 mm into it.
  const WorldModel m = box_at_second_link(hand().fingers[0].links[1].radius + 0.005 - 0.0005);
  World by_step(m);
  int steps = 0;
  for (bool touching = true; touching && steps < 500; ++steps) {
    by_step.begin_period();
    ASSERT_EQ(by_step.step(), StepStatus::kOk);
    touching = by_step.sensors().fingers[0].links_on_object != 0;
    if (steps == 0) ASSERT_TRUE(touching) << "the box starts on the link";
  }
  ASSERT_LT(steps, 500) << "the box falls clear";
  World by_period(m);
  by_period.begin_period();
  for (int i = 0; i < steps; ++i) ASSERT_EQ(by_period.step(), StepStatus::kOk);
  EXPECT_EQ(by_period.sensors().fingers[0].links_on_object, 1u << 1);
  EXPECT_GT(by_period.sensors().link_contacts, 0);
  by_period.begin_period();
  ASSERT_EQ(by_period.step(), StepStatus::kOk);
  EXPECT_EQ(by_period.sensors().fingers[0].links_on_object, 0u) << "a new period starts clear";
}

// A shape of the last link inside the fingertip's sphere (a URDF tip link's own collision
// sphere) is the fingertip's: a box under the tip touches the tip alone. One a little
// larger than the tip is a link's, and touches as link 3.
TEST(World, ALastLinksShapeInsideTheTipIsTheTip) {
  for (const double radius : {0.008, 0.0085}) {
    SCOPED_TRACE("a sphere of " + std::to_string(radius) + " m at the tip");
    WorldModel m = hand();
    FingerModel& f = m.fingers[0];
    LinkModel& last = f.links[2];
    // The link as shapes: its capsule and the sphere, with the capsule's mass.
    LinkShape rod;
    rod.kind = ShapeKind::kCapsule;
    const Eigen::Vector3d d = last.to - last.from;
    rod.size = Eigen::Vector3d(last.radius, d.norm(), 0);
    rod.position_F = 0.5 * (last.from + last.to);
    rod.rpy = Eigen::Vector3d(0, M_PI / 2, 0);  // z along the link's x
    LinkShape ball;
    ball.kind = ShapeKind::kSphere;
    ball.size = Eigen::Vector3d(radius, 0, 0);
    ball.position_F = f.tip_F;
    last.shapes = {rod, ball};
    last.com = rod.position_F;
    last.inertia = Eigen::Vector3d(1e-7, 1e-6, 1e-6).asDiagonal();
    const FingerKinematics kin(f);
    m.support.position_W.z() -= 0.5;  // out of the way
    m.object.size = Eigen::Vector3d(0.01, 0.01, 0.01);
    m.object.position_W =
        kin.tip_W(f.initial_joints) - Eigen::Vector3d(0, 0, f.tip_radius + 0.005 - 0.0003);
    World w(m);
    ASSERT_EQ(w.step(), StepStatus::kOk);
    EXPECT_TRUE(w.sensors().fingers[0].in_contact);
    EXPECT_EQ(w.sensors().fingers[0].links_on_object, radius > f.tip_radius ? 1u << 2 : 0u);
  }
}

}  // namespace
}  // namespace handsim::sim
