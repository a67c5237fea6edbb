// A finger's command for one period, as free functions of its kinematics and sensors:
//   force:    tau = J_c^T (F_d + Kf (F_d - F_meas)) + g(q), with J_c the Jacobian at the
//             contact point (at the tip's centre out of contact), and joint damping relative
//             to the object: qd_ref the joint rates that follow the contact point (exact for
//             three joints, the smallest for more, least squares for fewer), plus, for a
//             redundant finger, the rates back to its posture and, where its last link
//             leans toward the object, the rates that turn it into the contact, and,
//             where a link comes within kLinkMargin of the object, the rates that widen
//             its gap, and where a joint comes within kLimitMargin of a limit, the rates
//             that take it back (below), projected onto those that leave the contact
//             point still (J N = 0);
//   position: a joint PD to q_ref (with qd_ref along a path), gravity compensated;
//   closing:  the joint rates of a fingertip velocity through the joints' damping, no
//             spring, gravity compensated.
// None of them changes a finger's mode.
#pragma once

#include <Eigen/Core>

#include "handsim/control/controller.h"
#include "handsim/model/finger_kinematics.h"
#include "handsim/model/link_clearance.h"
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
// m: the gap a redundant finger keeps between its links and the object
// (model::link_clearance()). Below it the null-space rates also open the gap at
// kClearanceRate x (kLinkMargin - gap) (m/s), the smallest joint rates that do
// (gap_rates()). A link a tip radius from the contact, parallel to the surface, has a tip
// radius less its own radius of gap: 2 mm on an 8 mm tip with 6 mm links.
inline constexpr double kLinkMargin = 0.002;
// m: below the margin the posture's pull fades, from whole at kLinkMargin to none at
// kLinkMargin - kPostureFade, leaving the null space to the clearance (smoothly, so that
// a gap near the margin does not switch the pull on and off).
inline constexpr double kPostureFade = 0.001;

// rad: the distance a redundant finger keeps its joints from their limits. Nearer, the
// null-space rates also move the joint back at kClearanceRate x (kLimitMargin - distance)
// (limit_rates()): a joint held at its limit takes part of the torque that was to push
// at the contact, and the contact's force is then not the one planned.
inline constexpr double kLimitMargin = 0.1;

// c at joints q for the inward normal n = inward_W (1 where the last link has no length).
double lean_cos(const model::FingerKinematics& kin, const model::JointVector& q,
                const Eigen::Vector3d& inward_W);
// scale x grad c at q (scale per rad).
model::JointVector lean_rates(const model::FingerKinematics& kin, const model::JointVector& q,
                              const Eigen::Vector3d& inward_W, double scale);

// The joint rates that open `gap` at kClearanceRate x (kLinkMargin - gap.gap): the
// smallest along the gap's gradient, J_link^T away; zero where the gap is at least the
// margin or no joint moves the link's point.
model::JointVector gap_rates(const model::FingerKinematics& kin, const model::JointVector& q,
                             const model::LinkClearance& gap);

// The joint rates that take each joint of q back to kLimitMargin from its limits, at
// kClearanceRate x the shortfall (rad/s); zero for a joint farther from both (or whose
// range is narrower than two margins: then toward its middle).
model::JointVector limit_rates(const model::FingerKinematics& kin, const model::JointVector& q);

// Force control of F_d (on the object, N). `gravity_q`: g(q); `posture_q`: where a
// redundant finger's extra joints return; `gap`: its links' clearance of the object at
// fs.q; `s`: the object's motion, for the damping.
void force_command(const model::FingerKinematics& kin, const model::FingerSensors& fs,
                   const model::Sensors& s, const Eigen::Vector3d& F_d,
                   const model::JointVector& gravity_q, const model::JointVector& posture_q,
                   const model::LinkClearance& gap, double force_gain, FingerCommand& cmd);
void position_command(const model::JointVector& gravity_q, const model::JointVector& q_ref,
                      const model::JointVector& qd_ref, double kp, FingerCommand& cmd);
void closing_command(const model::FingerKinematics& kin, const model::FingerSensors& fs,
                     const model::JointVector& gravity_q, const Eigen::Vector3d& v_tip_W,
                     FingerCommand& cmd);

}  // namespace handsim::control
