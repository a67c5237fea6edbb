// What a controller senses: the readings of one control period, and the counters a run
// accumulates. Filled by the simulated world (sim/world.h); a real hand would fill the
// same structs from its encoders and force sensors. Eigen only.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "handsim/model/hand_model.h"

namespace handsim::model {

// One finger over one control period.
struct FingerSensors {
  JointVector q;            // joint angles at the end of the period, rad (one per joint)
  JointVector qd;           // joint rates, rad/s
  bool in_contact = false;  // fingertip touches the object at the last step of the period
  Eigen::Vector3d contact_point_W = Eigen::Vector3d::Zero();  // last step with contact, m
  Eigen::Vector3d normal_W = Eigen::Vector3d::Zero();         // inward: into the object
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();          // on the object, period average, N
  int contact_steps = 0;  // physics steps of the period with a fingertip contact
  // m: how far the fingertip slid over the object at the contact this period (the
  // tangential relative speed of the two surfaces there, summed over the contact steps).
  // Rolling does not count.
  double slip = 0;
  // What the finger touches that no controller plans, at any step of the period, as bit
  // sets: bit k of links_on_object, its link k + 1 (the one joint k + 1 moves; the
  // fingertip's sphere is not a link) on the object; bit j of fingers_touching, finger
  // j + 1 touching it (its own bit: two of its own links meeting).
  std::uint32_t links_on_object = 0;
  std::uint32_t fingers_touching = 0;
  bool touches_palm = false;
  bool on_support = false;
};

// The readings of one control period: state at its end, forces averaged over its steps.
struct Sensors {
  double time = 0;                                 // s, at the end of the last step
  Eigen::Vector3d p_WO = Eigen::Vector3d::Zero();  // object centre, m
  Eigen::Quaterniond q_WO = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_WO = Eigen::Vector3d::Zero();             // m/s
  Eigen::Vector3d w_WO = Eigen::Vector3d::Zero();             // rad/s, world axes
  std::vector<FingerSensors> fingers;                         // sized once
  Eigen::Vector3d support_force_W = Eigen::Vector3d::Zero();  // support on object, average, N
  // Contacts no controller plans, at any step of the period (the most at one step): of
  // finger links (not tips) with the object, the palm on the object, a finger on the
  // support, fingers on each other (or a finger's links on each other).
  int link_contacts = 0;
  bool palm_on_object = false;
  int finger_support_contacts = 0;
  int finger_finger_contacts = 0;
};

// Gaussian noise on what the controller senses, standard deviations (0: none). The log
// keeps the true values.
struct SensorNoise {
  double force = 0;        // N, per component of each fingertip force
  double position = 0;     // m, per component of the object's position
  double orientation = 0;  // rad, per component of a rotation applied to its orientation
  unsigned seed = 1;       // the same seed, the same noise
  bool any() const { return force > 0 || position > 0 || orientation > 0; }
};

// Counted over a whole run, for its summary; controllers do not see them.
struct RunCounters {
  int dropped_contacts = 0;  // contacts beyond the world's feedback capacity
  long capped_contacts = 0;  // contact-steps whose spring force the correcting-velocity cap cut
  long ode_messages = 0;     // messages the physics engine printed while this world stepped
  // The largest tangential contact force over mu x its normal force, over every contact
  // of a millinewton or more at every step: above 1 the simulated friction left its cone.
  double max_friction_ratio = 0;
  // With the cone (PhysicsModel::friction): steps solved again because ODE's friction
  // bounds did not match the normal forces, and those still off after the last solve.
  long resolved_steps = 0;
  long unresolved_steps = 0;
};

}  // namespace handsim::model
