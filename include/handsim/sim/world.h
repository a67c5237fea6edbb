// The ODE world of a scene: a static support, the object (object_model.h) and the hand's
// fingers (hinges, joints 1 and 2 as one universal joint where they fit; hand_model.h),
// stepped with dWorldStep or dWorldQuickStep. Torque control of every joint, held between
// control periods and re-applied at every physics step; the sensors a controller would
// get, the contact force on the object measured with joint feedback and averaged over the
// physics steps of a control period; divergence detection.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "handsim/model/finger_kinematics.h"
#include "handsim/model/hand_model.h"
#include "handsim/model/sensors.h"

namespace handsim::sim {

enum class StepStatus { kOk, kDiverged };

class World {
 public:
  // Builds the world. Throws std::runtime_error if ODE is not in double precision, and
  // std::invalid_argument for a Knuckle::kUniversal that does not fit the finger.
  explicit World(const model::WorldModel& model);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Finger k's joint servo, applied at every step until set again: joint torques
  // tau_ff + kp (q_ref - q) + kd (qd_ref - qd), the PD taken at the end of the step
  // (servo_pd() in world.cpp), so that it is stable for any gains on any links; the sum is
  // clamped to the torque limits. A non-finite command, or vectors not of the finger's
  // joints, make the next step() report a divergence.
  void set_servo(int finger, const model::JointVector& tau_ff, const model::JointVector& q_ref,
                 const model::JointVector& qd_ref, double kp, double kd);
  // Torques alone: set_servo() without the PD.
  void set_torques(int finger, const model::JointVector& tau);
  // A force on the object (world axes, N) at a point of it (object frame, m), for the next
  // step only: a disturbance from outside the hand.
  void push_object(const Eigen::Vector3d& force_W, const Eigen::Vector3d& point_O);
  // Joint angles and rates of finger k now (cheap: for a servo at the physics rate).
  void joint_state(int finger, model::JointVector& q, model::JointVector& qd) const;
  // One physics step. kDiverged: non-finite state or a body faster than max_speed;
  // divergence_message() says which. The world must not be stepped again after that.
  StepStatus step();
  // Starts a control period: the sensors' averages restart from here.
  void begin_period();
  // The readings averaged over the steps since begin_period().
  const model::Sensors& sensors();

  double time() const { return time_; }
  // Contact joints of the last step (every pair the object is in).
  int contacts() const;
  long steps() const { return steps_; }
  const std::string& divergence_message() const { return divergence_; }
  // Whole-run counters: dropped and capped contacts, and the messages ODE printed (e.g.
  // "LCP internal error") while this world stepped.
  model::RunCounters counters() const;
  const model::WorldModel& model() const { return model_; }
  // The object's geometry in its frame (a mesh's vertices about its centre of mass).
  const model::ObjectGeometry& object_geometry() const { return geometry_; }
  const model::FingerKinematics& kinematics(int finger) const { return kinematics_[finger]; }
  // World pose of finger k's link j (body frame), for tests and rendering.
  Eigen::Isometry3d link_pose(int finger, int link) const;

  struct Impl;  // ODE handles; opaque so that no ODE header leaks out of sim/

 private:
  model::JointVector servo_pd(int finger) const;
  void factor_servo(int finger);
  model::WorldModel model_;
  model::ObjectGeometry geometry_;
  std::vector<model::FingerKinematics> kinematics_;
  std::unique_ptr<Impl> impl_;
  model::Sensors sensors_;
  double time_ = 0;
  long steps_ = 0;
  int period_steps_ = 0;
  int bad_command_ = -1;  // finger whose torque command was not finite
  long ode_messages_at_start_ = 0;
  std::string divergence_;
};

}  // namespace handsim::sim
