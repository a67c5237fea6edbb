// `hold` and `press`: joint servos with gravity compensation, and a fingertip force
// through the Jacobian transpose. The grasp controller is in grasp_controller.cpp.
#include <algorithm>
#include <stdexcept>

#include "handsim/control/controller.h"

namespace handsim::control {
namespace {

class HoldPressController final : public Controller {
 public:
  HoldPressController(const ControlConfig& config, const model::WorldModel& world)
      : config_(config), gravity_(world.physics.gravity) {
    for (const auto& f : world.fingers) {
      kinematics_.emplace_back(f);
      hold_q_.push_back(f.initial_joints);
    }
    press_start_.assign(world.fingers.size(), -1.0);
    release_start_.assign(world.fingers.size(), -1.0);
  }

  void on_event(const TimelineEvent& e) override {
    if (e.event == Event::kPress) {
      press_start_[e.finger] = e.time;
      release_start_[e.finger] = -1;
    } else if (e.event == Event::kRelease) {
      release_start_[e.finger] = e.time;
    }
  }

  void update(double t, const model::Sensors& s, ControlOutput& out) override {
    bool pressing = false;
    for (std::size_t f = 0; f < kinematics_.size(); ++f) {
      const model::FingerSensors& fs = s.fingers[f];
      FingerCommand& cmd = out.fingers[f];
      const model::JointVector g = kinematics_[f].gravity_torques(fs.q, gravity_);
      const double scale = force_scale(f, t);
      if (scale > 0) {
        // Force control: tau = J^T F + g(q), with joint damping only.
        pressing = true;
        cmd.desired_force_W = scale * config_.press_force_W;
        cmd.has_desired_force = true;
        // The force acts at the contact point, not at the tip's centre.
        const model::PointJacobian J = fs.in_contact
                                           ? kinematics_[f].jacobian_at(fs.q, fs.contact_point_W)
                                           : kinematics_[f].tip_jacobian(fs.q);
        cmd.tau_ff = J.transpose() * cmd.desired_force_W + g;
        cmd.q_ref = fs.q;
        cmd.kp = 0;
        cmd.kd = config_.joint_kd;
        hold_q_[f] = fs.q;  // after a release, hold where the finger is
      } else {
        cmd.has_desired_force = false;
        cmd.desired_force_W.setZero();
        cmd.tau_ff = g;
        cmd.q_ref = hold_q_[f];
        cmd.kp = config_.joint_kp;
        cmd.kd = config_.joint_kd;
      }
      cmd.qd_ref.setZero(fs.q.size());
      cmd.sigma = 0;
    }
    out.phase = pressing ? Phase::kPress : Phase::kHold;
    out.has_desired_pose = false;
    out.iterations = 0;
    out.solve_us = 0;
    out.solve_status = std::monostate{};
  }

 private:
  // 0..1: ramps in over force_ramp from the press, out over force_ramp from the release.
  double force_scale(std::size_t f, double t) const {
    if (config_.controller != ControllerKind::kPress || press_start_[f] < 0 || t < press_start_[f])
      return 0;
    const double in = std::min(1.0, (t - press_start_[f]) / config_.force_ramp);
    if (release_start_[f] < 0) return in;
    return in * std::max(0.0, 1.0 - (t - release_start_[f]) / config_.force_ramp);
  }

  ControlConfig config_;
  double gravity_;
  std::vector<model::FingerKinematics> kinematics_;
  std::vector<model::JointVector> hold_q_;
  std::vector<double> press_start_, release_start_;
};

}  // namespace

std::unique_ptr<Controller> make_grasp_controller(const ControlConfig& config,
                                                  const model::WorldModel& world,
                                                  ForceMethod* method);  // grasp_controller.cpp

std::unique_ptr<Controller> make_controller(const ControlConfig& config,
                                            const model::WorldModel& world, ForceMethod* method) {
  switch (config.controller) {
    case ControllerKind::kHold:
    case ControllerKind::kPress:
      return std::make_unique<HoldPressController>(config, world);
    case ControllerKind::kGrasp:
      return make_grasp_controller(config, world, method);
  }
  throw std::invalid_argument("unknown controller kind");
}

}  // namespace handsim::control
