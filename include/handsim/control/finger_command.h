// A finger's command for one period, as free functions of its kinematics and sensors:
//   force:    tau = J_c^T (F_d + Kf (F_d - F_meas)) + g(q), with J_c the Jacobian at the
//             contact point (at the tip's centre out of contact), and joint damping relative
//             to the object: qd_ref the joint rates that follow the contact point (exact for
//             three joints, the smallest for more, least squares for fewer), plus, for a
//             redundant finger, the rates back to its posture and, where its last link
//             leans toward the object, the rates that turn it into the contact (below),
//             projected onto those that leave the contact point still (J N = 0);
//   position: a joint PD to q_ref (with qd_ref along a path), gravity compensated;
//   closing:  the joint rates of a fingertip velocity through the joints' damping, no
//             spring, gravity compensated.
// None of them changes a finger's mode.
#pragma once

#include <Eigen/Core>

#include "handsim/control/controller.h"
#include "handsim/model/finger_kinematics.h"
#include "handsim/model/sensors.h"

namespace handsim::control {

// 1/s: how fast a redundant finger's extra joints return to their posture, a tenth of the
// control rate, so that a period's held rates overshoot nothing.
inline constexpr double kPostureRate = 10;
// Clearance of a redundant finger's last link: c = u . n, u the unit vector from its
// joint's anchor to the tip's centre and n the contact's inward normal (1: the link
// stands behind the tip, along the normal; 0: parallel to the surface, its side a tip
// radius less a link radius off it). Below kLeanCos the null-space rates climb c at
// kClearanceRate x (kLeanCos - c) x grad c (1/s) in place of the posture's: clearance
// first.
inline constexpr double kLeanCos = 0.5;  // 60 degrees off the normal
inline constexpr double kClearanceRate = 10;

// Force control of F_d (on the object, N). `gravity_q`: g(q); `posture_q`: where a
// redundant finger's extra joints return; `s`: the object's motion, for the damping.
void force_command(const model::FingerKinematics& kin, const model::FingerSensors& fs,
                   const model::Sensors& s, const Eigen::Vector3d& F_d,
                   const model::JointVector& gravity_q, const model::JointVector& posture_q,
                   double force_gain, FingerCommand& cmd);
void position_command(const model::JointVector& gravity_q, const model::JointVector& q_ref,
                      const model::JointVector& qd_ref, double kp, FingerCommand& cmd);
void closing_command(const model::FingerKinematics& kin, const model::FingerSensors& fs,
                     const model::JointVector& gravity_q, const Eigen::Vector3d& v_tip_W,
                     FingerCommand& cmd);

}  // namespace handsim::control
