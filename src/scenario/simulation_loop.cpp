#include "handsim/scenario/simulation_loop.h"

#include <chrono>

namespace handsim::scenario {

NoisySensors::NoisySensors(const model::SensorNoise& noise, int num_fingers)
    : noise_(noise), rng_(noise.seed) {
  noisy_.fingers.resize(num_fingers);
}

const model::Sensors& NoisySensors::read(const model::Sensors& truth) {
  if (!noise_.any()) return truth;
  noisy_ = truth;
  noisy_.p_WO += gaussian(noise_.position);
  const Eigen::Vector3d r = gaussian(noise_.orientation);
  if (r.norm() > 0)
    noisy_.q_WO =
        (Eigen::Quaterniond(Eigen::AngleAxisd(r.norm(), r.normalized())) * truth.q_WO).normalized();
  for (auto& f : noisy_.fingers) f.force_W += gaussian(noise_.force);
  return noisy_;
}

Eigen::Vector3d NoisySensors::gaussian(double sigma) {
  if (sigma <= 0) return Eigen::Vector3d::Zero();
  std::normal_distribution<double> n(0.0, sigma);
  return {n(rng_), n(rng_), n(rng_)};
}

SimulationLoop::SimulationLoop(const Scenario& sc, sim::World& world,
                               control::Controller& controller)
    : sc_(sc),
      world_(world),
      controller_(controller),
      sensors_(sc.sensors, static_cast<int>(sc.world.fingers.size())) {
  for (const control::TimelineEvent& e : sc.timeline)
    if (e.event == control::Event::kPush) pushes_.push_back(e);
}

bool SimulationLoop::period(double t, control::ControlOutput& out) {
  while (next_event_ < sc_.timeline.size() &&
         sc_.timeline[next_event_].time <= t + kTimeTolerance) {
    const control::TimelineEvent& e = sc_.timeline[next_event_++];
    if (e.event != control::Event::kPush) controller_.on_event(e);
  }
  const auto c0 = std::chrono::steady_clock::now();
  controller_.update(t, sensors_.read(world_.sensors()), out);
  controller_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  world_.begin_period();
  for (int f = 0; f < static_cast<int>(out.fingers.size()); ++f) {
    const control::FingerCommand& c = out.fingers[f];
    world_.set_servo(f, c.tau_ff, c.q_ref, c.qd_ref, c.kp, c.kd);
  }
  for (int k = 0; k < sc_.steps_per_period(); ++k) {
    const double ts = world_.time() + kTimeTolerance;
    for (const control::TimelineEvent& e : pushes_)
      if (ts >= e.time && ts < e.time + e.duration) world_.push_object(e.force_W, e.point_O);
    if (world_.step() == sim::StepStatus::kDiverged) return false;
  }
  return true;
}

}  // namespace handsim::scenario
