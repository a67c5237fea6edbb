// The grasp controller in process, on sensor readings made up for the test (no ODE, no
// scene file): the paper's hand and box built in code (tests/support/paper_hand.h), the
// box where it starts, at rest, four fingertips on its side faces. After the
// squeeze ramp the desired forces must be the solver's: balancing the wrench the pose
// loop asks for (here gravity alone), inside the planning cones, and mapped to torques
// by the law the header states.
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "handsim/control/controller.h"
#include "paper_hand.h"

namespace handsim::control {
namespace {

struct Grasp {
  model::WorldModel world;
  ControlConfig control;
  model::Sensors sensors;

  explicit Grasp(bool redundant = false)
      : world(testing::paper_world(redundant)), control(testing::screwing_control(world)) {
    const model::ObjectModel& box = world.object;
    sensors.p_WO = box.position_W;
    const double hx = 0.5 * box.size.x(), hy = 0.5 * box.size.y();
    // Fingers 1-4 sit at +x, +y, -x and -y of the box.
    const Eigen::Vector3d offsets[4] = {{hx, 0, 0}, {0, hy, 0}, {-hx, 0, 0}, {0, -hy, 0}};
    for (int f = 0; f < 4; ++f) {
      model::FingerSensors fs;
      fs.q = world.fingers[f].initial_joints;
      fs.in_contact = true;
      fs.contact_steps = 10;
      fs.contact_point_W = box.position_W + offsets[f];
      fs.normal_W = -offsets[f].normalized();
      sensors.fingers.push_back(fs);
    }
  }
};

// A controller for g, with room in out for its four fingers' commands, and every tip off
// the box.
std::unique_ptr<Controller> controller_off_the_box(Grasp& g, ControlOutput& out) {
  out.fingers.resize(4);
  for (auto& f : g.sensors.fingers) f.in_contact = false;
  return make_controller(g.control, g.world);
}

TEST(GraspController, AfterTheSqueezeRampTheForcesBalanceTheWeightInsideTheCones) {
  Grasp g;
  ASSERT_EQ(g.control.controller, ControllerKind::kGrasp);
  const auto controller = make_controller(g.control, g.world);
  ControlOutput out;
  out.fingers.resize(4);
  controller->on_event({0.5, Event::kGrasp, -1});
  controller->update(0.5, g.sensors, out);  // contact made in this period
  const GraspConfig& cfg = g.control.grasp;
  const double t = 0.5 + cfg.squeeze_ramp + 0.05;
  // The measured forces equal the desired ones, so the force feedback adds nothing.
  for (int f = 0; f < 4; ++f) g.sensors.fingers[f].force_W = out.fingers[f].desired_force_W;
  controller->update(t, g.sensors, out);
  for (int f = 0; f < 4; ++f) g.sensors.fingers[f].force_W = out.fingers[f].desired_force_W;
  controller->update(t + g.control.period, g.sensors, out);
  EXPECT_EQ(out.solve_status, SolveWord{gfo::SolveStatus::kConverged});
  EXPECT_EQ(out.phase, Phase::kGrasp);

  const double m = g.world.object.mass, gravity = g.world.physics.gravity;
  const double mu = cfg.friction_margin * g.world.object.friction;
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  for (int f = 0; f < 4; ++f) {
    const FingerCommand& c = out.fingers[f];
    const model::FingerSensors& fs = g.sensors.fingers[f];
    ASSERT_TRUE(c.has_desired_force) << "finger " << f + 1;
    const Eigen::Vector3d F = c.desired_force_W;
    force += F;
    moment += (fs.contact_point_W - g.sensors.p_WO).cross(F);
    const double fn = F.dot(fs.normal_W);
    EXPECT_GT(fn, 0) << "finger " << f + 1 << " pulls";
    EXPECT_LE((F - fn * fs.normal_W).norm(), mu * fn * (1 + 1e-9)) << "finger " << f + 1;
    EXPECT_GT(c.sigma, 0);
    // tau = J_c^T (F_d + Kf (F_d - F_meas)) + g(q), here with F_meas = F_d.
    const model::FingerKinematics kin(g.world.fingers[f]);
    const Eigen::Vector3d expected = kin.jacobian_at(fs.q, fs.contact_point_W).transpose() * F +
                                     kin.gravity_torques(fs.q, gravity);
    EXPECT_LT((c.tau_ff - expected).norm(), 1e-12) << "finger " << f + 1;
    EXPECT_EQ(c.kp, 0);
  }
  EXPECT_LT((force - Eigen::Vector3d(0, 0, m * gravity)).norm(), 1e-9);
  EXPECT_LT(moment.norm(), 1e-9);
}

TEST(GraspController, ABrokenFingerRampsOutAndTheOthersCarryTheBox) {
  Grasp g;
  const auto controller = make_controller(g.control, g.world);
  ControlOutput out;
  out.fingers.resize(4);
  controller->on_event({0.5, Event::kGrasp, -1});
  controller->update(0.5, g.sensors, out);
  controller->update(0.7, g.sensors, out);
  const GraspConfig& cfg = g.control.grasp;
  controller->on_event({0.8, Event::kBreak, 0});
  const double after = 0.8 + cfg.break_ramp + 0.01;
  g.sensors.fingers[0].in_contact = false;  // the finger has let go
  controller->update(after, g.sensors, out);
  EXPECT_EQ(out.phase, Phase::kBroken);
  EXPECT_FALSE(out.fingers[0].has_desired_force);
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  for (int f = 1; f < 4; ++f) force += out.fingers[f].desired_force_W;
  EXPECT_EQ(out.solve_status, SolveWord{gfo::SolveStatus::kConverged});
  EXPECT_LT((force - Eigen::Vector3d(0, 0, g.world.object.mass * g.world.physics.gravity)).norm(),
            1e-9);
}

// Holds the first solve: grasp at 0.5 s, past the squeeze ramp at 0.7 s.
void grasp_and_solve(Controller& c, const model::Sensors& s, ControlOutput& out) {
  out.fingers.resize(4);
  c.on_event({0.5, Event::kGrasp, -1});
  c.update(0.5, s, out);
  c.update(0.7, s, out);
}

Eigen::Vector3d total_force(const ControlOutput& out) {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  for (const FingerCommand& c : out.fingers)
    if (c.has_desired_force) force += c.desired_force_W;
  return force;
}

TEST(GraspController, TwoFingersLeftIsALostGrasp) {
  Grasp g;
  const auto controller = make_controller(g.control, g.world);
  ControlOutput out;
  grasp_and_solve(*controller, g.sensors, out);
  ASSERT_FALSE(out.grasp_lost());
  controller->on_event({0.8, Event::kBreak, 0});
  controller->update(0.8, g.sensors, out);
  EXPECT_FALSE(out.grasp_lost()) << "three fingers still grasp";
  controller->on_event({0.9, Event::kBreak, 2});
  controller->update(0.9, g.sensors, out);
  EXPECT_TRUE(out.grasp_lost());
  EXPECT_EQ(out.phase, Phase::kLost);
  EXPECT_EQ(out.loss, LossReason::kFewGrasping);
}

// Tips that stop touching the box for five periods while grasping it (it slid out) lose
// the grasp, and every finger then holds still under position control.
TEST(GraspController, TipsThatNoLongerTouchLoseTheGraspAndTheFingersStop) {
  Grasp g;
  const auto controller = make_controller(g.control, g.world);
  ControlOutput out;
  grasp_and_solve(*controller, g.sensors, out);
  g.sensors.fingers[0].in_contact = g.sensors.fingers[1].in_contact = false;
  for (int k = 1; k <= 4; ++k) {
    controller->update(0.7 + 0.01 * k, g.sensors, out);
    EXPECT_FALSE(out.grasp_lost()) << "a contact may flicker, period " << k;
  }
  controller->update(0.75, g.sensors, out);
  ASSERT_TRUE(out.grasp_lost());
  EXPECT_EQ(out.loss, LossReason::kFewTouching);
  for (int f = 0; f < 4; ++f) {
    const FingerCommand& c = out.fingers[f];
    EXPECT_FALSE(c.has_desired_force) << "finger " << f + 1;
    EXPECT_GT(c.kp, 0) << "finger " << f + 1;
    EXPECT_EQ(c.q_ref, g.sensors.fingers[f].q) << "finger " << f + 1;
  }
}

// sigma_exact: a period the sigma method does not converge in (here a budget of one
// evaluation) gets the exact solver's forces: they balance the weight, keep every
// normal force at least min_normal_force and stay inside the planning cones. The sigma
// method alone holds the last forces instead.
TEST(GraspController, WhereTheSigmaMethodFailsTheExactSolverGivesTheForces) {
  for (const SolverPolicy policy : {SolverPolicy::kSigmaExact, SolverPolicy::kSigma}) {
    SCOPED_TRACE(to_string(policy));
    Grasp g;
    g.control.grasp.max_iterations = 1;
    g.control.grasp.solver = policy;
    g.control.grasp.min_normal_force = 1.0;  // above what the weight alone needs
    const auto controller = make_controller(g.control, g.world);
    ControlOutput out;
    grasp_and_solve(*controller, g.sensors, out);
    if (policy == SolverPolicy::kSigma) {
      EXPECT_EQ(out.forces_from, ForcesFrom::kNone);
      EXPECT_EQ(out.solve_status, SolveWord{gfo::SolveStatus::kNotConverged});
      EXPECT_FALSE(out.grasp_lost()) << "not converging is not infeasible";
      continue;
    }
    EXPECT_EQ(out.forces_from, ForcesFrom::kExact);
    EXPECT_GT(out.exact_iterations, 0);
    const double mu = g.control.grasp.friction_margin * g.world.object.friction;
    for (int f = 0; f < 4; ++f) {
      const Eigen::Vector3d F = out.fingers[f].desired_force_W;
      const Eigen::Vector3d n = g.sensors.fingers[f].normal_W;
      EXPECT_GE(F.dot(n), 1.0 * (1 - 1e-6)) << "finger " << f + 1;
      EXPECT_LE((F - F.dot(n) * n).norm(), mu * F.dot(n) * (1 + 1e-6)) << "finger " << f + 1;
    }
    const Eigen::Vector3d weight(0, 0, g.world.object.mass * g.world.physics.gravity);
    EXPECT_LT((total_force(out) - weight).norm(), 1e-6);
    // For the next periods the exact solver serves the same contacts directly.
    controller->update(0.71, g.sensors, out);
    EXPECT_EQ(out.forces_from, ForcesFrom::kExact);
    EXPECT_EQ(out.iterations, 0);
  }
}

// Three fingertips left, all on one face: no friction can hold the box. The sigma method
// does not converge, the exact solver proves it infeasible, and the grasp is lost.
TEST(GraspController, AnInfeasibleGraspIsLostOnTheExactSolversWord) {
  Grasp g;
  const auto controller = make_controller(g.control, g.world);
  ControlOutput out;
  grasp_and_solve(*controller, g.sensors, out);
  controller->on_event({0.8, Event::kBreak, 3});
  const Eigen::Vector3d face = g.sensors.p_WO + Eigen::Vector3d(-0.015, 0, 0);
  const Eigen::Vector3d at[3] = {{0, 0.01, 0.01}, {0, -0.01, 0.01}, {0, 0, -0.02}};
  for (int f = 0; f < 3; ++f) {
    g.sensors.fingers[f].contact_point_W = face + at[f];
    g.sensors.fingers[f].normal_W = Eigen::Vector3d::UnitX();
  }
  g.sensors.fingers[3].in_contact = false;
  controller->update(0.8, g.sensors, out);
  EXPECT_TRUE(out.grasp_lost());
  EXPECT_EQ(out.forces_from, ForcesFrom::kNone);
  EXPECT_EQ(out.loss, LossReason::kInfeasible);
}

// The controller plans with control.model, not with the scene's object.
TEST(GraspController, TheForcesCarryTheModelsMassNotTheTruths) {
  Grasp g;
  g.control.model.mass = 2 * g.world.object.mass;
  const auto controller = make_controller(g.control, g.world);
  ControlOutput out;
  grasp_and_solve(*controller, g.sensors, out);
  ASSERT_EQ(out.forces_from, ForcesFrom::kSigma);
  const Eigen::Vector3d weight(0, 0, g.control.model.mass * g.world.physics.gravity);
  EXPECT_LT((total_force(out) - weight).norm(), 1e-9);
}

// Before the grasp the pre-grasp points follow the sensed box, not the file's pose.
TEST(GraspController, ThePreGraspPointsFollowTheSensedBox) {
  Grasp g;
  ControlOutput out;
  const auto controller = controller_off_the_box(g, out);
  const double done = g.control.grasp.approach_duration + 0.1;  // the approach line ended
  controller->update(0.0, g.sensors, out);
  controller->update(done, g.sensors, out);
  const model::FingerKinematics kin(g.world.fingers[0]);
  const Eigen::Vector3d before = kin.tip_W(out.fingers[0].q_ref);
  g.sensors.p_WO += Eigen::Vector3d(0, 0.01, 0);
  controller->update(done + 0.01, g.sensors, out);
  const Eigen::Vector3d after = kin.tip_W(out.fingers[0].q_ref);
  EXPECT_LT((after - before - Eigen::Vector3d(0, 0.01, 0)).norm(), 1e-5);
}

// On its way to the pre-grasp point a fingertip's target runs along the straight line
// from where it started, at the minimum-jerk blend's place and speed: halfway through the
// approach it is at the line's middle, moving at 15/8 of the line's mean speed.
TEST(GraspController, TheApproachRunsAlongAStraightLine) {
  Grasp g;
  ControlOutput out;
  const auto controller = controller_off_the_box(g, out);
  const double duration = g.control.grasp.approach_duration;
  controller->update(0.0, g.sensors, out);
  controller->update(0.5 * duration, g.sensors, out);
  std::vector<model::JointVector> middle_q, middle_qd;
  for (const FingerCommand& c : out.fingers) {
    middle_q.push_back(c.q_ref);
    middle_qd.push_back(c.qd_ref);
  }
  controller->update(duration, g.sensors, out);
  for (int f = 0; f < 4; ++f) {
    const model::FingerKinematics kin(g.world.fingers[f]);
    const Eigen::Vector3d from = kin.tip_W(g.world.fingers[f].initial_joints);
    const Eigen::Vector3d to = kin.tip_W(out.fingers[f].q_ref);
    ASSERT_GT((to - from).norm(), 0.005) << "finger " << f + 1 << " has no way to go";
    EXPECT_LT((kin.tip_W(middle_q[f]) - 0.5 * (from + to)).norm(), 1e-5) << "finger " << f + 1;
    const Eigen::Vector3d v = kin.tip_jacobian(middle_q[f]) * middle_qd[f];
    EXPECT_LT((v - 15.0 / 8 * (to - from) / duration).norm(), 1e-3 * v.norm())
        << "finger " << f + 1;
    EXPECT_TRUE(out.fingers[f].qd_ref.isZero()) << "finger " << f + 1 << " at the end";
  }
}

// Closing in, a fingertip is driven at close_speed along its face's inward normal, with
// gravity compensated and no push of its own: it meets the face moving along the normal.
TEST(GraspController, AClosingFingertipMovesAlongTheFaceNormal) {
  Grasp g;
  ControlOutput out;
  const auto controller = controller_off_the_box(g, out);
  controller->on_event({0.5, Event::kGrasp, -1});
  controller->update(0.5, g.sensors, out);
  const Eigen::Vector3d inward[4] = {-Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY(),
                                     Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};
  for (int f = 0; f < 4; ++f) {
    const model::FingerKinematics kin(g.world.fingers[f]);
    const model::FingerSensors& fs = g.sensors.fingers[f];
    const FingerCommand& c = out.fingers[f];
    const Eigen::Vector3d v = kin.tip_jacobian(fs.q) * c.qd_ref;
    EXPECT_LT((v - g.control.grasp.close_speed * inward[f]).norm(), 1e-4) << "finger " << f + 1;
    EXPECT_EQ(c.kp, 0);
    EXPECT_FALSE(c.has_desired_force);
    EXPECT_LT((c.tau_ff - kin.gravity_torques(fs.q, g.world.physics.gravity)).norm(), 1e-12);
  }
}

// A finger with more joints than the fingertip's three coordinates: its joint rates
// return it to its posture without moving the contact point (J qd_ref = 0 for an object at
// rest), so the servo's damping toward them pushes nothing at the contact, and the
// torques are J^T F + g(q) alone.
TEST(GraspController, ARedundantFingerReturnsToItsPostureWithoutPushingAtTheContact) {
  Grasp g(/*redundant=*/true);
  ASSERT_EQ(g.world.fingers[0].dof(), 4);
  for (auto& f : g.sensors.fingers) f.q(3) += 0.1;  // off the posture, in every finger
  const auto controller = make_controller(g.control, g.world);
  ControlOutput out;
  out.fingers.resize(4);
  controller->on_event({0.5, Event::kGrasp, -1});
  controller->update(0.5, g.sensors, out);
  controller->update(0.5 + g.control.grasp.squeeze_ramp + 0.05, g.sensors, out);
  ASSERT_EQ(out.solve_status, SolveWord{gfo::SolveStatus::kConverged});
  for (int f = 0; f < 4; ++f) {
    const model::FingerSensors& fs = g.sensors.fingers[f];
    const model::FingerKinematics kin(g.world.fingers[f]);
    const model::PointJacobian J = kin.jacobian_at(fs.q, fs.contact_point_W);
    const FingerCommand& c = out.fingers[f];
    ASSERT_EQ(c.qd_ref.size(), 4);
    EXPECT_GT(c.qd_ref.norm(), 0.1) << "finger " << f + 1 << ": no return to the posture";
    EXPECT_LT((J * c.qd_ref).norm(), 1e-12) << "finger " << f + 1;
    const model::JointVector rest = c.tau_ff - J.transpose() * c.desired_force_W -
                                    kin.gravity_torques(fs.q, g.world.physics.gravity);
    EXPECT_LT(rest.norm(), 1e-12) << "finger " << f + 1;
  }
}

}  // namespace
}  // namespace handsim::control
