#include "handsim/sim/world.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

#include "world_fixture.h"

namespace handsim::sim {
namespace {

using namespace handsim::model;

// The kinematic tests run on both ways of building joints 1 and 2: the shipped fingers'
// universal knuckle and two hinges.
class WorldKnuckle : public ::testing::TestWithParam<Knuckle> {};
INSTANTIATE_TEST_SUITE_P(Knuckles, WorldKnuckle,
                         ::testing::Values(Knuckle::kAuto, Knuckle::kHinges), [](const auto& info) {
                           return info.param == Knuckle::kAuto ? "Universal" : "Hinges";
                         });

TEST(World, ShippedFingersUseTheUniversalKnuckle) {
  for (const FingerModel& f : hand().fingers) EXPECT_TRUE(uses_universal_knuckle(f));
  for (const FingerModel& f : hand(Knuckle::kHinges).fingers)
    EXPECT_FALSE(uses_universal_knuckle(f));
  // Built without a word from ODE (an axis set in the wrong order makes it warn), for
  // every finger's yaw.
  for (const Knuckle k : {Knuckle::kAuto, Knuckle::kHinges}) {
    World w(hand(k));
    EXPECT_EQ(w.counters().ode_messages, 0);
  }
  FingerModel f = hand().fingers[0];
  f.joints[1].anchor.x() += 1e-3;  // joints 1 and 2 apart: link 1 is needed
  EXPECT_FALSE(universal_knuckle_fits(f));
  f = hand().fingers[0];
  f.joints[1].axis = Eigen::Vector3d(0, 1, 0.1).normalized();  // not perpendicular
  EXPECT_FALSE(universal_knuckle_fits(f));
  f = hand().fingers[0];
  f.links[0].to.x() = 0.01;  // link 1 has length
  EXPECT_FALSE(universal_knuckle_fits(f));
  WorldModel m = hand(Knuckle::kUniversal);
  m.fingers[2].links[0].to.x() = 0.01;
  EXPECT_THROW(World{m}, std::invalid_argument);
}

Eigen::Vector3d ode_tip(const World& w, int f) {
  return w.link_pose(f, w.model().fingers[f].dof() - 1) * w.model().fingers[f].tip_F;
}

// The ODE bodies are built from the same model as the kinematics: they must agree.
TEST_P(WorldKnuckle, BodiesMatchTheKinematicsAtTheInitialPose) {
  const WorldModel m = hand(GetParam());
  World w(m);
  for (int f = 0; f < 4; ++f)
    for (int k = 0; k < m.fingers[f].dof(); ++k) {
      const Eigen::Isometry3d a = w.link_pose(f, k);
      const Eigen::Isometry3d b = w.kinematics(f).link_pose(m.fingers[f].initial_joints, k);
      EXPECT_LT((a.matrix() - b.matrix()).norm(), 1e-12) << f << k;
    }
}

// Column j of the Jacobian against central differences of simulated bodies: worlds built
// at q0 +- delta e_j, fingertip read from ODE.
TEST_P(WorldKnuckle, TipJacobianMatchesFiniteDifferencesOfTheSimulatedBodies) {
  const WorldModel m = hand(GetParam());
  const double delta = 1e-6;  // rad: truncation ~delta^2, rounding ~1e-16/delta
  for (int f : {0, 2}) {
    const Eigen::Matrix3d J =
        FingerKinematics(m.fingers[f]).tip_jacobian(m.fingers[f].initial_joints);
    for (int j = 0; j < m.fingers[f].dof(); ++j) {
      WorldModel plus = m, minus = m;
      plus.fingers[f].initial_joints(j) += delta;
      minus.fingers[f].initial_joints(j) -= delta;
      const Eigen::Vector3d column =
          (ode_tip(World(plus), f) - ode_tip(World(minus), f)) / (2 * delta);
      EXPECT_LT((column - J.col(j)).norm(), 1e-7) << "finger " << f << " joint " << j;
    }
  }
}

// Joint angles read back from ODE's hinges (q0 + hinge angle, sign included) must give
// the fingertip that ODE's bodies have, after the finger has moved.
TEST_P(WorldKnuckle, JointAnglesReadBackMatchTheBodiesAfterMotion) {
  World w(hand(GetParam()));
  for (int step = 0; step < 200; ++step) {
    w.set_torques(0, Eigen::Vector3d(0.01, -0.02, 0.015));  // no gravity compensation: it moves
    ASSERT_EQ(w.step(), StepStatus::kOk) << w.divergence_message();
  }
  model::JointVector q, qd;
  w.joint_state(0, q, qd);
  EXPECT_GT((q - w.model().fingers[0].initial_joints).norm(), 0.05);  // it did move
  EXPECT_LT((w.kinematics(0).tip_W(q) - ode_tip(w, 0)).norm(), 1e-9);
}

TEST_P(WorldKnuckle, GravityCompensationHoldsAFingerStill) {
  World w(hand(GetParam()));
  for (int step = 0; step < 500; ++step) ASSERT_EQ(step_compensated(w), StepStatus::kOk);
  model::JointVector q, qd;
  w.joint_state(1, q, qd);
  // Pure feed-forward, no feedback: only the exactness of g(q) keeps it there.
  EXPECT_LT((q - w.model().fingers[1].initial_joints).norm(), 1e-9);
}

// Rates read back are the derivative of the angles read back (sign and axis order), and
// a torque on one joint alone, from rest, first turns that joint the same way.
TEST_P(WorldKnuckle, RatesAndTorquesActOnTheRightJointWithTheRightSign) {
  World w(hand(GetParam()));
  const double h = w.model().physics.time_step;
  for (int step = 0; step < 100; ++step) {
    w.set_torques(0, Eigen::Vector3d(0.004, -0.003, 0.002));
    ASSERT_EQ(w.step(), StepStatus::kOk);
  }
  model::JointVector q0, qd0, q1, qd1;
  w.joint_state(0, q0, qd0);
  ASSERT_EQ(w.step(), StepStatus::kOk);
  w.joint_state(0, q1, qd1);
  // ODE moves positions with the new velocity: (q1 - q0) / h is qd1, to the rotation
  // update's O(h |w|^2).
  EXPECT_GT(qd1.cwiseAbs().minCoeff(), 0.05);
  EXPECT_LT(((q1 - q0) / h - qd1).norm(), 1e-3 * qd1.norm()) << qd1.transpose();
  for (int k = 0; k < 3; ++k) {
    World still(hand(GetParam()));
    model::JointVector q, qd;
    still.joint_state(1, q, qd);
    model::JointVector tau = still.kinematics(1).gravity_torques(q, 9.81);
    tau(k) += 0.01;
    still.set_torques(1, tau);
    ASSERT_EQ(still.step(), StepStatus::kOk);
    still.joint_state(1, q, qd);
    EXPECT_GT(qd(k), 0) << "joint " << k + 1 << ": " << qd.transpose();
  }
}

// The two ways of building the knuckle are one mechanism. The same torques (gravity
// compensation plus a slow pattern, joints inside their limits) give the same motion:
// to 1e-3 of it with a massless link 1, and to 1% with the shipped one, whose own sphere
// inertia (2.6e-7 kg m^2) the universal joint also turns about joint 2.
TEST(World, UniversalKnuckleMovesLikeTwoHinges) {
  for (const double link1_mass : {1e-9, 0.01}) {
    SCOPED_TRACE(link1_mass);
    WorldModel mu = hand(Knuckle::kAuto), mh = hand(Knuckle::kHinges);
    mu.fingers[0].links[0].mass = mh.fingers[0].links[0].mass = link1_mass;
    World u(mu), h(mh);
    for (int step = 0; step < 200; ++step) {
      const Eigen::Vector3d pattern(0.003 * std::sin(0.02 * step), -0.004,
                                    0.002 * std::cos(0.03 * step));
      for (World* w : {&u, &h}) {
        model::JointVector q, qd;
        w->joint_state(0, q, qd);
        w->set_torques(0, w->kinematics(0).gravity_torques(q, 9.81) + pattern);
        ASSERT_EQ(w->step(), StepStatus::kOk);
      }
    }
    model::JointVector qu, qdu, qh, qdh;
    u.joint_state(0, qu, qdu);
    h.joint_state(0, qh, qdh);
    const double motion = (qh - mh.fingers[0].initial_joints).norm();
    EXPECT_GT(motion, 0.5);
    EXPECT_LT((qu - qh).norm(), (link1_mass < 1e-6 ? 1e-3 : 1e-2) * motion)
        << qu.transpose() << " / " << qh.transpose();
  }
}

TEST(World, TorquesAreClampedToTheLimits) {
  World w(hand());
  // A huge torque saturates at 0.5 N m and the world stays sane for a short while.
  w.set_torques(0, Eigen::Vector3d(0, 1e6, 0));
  EXPECT_EQ(w.step(), StepStatus::kOk);
}

TEST(World, NonFiniteTorqueIsReportedAsDivergence) {
  World w(hand());
  w.set_torques(2, Eigen::Vector3d(0, std::numeric_limits<double>::quiet_NaN(), 0));
  StepStatus s = StepStatus::kOk;
  for (int i = 0; i < 5 && s == StepStatus::kOk; ++i) s = w.step();
  EXPECT_EQ(s, StepStatus::kDiverged);
  EXPECT_NE(w.divergence_message().find("finger 3"), std::string::npos) << w.divergence_message();
}

TEST(World, SensorsAverageTheSupportForceOverThePeriod) {
  World w(hand());
  for (int p = 0; p < 50; ++p) {
    w.begin_period();
    for (int k = 0; k < 10; ++k) ASSERT_EQ(step_compensated(w), StepStatus::kOk);
  }
  const Sensors& s = w.sensors();
  // The box has settled after 0.5 s: the support carries its weight (0.1 kg).
  EXPECT_NEAR(s.support_force_W.z(), 0.1 * 9.81, 0.01 * 0.981);
  for (const auto& f : s.fingers) EXPECT_FALSE(f.in_contact);
}

// Finger 1 of the shipped hand rebuilt with n joints (the others removed): joint 1 about z
// and joint 2 about y at the knuckle, the rest about y, spread along x between 4 and 8 cm;
// links of `mass` each, the last ending 8 mm before the tip's centre at 10 cm. Bent a
// little at every joint, passing through the box and the support.
WorldModel finger_of(int n, double mass = 0.015) {
  WorldModel m = hand();
  m.fingers.resize(1);
  m.collisions.exclude = {{"f1", "object"}, {"f1", "support"}};
  FingerModel& f = m.fingers[0];
  f.joints.assign(n, JointModel{});
  f.links.assign(n, LinkModel{});
  f.initial_joints = JointVector::Zero(n);
  for (int k = 0; k < n; ++k) {
    JointModel& j = f.joints[k];
    j.axis = k == 0 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY();
    j.anchor = Eigen::Vector3d(k < 2 ? 0.0 : 0.04 + 0.04 * (k - 2) / std::max(1, n - 3), 0, 0);
    j.lower = -1.5;
    j.upper = 1.5;
    f.initial_joints(k) = k == 0 ? 0.1 : 0.25;
  }
  for (int k = 0; k < n; ++k) {
    LinkModel& l = f.links[k];
    l.from = f.joints[k].anchor;
    l.to = k + 1 < n ? f.joints[k + 1].anchor : Eigen::Vector3d(0.092, 0, 0);
    l.mass = mass;
  }
  f.tip_F = Eigen::Vector3d(0.1, 0, 0);
  f.knuckle = Knuckle::kAuto;
  return m;
}

// Chains of 1 to 6 joints: ODE's bodies where the kinematics puts them, the Jacobian equal
// to finite differences of the simulated bodies, gravity compensation holding them still.
TEST(World, FingersOfOneToSixJoints) {
  for (int n = 1; n <= kMaxJointsPerFinger; ++n) {
    SCOPED_TRACE(n);
    const WorldModel m = finger_of(n);
    const FingerModel& f = m.fingers[0];
    World w(m);
    EXPECT_EQ(w.counters().ode_messages, 0);
    for (int k = 0; k < n; ++k)
      EXPECT_LT(
          (w.link_pose(0, k).matrix() - w.kinematics(0).link_pose(f.initial_joints, k).matrix())
              .norm(),
          1e-12);
    const PointJacobian J = FingerKinematics(f).tip_jacobian(f.initial_joints);
    ASSERT_EQ(J.cols(), n);
    const double delta = 1e-6;
    for (int j = 0; j < n; ++j) {
      WorldModel plus = m, minus = m;
      plus.fingers[0].initial_joints(j) += delta;
      minus.fingers[0].initial_joints(j) -= delta;
      const Eigen::Vector3d column =
          (ode_tip(World(plus), 0) - ode_tip(World(minus), 0)) / (2 * delta);
      EXPECT_LT((column - J.col(j)).norm(), 1e-7) << "joint " << j;
    }
    for (int step = 0; step < 500; ++step) {
      JointVector q, qd;
      w.joint_state(0, q, qd);
      w.set_torques(0, w.kinematics(0).gravity_torques(q, m.physics.gravity));
      ASSERT_EQ(w.step(), StepStatus::kOk);
    }
    JointVector q, qd;
    w.joint_state(0, q, qd);
    ASSERT_EQ(q.size(), n);
    EXPECT_LT((q - f.initial_joints).norm(), 1e-9);
  }
}

// The finger servo's PD is solved within the step: it holds a chain of light links that
// the same PD applied as torques computed before each step (explicitly) throws off.
TEST(World, TheServoHoldsLightLinksThatAnExplicitPdThrowsOff) {
  const WorldModel m = finger_of(6, 0.002);
  const double kp = 0.5, kd = 0.005;  // the scenes' joint gains
  const JointVector q_ref = m.fingers[0].initial_joints, zero = JointVector::Zero(6);
  World implicit(m), explicit_pd(m);
  bool explicit_diverged = false;
  for (int step = 0; step < 1000; ++step) {
    JointVector q, qd;
    implicit.joint_state(0, q, qd);
    implicit.set_servo(0, implicit.kinematics(0).gravity_torques(q, m.physics.gravity), q_ref, zero,
                       kp, kd);
    ASSERT_EQ(implicit.step(), StepStatus::kOk) << implicit.divergence_message();
    if (explicit_diverged) continue;
    explicit_pd.joint_state(0, q, qd);
    explicit_pd.set_torques(0, explicit_pd.kinematics(0).gravity_torques(q, m.physics.gravity) +
                                   kp * (q_ref - q) - kd * qd);
    explicit_diverged = explicit_pd.step() == StepStatus::kDiverged;
  }
  EXPECT_TRUE(explicit_diverged);
  JointVector q, qd;
  implicit.joint_state(0, q, qd);
  EXPECT_LT((q - q_ref).norm(), 1e-6);
  EXPECT_LT(qd.norm(), 1e-6);
}

// Links made of shapes with their own mass properties (as a URDF gives them): a box and
// a cylinder along x. Gravity compensation from the kinematics holds the finger still,
// which it does only if the world's bodies have the mass and centre of mass the
// kinematics uses; the link's geoms are where the kinematics puts them.
TEST(World, LinksOfShapesWithTheirOwnInertia) {
  WorldModel m = hand();
  for (FingerModel& f : m.fingers) {
    LinkModel& box = f.links[1];
    box.shapes = {{ShapeKind::kBox, Eigen::Vector3d(0.05, 0.012, 0.012),
                   Eigen::Vector3d(0.025, 0, 0), Eigen::Vector3d::Zero()}};
    box.com = Eigen::Vector3d(0.02, 0, 0.001);  // off the box's centre: a given one
    box.inertia = Eigen::Vector3d(4.8e-7, 4.4e-6, 4.4e-6).asDiagonal();
    LinkModel& cylinder = f.links[2];
    cylinder.shapes = {{ShapeKind::kCylinder, Eigen::Vector3d(0.006, 0.042, 0),
                        Eigen::Vector3d(0.071, 0, 0), Eigen::Vector3d(0, M_PI / 2, 0)}};
    cylinder.com = Eigen::Vector3d(0.071, 0, 0);
    cylinder.inertia = Eigen::Vector3d(2.7e-7, 2.34e-6, 2.34e-6).asDiagonal();
  }
  // Finger 2's distal part is a convex mesh instead (a tetrahedron along the link).
  LinkShape& tetra = m.fingers[1].links[2].shapes[0];
  tetra.kind = ShapeKind::kMesh;
  tetra.rpy.setZero();
  tetra.mesh.vertices = {
      {-0.02, -0.006, -0.006}, {0.02, 0, 0}, {-0.02, 0.006, -0.006}, {-0.02, 0, 0.006}};
  tetra.mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  ASSERT_EQ(mesh_problem(tetra.mesh), "");
  World w(m);
  EXPECT_EQ(w.counters().ode_messages, 0);
  for (int step = 0; step < 500; ++step) ASSERT_EQ(step_compensated(w), StepStatus::kOk);
  for (int f = 0; f < 4; ++f) {
    JointVector q, qd;
    w.joint_state(f, q, qd);
    EXPECT_LT((q - m.fingers[f].initial_joints).norm(), 1e-9) << "finger " << f + 1;
  }
  // Moving the given centre of mass without telling the kinematics makes it drift.
  WorldModel off = m;
  off.fingers[0].links[1].com.x() += 0.01;
  World w_off(off);
  for (int step = 0; step < 500; ++step) {
    JointVector q, qd;
    w_off.joint_state(0, q, qd);
    w_off.set_torques(0, FingerKinematics(m.fingers[0]).gravity_torques(q, 9.81));
    ASSERT_EQ(w_off.step(), StepStatus::kOk);
  }
  JointVector q, qd;
  w_off.joint_state(0, q, qd);
  EXPECT_GT((q - m.fingers[0].initial_joints).norm(), 1e-3);
}

// Every shape stands on the support still and upright, its weight on the support, its
// lowest point a spring's sink below the support's top. ODE gives a cylinder's rim contacts
// in an order of its own; the world keeps a spread subset of them, or it would rock.
TEST(World, EveryShapeRestsOnTheSupport) {
  for (const char* scene : {"box_on_table.yaml", "cylinder.yaml", "capsule.yaml", "cup.yaml"}) {
    for (const ShapeKind kind : {ShapeKind::kBox, ShapeKind::kSphere}) {
      WorldModel m = testing::load_scene(scene).world;
      if (kind == ShapeKind::kSphere) {
        if (m.object.shape != ShapeKind::kBox) continue;
        m.object.shape = ShapeKind::kSphere;
        m.object.radius = 0.02;
        m.object.position_W.z() = 0.037;
      }
      SCOPED_TRACE(std::string(scene) + " " + kShapeNames[static_cast<int>(m.object.shape)]);
      World w(m);
      for (int p = 0; p < 50; ++p) {
        w.begin_period();
        for (int k = 0; k < 10; ++k) ASSERT_EQ(step_compensated(w), StepStatus::kOk);
      }
      const Sensors& s = w.sensors();
      const ObjectModel& o = m.object;
      EXPECT_NEAR(s.support_force_W.z(), o.mass * 9.81, 1e-3 * o.mass * 9.81);
      EXPECT_LT(s.v_WO.norm(), 1e-5);
      EXPECT_LT(s.w_WO.norm(), 1e-4);
      EXPECT_LT(Eigen::AngleAxisd(s.q_WO).angle(), 1e-6) << "it tilted";
      double below = 0;  // from the centre of mass to the lowest point
      switch (o.shape) {
        case ShapeKind::kBox:
          below = 0.5 * o.size.z();
          break;
        case ShapeKind::kCylinder:
          below = 0.5 * o.length;
          break;
        case ShapeKind::kSphere:
          below = o.radius;
          break;
        case ShapeKind::kCapsule:
          below = 0.5 * o.length + o.radius;
          break;
        case ShapeKind::kMesh:
          for (const Eigen::Vector3d& v : w.object_geometry().mesh_vertices_O())
            below = std::max(below, -v.z());
          break;
      }
      const double top = m.support.position_W.z() + 0.5 * m.support.size.z();
      const double sink = top - (s.p_WO.z() - below);
      EXPECT_GT(sink, 0);
      EXPECT_LT(sink, 1e-3);
      EXPECT_EQ(w.counters().ode_messages, 0);
    }
  }
}

// A contact is a spring: a 2 kg box settles on its four corners at depth
// (m g / 4) / kp + surface layer, and stays. ODE's correcting-velocity cap also caps that
// spring's force, at v (h kp + kd) per contact. The old default of 0.1 m/s allowed 2.2 N,
// and the box sank through the support; the world counts the steps where the cap cut.
TEST(World, ContactsCarryLoadsAsSpringsAndReportTheCap) {
  for (const double cap : {1.0, 0.1}) {
    SCOPED_TRACE(cap);
    WorldModel m = hand();
    m.object.mass = 2.0;
    m.physics.max_correcting_velocity = cap;
    World w(m);
    for (int p = 0; p < 50; ++p) {
      w.begin_period();
      for (int k = 0; k < 10; ++k) ASSERT_EQ(step_compensated(w), StepStatus::kOk);
    }
    const Sensors& s = w.sensors();
    const double top = m.support.position_W.z() + 0.5 * m.support.size.z();
    const double sink = top + 0.5 * m.object.size.z() - s.p_WO.z();
    const double spring = 2.0 * 9.81 / 4 / m.physics.contact_stiffness + m.physics.surface_layer;
    if (cap == 1.0) {
      EXPECT_NEAR(sink, spring, 2e-5);
      EXPECT_LT(s.v_WO.norm(), 1e-5);
      EXPECT_NEAR(s.support_force_W.z(), 2.0 * 9.81, 1e-3);
      EXPECT_EQ(w.counters().capped_contacts, 0);
    } else {
      EXPECT_GT(sink, 10 * spring);
      EXPECT_GT(w.counters().capped_contacts, 0);
    }
  }
}

}  // namespace
}  // namespace handsim::sim
