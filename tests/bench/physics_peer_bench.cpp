// The physics step of handsim's ODE world against MuJoCo's on the same model and in the
// same state: the screwing scene at 0.75 s, the four fingertips squeezing the box on its
// support (8 contacts in each: 4 tips, 4 corners), every finger's command held. Every
// round starts both from that state again (ODE by replaying the scene to it, MuJoCo by
// copying it), so that each times the same steps.
//
//   physics_peer_bench [--rounds N] [--steps K] [--set KEY=VALUE]... [--mjcf]
//                      (defaults: 7 rounds of 50 steps)
//
// The MJCF is made from the scene's own description (the same joints, links, masses,
// contact spring and friction; only the object collides, as in the ODE world); --mjcf
// prints it. Each round steps ODE K steps, then MuJoCo K steps, each under the same finger
// servo law (feed-forward torques plus PD, clamped to the torque limits), and prints the
// time per step of each and their ratio; the ratio's minimum and median over the rounds
// close the output. --set overrides the scene as `handsim run` does (for example
// physics.stepper=quickstep).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>
#include <Eigen/Geometry>

#include "handsim/control/controller.h"
#include "handsim/scenario/scene_file.h"
#include "handsim/sim/world.h"
#include "scene_fixture.h"

namespace {

using handsim::control::FingerCommand;
using handsim::model::WorldModel;
using Clock = std::chrono::steady_clock;

std::string v3(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(17);
  s << v.x() << " " << v.y() << " " << v.z();
  return s.str();
}

// The scene as MJCF. Bodies nest link by link at the finger frame's zero configuration, so
// that qpos is the finger model's joint angles. Collision bits: the object meets the
// support, the fingertips and the links; nothing else meets anything.
std::string mjcf(const WorldModel& w) {
  if (w.object.shape != handsim::model::ShapeKind::kBox)
    throw std::invalid_argument("the peer benchmark writes MJCF for a box object only");
  const auto& ph = w.physics;
  const std::string solref =
      "-" + std::to_string(ph.contact_stiffness) + " -" + std::to_string(ph.contact_damping);
  std::ostringstream x;
  x.precision(17);
  x << "<mujoco model='handsim_screwing'>\n"
    << "  <compiler angle='radian' inertiafromgeom='true'/>\n"
    << "  <option timestep='" << ph.time_step << "' gravity='0 0 " << -ph.gravity
    << "' integrator='Euler'/>\n"
    << "  <default><geom contype='0' conaffinity='0' solref='" << solref << "'/></default>\n"
    << "  <worldbody>\n"
    << "    <geom name='support' type='box' pos='" << v3(w.support.position_W) << "' size='"
    << v3(0.5 * w.support.size) << "' contype='1' conaffinity='0' friction='" << w.support.friction
    << " 0.005 0.0001'/>\n"
    << "    <body name='object' pos='" << v3(w.object.position_W) << "'>\n"
    << "      <freejoint name='object'/>\n"
    << "      <geom type='box' size='" << v3(0.5 * w.object.size) << "' mass='" << w.object.mass
    << "' contype='1' conaffinity='3' friction='" << w.object.friction << " 0.005 0.0001'/>\n"
    << "    </body>\n";
  for (const auto& f : w.fingers) {
    x << "    <body name='" << f.name << "' pos='" << v3(f.base_W) << "' euler='0 0 " << f.yaw
      << "'>\n";
    for (int k = 0; k < f.dof(); ++k) {
      const auto& j = f.joints[k];
      const auto& l = f.links[k];
      x << std::string(6 + 2 * k, ' ') << "<body>\n"
        << std::string(8 + 2 * k, ' ') << "<joint name='" << f.name << "_q" << k + 1
        << "' type='hinge' pos='" << v3(j.anchor) << "' axis='" << v3(j.axis) << "' range='"
        << j.lower << " " << j.upper << "' limited='true'/>\n";
      if ((l.to - l.from).norm() < 1e-9)
        x << std::string(8 + 2 * k, ' ') << "<geom type='sphere' pos='" << v3(l.from) << "' size='"
          << l.radius << "' mass='" << l.mass << "' contype='2'/>\n";
      else
        x << std::string(8 + 2 * k, ' ') << "<geom type='capsule' fromto='" << v3(l.from) << " "
          << v3(l.to) << "' size='" << l.radius << "' mass='" << l.mass << "' contype='2'/>\n";
    }
    x << std::string(12, ' ') << "<geom type='sphere' pos='" << v3(f.tip_F) << "' size='"
      << f.tip_radius << "' mass='" << f.tip_mass << "' contype='2' friction='" << w.object.friction
      << " 0.005 0.0001'/>\n";
    for (int k = f.dof() - 1; k >= 0; --k) x << std::string(6 + 2 * k, ' ') << "</body>\n";
    x << "    </body>\n";
  }
  x << "  </worldbody>\n</mujoco>\n";
  return x.str();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 7, steps = 50;
  bool print_mjcf = false;
  std::vector<std::string> overrides;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rounds" && i + 1 < argc) {
      rounds = std::atoi(argv[++i]);
    } else if (a == "--steps" && i + 1 < argc) {
      steps = std::atoi(argv[++i]);
    } else if (a == "--set" && i + 1 < argc) {
      overrides.push_back(argv[++i]);
    } else if (a == "--mjcf") {
      print_mjcf = true;
    } else {
      std::fprintf(stderr,
                   "usage: physics_peer_bench [--rounds N] [--steps K] [--set K=V]... [--mjcf]\n");
      return 2;
    }
  }
  if (rounds < 1 || steps < 1) return 2;
  const handsim::scenario::Scenario sc = handsim::scenario::load_scenario(
      std::string(HANDSIM_SOURCE_DIR) + "/scenes/screwing.yaml", overrides);
  const WorldModel& model = sc.world;
  const std::string xml = mjcf(model);
  if (print_mjcf) {
    std::fputs(xml.c_str(), stdout);
    return 0;
  }

  // ODE to 0.75 s under the scene's controller and timeline: grasped, not yet lifted.
  const int n = static_cast<int>(model.fingers.size());
  std::vector<FingerCommand> held;
  auto replay = [&]() {
    auto ode = std::make_unique<handsim::sim::World>(model);
    handsim::control::ControlOutput out;
    handsim::testing::step_scene_to(sc, *ode, out, 0.75);
    held = out.fingers;
    return ode;
  };
  std::unique_ptr<handsim::sim::World> ode_start = replay();
  handsim::sim::World& ode0 = *ode_start;

  // MuJoCo in the same state.
  const std::string path = "/tmp/handsim_peer_" + std::to_string(getpid()) + ".xml";
  std::ofstream(path) << xml;
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
  std::remove(path.c_str());
  if (m == nullptr) {
    std::fprintf(stderr, "MuJoCo: %s\n", error);
    return 1;
  }
  mjData* d = mj_makeData(m);
  const handsim::model::Sensors& s = ode0.sensors();
  const int obj = mj_name2id(m, mjOBJ_JOINT, "object");
  mjtNum* qo = d->qpos + m->jnt_qposadr[obj];
  const Eigen::Vector3d p = s.p_WO;
  qo[0] = p.x(), qo[1] = p.y(), qo[2] = p.z();
  qo[3] = s.q_WO.w(), qo[4] = s.q_WO.x(), qo[5] = s.q_WO.y(), qo[6] = s.q_WO.z();
  mjtNum* vo = d->qvel + m->jnt_dofadr[obj];
  const Eigen::Vector3d w_B = s.q_WO.conjugate() * s.w_WO;  // free joints: body-frame rate
  for (int i = 0; i < 3; ++i) vo[i] = s.v_WO(i), vo[3 + i] = w_B(i);
  std::vector<int> qadr(3 * n), dadr(3 * n);
  for (int f = 0; f < n; ++f) {
    handsim::model::JointVector q, qd;
    ode0.joint_state(f, q, qd);
    for (int k = 0; k < 3; ++k) {
      const std::string name = model.fingers[f].name + "_q" + std::to_string(k + 1);
      const int j = mj_name2id(m, mjOBJ_JOINT, name.c_str());
      qadr[3 * f + k] = m->jnt_qposadr[j];
      dadr[3 * f + k] = m->jnt_dofadr[j];
      d->qpos[qadr[3 * f + k]] = q(k);
      d->qvel[dadr[3 * f + k]] = qd(k);
    }
  }
  mj_forward(m, d);
  const std::vector<mjtNum> qpos0(d->qpos, d->qpos + m->nq), qvel0(d->qvel, d->qvel + m->nv);

  std::printf(
      "state at t = %.2f s: ODE %d contacts, MuJoCo %d; box height ODE %.5f m, MuJoCo "
      "%.5f m\n",
      ode0.time(), ode0.contacts(), d->ncon, s.p_WO.z(), qo[2]);
  std::printf("%-6s %12s %12s %8s %10s %10s   (contacts and box height at the round's end)\n",
              "round", "ODE us/step", "MuJoCo us", "ratio", "ODE con.", "MuJoCo con.");
  std::vector<double> ratios;
  for (int r = 0; r < rounds; ++r) {
    std::unique_ptr<handsim::sim::World> fresh = r == 0 ? std::move(ode_start) : replay();
    handsim::sim::World& ode = *fresh;
    for (int f = 0; f < n; ++f) {
      const handsim::control::FingerCommand& c = held[f];
      ode.set_servo(f, c.tau_ff, c.q_ref, c.qd_ref, c.kp, c.kd);
    }
    mj_resetData(m, d);
    std::copy(qpos0.begin(), qpos0.end(), d->qpos);
    std::copy(qvel0.begin(), qvel0.end(), d->qvel);
    mj_forward(m, d);
    const auto t0 = Clock::now();
    for (int k = 0; k < steps; ++k) {
      ode.step();
    }
    const auto t1 = Clock::now();
    for (int k = 0; k < steps; ++k) {
      for (int f = 0; f < n; ++f) {
        // The same servo, explicit: MuJoCo gets the torques, as a hand's drivers would
        // send them.
        Eigen::Vector3d q, qd;
        for (int j = 0; j < 3; ++j)
          q(j) = d->qpos[qadr[3 * f + j]], qd(j) = d->qvel[dadr[3 * f + j]];
        const handsim::control::FingerCommand& c = held[f];
        const Eigen::Vector3d tau = c.tau_ff + c.kp * (c.q_ref - q) + c.kd * (c.qd_ref - qd);
        for (int j = 0; j < 3; ++j) {
          const double limit = model.fingers[f].joints[j].torque_limit;
          d->qfrc_applied[dadr[3 * f + j]] = std::clamp(tau(j), -limit, limit);
        }
      }
      mj_step(m, d);
    }
    const auto t2 = Clock::now();
    const double ode_us = std::chrono::duration<double, std::micro>(t1 - t0).count() / steps;
    const double mj_us = std::chrono::duration<double, std::micro>(t2 - t1).count() / steps;
    ratios.push_back(ode_us / mj_us);
    std::printf("%-6d %12.2f %12.2f %8.2f %10d %10d   box z: ODE %.5f, MuJoCo %.5f m\n", r + 1,
                ode_us, mj_us, ode_us / mj_us, ode.contacts(), d->ncon, ode.sensors().p_WO.z(),
                qo[2]);
  }
  std::printf("ratio ODE / MuJoCo per step: min %.2f, median %.2f (%d rounds of %d steps)\n",
              *std::min_element(ratios.begin(), ratios.end()), median(ratios), rounds, steps);
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
