// The links' gap to the object (link_clearance.h) on a flat finger built here: exact for
// capsules, a tilted cylinder's rim where its spheres would be wrong, the fingertip's
// sphere left out, and the direction that widens the gap against finite differences.
#include "handsim/model/link_clearance.h"

#include <cmath>

#include <gtest/gtest.h>

namespace handsim::model {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// Three joints about y at x = 0, 4 and 8 cm; capsule links of 6 mm between them, the
// last to the tip's centre at 10 cm (an 8 mm tip): at zero angles the finger lies along
// x at z = 0.
FingerModel flat_finger() {
  FingerModel f;
  for (int k = 0; k < 3; ++k) {
    f.joints[k].anchor = Vector3d(0.04 * k, 0, 0);
    f.joints[k].axis = Vector3d::UnitY();
    f.links[k].from = Vector3d(0.04 * k, 0, 0);
    f.links[k].to = Vector3d(k < 2 ? 0.04 * (k + 1) : 0.1, 0, 0);
    f.links[k].radius = 0.006;
  }
  f.tip_F = Vector3d(0.1, 0, 0);
  f.tip_radius = 0.008;
  f.initial_joints = JointVector::Zero(3);
  f.ik_start = JointVector::Zero(3);
  return f;
}

// A slab whose top face is at z = top, wide enough under the whole finger.
ObjectModel slab(double top) {
  ObjectModel o;
  o.shape = ShapeKind::kBox;
  o.size = Vector3d(0.4, 0.4, 0.02);
  o.position_W = Vector3d(0.05, 0, top - 0.01);
  return o;
}

LinkClearance gap_at(const FingerModel& f, const JointVector& q, const ObjectModel& o) {
  return link_clearance(FingerKinematics(f), q, ObjectGeometry(o), o.position_W,
                        Matrix3d::Identity());
}

TEST(LinkClearance, CapsuleLinksOverASlabAreTheirHeightLessTheirRadius) {
  const FingerModel f = flat_finger();
  const LinkClearance c = gap_at(f, f.initial_joints, slab(-0.02));
  EXPECT_NEAR(c.gap, 0.02 - 0.006, 1e-15);
  EXPECT_LT((c.away_W - Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_GE(c.link, 0);
  // Overlapping: negative.
  EXPECT_NEAR(gap_at(f, f.initial_joints, slab(-0.004)).gap, -0.002, 1e-15);
}

// The last link's end at the tip's centre, 6 mm across inside the tip's 8 mm, is the
// tip's: over a small block under the tip, the last link standing up from it, the gap is
// its first sphere outside the tip's (7.5 mm up: the samples run 3 cm in four steps), not
// the end sphere's 2 mm less than the tip's own.
TEST(LinkClearance, WhatLiesInsideTheFingertipIsLeftOut) {
  FingerModel f = flat_finger();
  f.links[2].from = Vector3d(0.1, 0, 0.03);
  ObjectModel block = slab(-0.009);
  block.size = Vector3d(0.01, 0.01, 0.02);
  block.position_W.x() = 0.1;
  const LinkClearance c = gap_at(f, f.initial_joints, block);
  EXPECT_NEAR(c.gap, 0.0075 + 0.009 - 0.006, 1e-12);
  EXPECT_EQ(c.link, 2);
}

// A cylinder tilted 45 degrees: its lowest point is on its rim, r cos 45 below its end's
// centre. Spheres along its axis would put it r below.
TEST(LinkClearance, ATiltedCylindersRimIsItsLowestPoint) {
  FingerModel f = flat_finger();
  LinkShape cylinder;
  cylinder.kind = ShapeKind::kCylinder;
  cylinder.size = Vector3d(0.006, 0.02, 0);
  cylinder.position_F = Vector3d(0.05, 0, 0);
  cylinder.rpy = Vector3d(0, M_PI / 4, 0);
  f.links[1].shapes = {cylinder};
  f.links[0].radius = f.links[2].radius = 1e-4;  // the others out of the way
  f.links[0].to = f.links[0].from;
  const double r = 0.006, half = 0.01, top = -0.02;
  const double lowest = -half * std::cos(M_PI / 4) - r * std::cos(M_PI / 4);
  const double sag = r * (1 - std::cos(M_PI / kRimSamples));  // between rim samples
  const LinkClearance c = gap_at(f, f.initial_joints, slab(top));
  EXPECT_EQ(c.link, 1);
  EXPECT_GE(c.gap, lowest - top - 1e-12);
  EXPECT_LE(c.gap, lowest - top + sag);
}

// J_link^T away is the gradient of the gap: a small joint step changes the gap by it.
TEST(LinkClearance, AwayIsTheGapsGradientThroughTheLinksJacobian) {
  const FingerModel f = flat_finger();
  const FingerKinematics kin(f);
  ObjectModel ball;
  ball.shape = ShapeKind::kSphere;
  ball.radius = 0.02;
  ball.position_W = Vector3d(0.07, 0.01, -0.035);
  JointVector q(3);
  q << 0.2, 0.3, -0.25;
  const ObjectGeometry g(ball);
  const LinkClearance c = link_clearance(kin, q, g, ball.position_W, Matrix3d::Identity());
  ASSERT_GE(c.link, 0);
  const JointVector grad = kin.jacobian_at(q, c.point_W, c.link).transpose() * c.away_W;
  const double h = 1e-7;
  for (int j = 0; j < 3; ++j) {
    JointVector dq = q;
    dq(j) += h;
    const double moved = link_clearance(kin, dq, g, ball.position_W, Matrix3d::Identity()).gap;
    EXPECT_NEAR((moved - c.gap) / h, grad(j), 1e-5) << j;
  }
  EXPECT_GT(grad.norm(), 1e-3);
}

}  // namespace
}  // namespace handsim::model
