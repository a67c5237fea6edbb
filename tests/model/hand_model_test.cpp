// Which link shapes the fingertip stands for (within_tip()): each kind of shape just
// inside the tip's sphere and just outside it.
#include "handsim/model/hand_model.h"

#include <cmath>

#include <gtest/gtest.h>

namespace handsim::model {
namespace {

FingerModel finger_with_tip() {
  FingerModel f;
  f.tip_F = Eigen::Vector3d(0.1, 0, 0);
  f.tip_radius = 0.008;
  return f;
}

LinkShape shape(ShapeKind kind, Eigen::Vector3d size, Eigen::Vector3d at,
                Eigen::Vector3d rpy = Eigen::Vector3d::Zero()) {
  LinkShape s;
  s.kind = kind;
  s.size = size;
  s.position_F = at;
  s.rpy = rpy;
  return s;
}

TEST(WithinTip, ASphereAtTheTipOfItsSizeOrLessIsTheTips) {
  const FingerModel f = finger_with_tip();
  const Eigen::Vector3d tip = f.tip_F;
  EXPECT_TRUE(within_tip(f, shape(ShapeKind::kSphere, {0.008, 0, 0}, tip)));
  EXPECT_TRUE(
      within_tip(f, shape(ShapeKind::kSphere, {0.005, 0, 0}, tip + Eigen::Vector3d(0.003, 0, 0))));
  EXPECT_FALSE(
      within_tip(f, shape(ShapeKind::kSphere, {0.005, 0, 0}, tip + Eigen::Vector3d(0.0031, 0, 0))));
  EXPECT_FALSE(within_tip(f, shape(ShapeKind::kSphere, {0.0081, 0, 0}, tip)));
}

// A cylinder of radius r and length 2h centred on the tip reaches sqrt(h^2 + r^2); turned
// about x, its axis is along -y.
TEST(WithinTip, ACylinderACapsuleABoxAndAMeshBySeeingTheirFarthestPoints) {
  const FingerModel f = finger_with_tip();
  const Eigen::Vector3d tip = f.tip_F;
  const double r = 0.005, h = std::sqrt(0.008 * 0.008 - r * r);
  EXPECT_TRUE(within_tip(f, shape(ShapeKind::kCylinder, {r, 2 * h - 1e-6, 0}, tip)));
  EXPECT_FALSE(within_tip(f, shape(ShapeKind::kCylinder, {r, 2 * h + 1e-5, 0}, tip)));
  const Eigen::Vector3d turned(M_PI / 2, 0, 0);
  EXPECT_TRUE(within_tip(f, shape(ShapeKind::kCylinder, {r, 2 * h - 1e-6, 0},
                                  tip + Eigen::Vector3d(0, 0, 0), turned)));
  // Off the tip's centre along the cylinder's axis, the far rim leaves the sphere.
  EXPECT_FALSE(within_tip(f, shape(ShapeKind::kCylinder, {r, 2 * h - 1e-6, 0},
                                   tip + Eigen::Vector3d(0, 1e-4, 0), turned)));
  // A capsule: its caps' centres 3 mm either side, radius 5 mm: 8 mm.
  EXPECT_TRUE(within_tip(f, shape(ShapeKind::kCapsule, {0.005, 0.006, 0}, tip)));
  EXPECT_FALSE(within_tip(f, shape(ShapeKind::kCapsule, {0.005, 0.0062, 0}, tip)));
  // A cube of edge e reaches e sqrt(3) / 2.
  const double e = 2 * 0.008 / std::sqrt(3.0);
  EXPECT_TRUE(within_tip(f, shape(ShapeKind::kBox, Eigen::Vector3d::Constant(e - 1e-6), tip)));
  EXPECT_FALSE(within_tip(f, shape(ShapeKind::kBox, Eigen::Vector3d::Constant(e + 1e-5), tip)));
  // A mesh by its vertices; one with none stands for nothing.
  LinkShape mesh = shape(ShapeKind::kMesh, Eigen::Vector3d::Zero(), tip);
  mesh.mesh.vertices = {{0.007, 0, 0}, {0, 0.007, 0}, {0, 0, 0.007}, {-0.004, -0.004, -0.004}};
  EXPECT_TRUE(within_tip(f, mesh));
  mesh.mesh.vertices.push_back({0.0081, 0, 0});
  EXPECT_FALSE(within_tip(f, mesh));
  mesh.mesh.vertices.clear();
  EXPECT_FALSE(within_tip(f, mesh));
}

}  // namespace
}  // namespace handsim::model
