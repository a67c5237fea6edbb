#include "handsim/sim/world.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdarg>
#include <memory>
#include <mutex>
#include <stdexcept>

#include <ode/ode.h>
#include <Eigen/Cholesky>

#include "world_impl.h"

namespace handsim::sim {

namespace {

// ODE's messages (warnings such as "LCP internal error, s <= 0", which its Dantzig solver
// prints for degenerate contact sets) are counted, not printed: the run's summary reports
// them. ODE's handler is process-wide, so the count is too.
std::atomic<long> g_ode_messages{0};
void count_message(int, const char*, va_list) { g_ode_messages.fetch_add(1); }

}  // namespace

// ODE's library state is per process: initialise it once, close it at exit.
void ensure_ode() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetMessageHandler(&count_message);
    std::atexit([] { dCloseODE(); });
  });
  if (!dCheckConfiguration("ODE_double_precision"))
    throw std::runtime_error("ODE is not built in double precision (libode-dev is required)");
}

long ode_messages() { return g_ode_messages.load(); }

model::RunCounters World::counters() const {
  return {impl_->dropped,
          impl_->capped,
          ode_messages() - ode_messages_at_start_,
          impl_->max_friction_ratio,
          impl_->resolved_steps,
          impl_->unresolved_steps};
}

World::~World() = default;

void World::set_torques(int finger, const JointVector& tau) {
  set_servo(finger, tau, impl_->fingers[finger].q_ref, impl_->fingers[finger].qd_ref, 0, 0);
}

void World::set_servo(int finger, const JointVector& tau_ff, const JointVector& q_ref,
                      const JointVector& qd_ref, double kp, double kd) {
  // ODE aborts on NaN in its own assertions: a non-finite command never reaches it.
  const int n = model_.fingers[finger].dof();
  const bool sized = tau_ff.size() == n && q_ref.size() == n && qd_ref.size() == n;
  if (!sized || !tau_ff.allFinite() || !q_ref.allFinite() || !qd_ref.allFinite() ||
      !std::isfinite(kp) || !std::isfinite(kd) || kp < 0 || kd < 0) {
    if (bad_command_ < 0) bad_command_ = finger;
    return;
  }
  const FingerModel& fm = model_.fingers[finger];
  Impl::Finger& f = impl_->fingers[finger];
  for (int k = 0; k < n; ++k) {
    const double lim = fm.joints[k].torque_limit;
    f.torque(k) = std::clamp(tau_ff(k), -lim, lim);
  }
  f.q_ref = q_ref;
  f.qd_ref = qd_ref;
  f.kp = kp;
  f.kd = kd;
  if (kd > 0) factor_servo(finger);
}

// The servo's PD as a stable PD controller (Tan, Liu and Turk 2011): the torque that the PD
// gives at the end of the step, kp (q_ref - q - h qd') + kd (qd_ref - qd'), with qd' =
// qd + h qdd and qdd predicted from the finger's joint-space inertia M:
//   (M + h kd I) qdd = kp (q_ref - q - h qd) + kd (qd_ref - qd).
// It is stable for any gains on any links; a PD on the state at the start of the step is
// not once kd h or kp h^2 exceed the smallest inertia a joint moves (light distal links).
// The prediction leaves out gravity, contacts and the feed-forward, which the PD does not
// cause. M is that of the simulated bodies (their poses and ODE's joint axes) when the
// servo was set, once per control period: a finger's pose changes little over one, and
// the stability does not need M exactly.
JointVector World::servo_pd(int finger) const {
  const Impl::Finger& f = impl_->fingers[finger];
  JointVector q, qd;
  joint_state(finger, q, qd);
  const JointVector b =
      f.kp * (f.q_ref - q - model_.physics.time_step * qd) + f.kd * (f.qd_ref - qd);
  if (f.kd == 0) return b;
  return b - model_.physics.time_step * f.kd * f.spd.solve(b);
}

// M + h kd I of finger `finger` now, factored into its servo.
void World::factor_servo(int finger) {
  Impl::Finger& f = impl_->fingers[finger];
  const int n = f.dof;
  // Each joint's axis and anchor in world axes, in joint order.
  std::array<Eigen::Vector3d, kMaxJointsPerFinger> axis, anchor;
  dVector3 v;
  int k = 0;
  if (f.universal) {
    dJointGetUniversalAnchor(f.joints[0], v);
    anchor[0] = anchor[1] = vec(v);
    dJointGetUniversalAxis2(f.joints[0], v);
    axis[0] = vec(v);
    dJointGetUniversalAxis1(f.joints[0], v);
    axis[1] = vec(v);
    k = 2;
  }
  for (; k < n; ++k) {
    dJointGetHingeAnchor(f.joints[k], v);
    anchor[k] = vec(v);
    dJointGetHingeAxis(f.joints[k], v);
    axis[k] = vec(v);
  }
  JointMatrix M = JointMatrix::Zero(n, n);
  for (int body = 0; body < n; ++body) {
    if (!f.bodies[body]) continue;
    const Eigen::Vector3d c = vec(dBodyGetPosition(f.bodies[body]));
    const dReal* R = dBodyGetRotation(f.bodies[body]);
    Eigen::Matrix3d Rw;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Rw(i, j) = R[4 * i + j];
    const Eigen::Matrix3d I_W = Rw * f.inertia_B[body] * Rw.transpose();
    model::PointJacobian Jv = model::PointJacobian::Zero(3, n);
    model::PointJacobian Jw = model::PointJacobian::Zero(3, n);
    for (int j = 0; j <= body; ++j) {
      Jv.col(j) = axis[j].cross(c - anchor[j]);
      Jw.col(j) = axis[j];
    }
    M += f.mass[body] * Jv.transpose() * Jv + Jw.transpose() * I_W * Jw;
  }
  M.diagonal().array() += model_.physics.time_step * f.kd;
  f.spd.compute(M);
}

Eigen::Isometry3d World::link_pose(int finger, int link) const {
  const dBodyID b = impl_->fingers[finger].bodies[link];
  if (!b) {  // link 1 of a universal knuckle: it turns with joint 1 alone
    JointVector q, qd;
    joint_state(finger, q, qd);
    return kinematics_[finger].link_pose(q, link);
  }
  const dReal* R = dBodyGetRotation(b);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) T.linear()(i, j) = R[4 * i + j];
  // Body origin is the centre of mass; the link frame's origin is where the finger frame's
  // origin goes, so subtract the rotated offset.
  T.translation() = vec(dBodyGetPosition(b)) - T.linear() * impl_->fingers[finger].com_F[link];
  return T;
}

void World::joint_state(int finger, JointVector& q, JointVector& qd) const {
  const Impl::Finger& f = impl_->fingers[finger];
  const JointVector& q0 = model_.fingers[finger].initial_joints;
  q.resize(f.dof);
  qd.resize(f.dof);
  // ODE measures the angles from the pose at creation.
  int k = 0;
  if (f.universal) {
    q(0) = q0(0) + dJointGetUniversalAngle2(f.joints[0]);
    q(1) = q0(1) + dJointGetUniversalAngle1(f.joints[0]);
    qd(0) = dJointGetUniversalAngle2Rate(f.joints[0]);
    qd(1) = dJointGetUniversalAngle1Rate(f.joints[0]);
    k = 2;
  }
  for (; k < f.dof; ++k) {
    q(k) = q0(k) + dJointGetHingeAngle(f.joints[k]);
    qd(k) = dJointGetHingeAngleRate(f.joints[k]);
  }
}

int World::contacts() const { return impl_->num_contacts; }

void World::push_object(const Eigen::Vector3d& force_W, const Eigen::Vector3d& point_O) {
  dBodyAddForceAtRelPos(impl_->object, force_W.x(), force_W.y(), force_W.z(), point_O.x(),
                        point_O.y(), point_O.z());
}

StepStatus World::step() {
  Impl& w = *impl_;
  if (bad_command_ >= 0) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "diverged at t = %.4f s: a non-finite or ill-sized servo command for finger %d",
                  time_, bad_command_ + 1);
    divergence_ = buf;
    return StepStatus::kDiverged;
  }
  for (int fi = 0; fi < static_cast<int>(w.fingers.size()); ++fi) {
    Impl::Finger& f = w.fingers[fi];
    const FingerModel& fm = model_.fingers[fi];
    const JointVector tau = f.torque + servo_pd(fi);
    for (int k = 0; k < f.dof; ++k)
      f.applied(k) = std::clamp(tau(k), -fm.joints[k].torque_limit, fm.joints[k].torque_limit);
    int k = 0;
    if (f.universal) {
      dJointAddUniversalTorques(f.joints[0], f.applied(1), f.applied(0));
      k = 2;
    }
    for (; k < f.dof; ++k) dJointAddHingeTorque(f.joints[k], f.applied(k));
  }
  w.num_contacts = 0;
  dSpaceCollide(w.space, &w, &Impl::near_callback);
  const bool cone = model_.physics.friction == model::FrictionModel::kCone;
  if (model_.physics.stepper == Stepper::kStep) {
    if (cone) w.save_bodies();
    dWorldStep(w.world, model_.physics.time_step);
    // Friction bounds consistent with the normal forces (Impl::friction_consistent()).
    // The first solve bounds the contacts the last step had by their last normal forces;
    // where that is off (a load that changed), ODE's own bounds, then those of each solve.
    if (cone && !w.friction_consistent()) {
      ++w.resolved_steps;
      bool consistent = false;
      for (int solves = 1; solves < kMaxFrictionSolves && !consistent; ++solves) {
        w.recreate_contacts(solves == 1);
        dWorldStep(w.world, model_.physics.time_step);
        consistent = w.friction_consistent();
      }
      if (!consistent) ++w.unresolved_steps;
    }
  } else {
    dWorldQuickStep(w.world, model_.physics.time_step);
  }
  time_ += model_.physics.time_step;
  ++steps_;
  ++period_steps_;

  // Feedback is valid now, until the contact group is emptied. The fingertip's contact
  // is this step's; what no controller plans is gathered over the period's steps
  // (begin_period() clears it), so that a touch shorter than a period is not missed.
  int link_contacts = 0, finger_support_contacts = 0, finger_finger_contacts = 0;
  std::vector<FingerSensors>& fs = sensors_.fingers;
  for (auto& f : fs) f.in_contact = false;
  for (int i = 0; i < w.num_contacts; ++i) {
    const ContactRecord& r = w.records[i];
    if (r.pair == ContactPair::kFingerSupport) {
      ++finger_support_contacts;
      if (r.finger >= 0) fs[r.finger].on_support = true;
      continue;
    }
    if (r.pair == ContactPair::kFingerFinger) {
      ++finger_finger_contacts;
      if (r.other_finger < 0) {
        fs[r.finger].touches_palm = true;
      } else {
        fs[r.finger].fingers_touching |= 1u << r.other_finger;
        fs[r.other_finger].fingers_touching |= 1u << r.finger;
      }
      continue;
    }
    const dJointFeedback& fb = w.feedback[i];
    const Eigen::Vector3d on_object = r.object_is_body1 ? vec(fb.f1) : vec(fb.f2);
    if (r.kind == GeomKind::kSupport) {
      w.support_sum += on_object;
    } else if (r.kind == GeomKind::kTip) {
      FingerSensors& s = fs[r.finger];
      w.finger_sum[r.finger] += on_object;
      if (!s.in_contact) {
        ++s.contact_steps;
        s.slip += tangential_slip(w.fingers[r.finger].bodies[w.fingers[r.finger].dof - 1], w.object,
                                  r.point_W, r.normal_W) *
                  model_.physics.time_step;
      }
      s.in_contact = true;
      s.contact_point_W = r.point_W;
      s.normal_W = r.normal_W;
    } else {
      ++link_contacts;  // a finger's link, or the palm
      if (r.finger >= 0) {
        fs[r.finger].links_on_object |= 1u << r.link;
        // A link pushing the object is still that finger's force on it.
        w.finger_sum[r.finger] += on_object;
      } else {
        sensors_.palm_on_object = true;
      }
    }
  }
  sensors_.link_contacts = std::max(sensors_.link_contacts, link_contacts);
  sensors_.finger_support_contacts =
      std::max(sensors_.finger_support_contacts, finger_support_contacts);
  sensors_.finger_finger_contacts =
      std::max(sensors_.finger_finger_contacts, finger_finger_contacts);
  w.remember_contacts();
  dJointGroupEmpty(w.contacts);

  // Divergence: every body's state finite and slower than max_speed.
  const double vmax = model_.physics.max_speed;
  auto check = [&](dBodyID b, const char* what, int finger, int link) {
    const Eigen::Vector3d p = vec(dBodyGetPosition(b));
    const Eigen::Vector3d v = vec(dBodyGetLinearVel(b));
    const Eigen::Vector3d om = vec(dBodyGetAngularVel(b));
    if (p.allFinite() && v.allFinite() && om.allFinite() && v.norm() < vmax && om.norm() < vmax)
      return true;
    char body[64];
    if (finger >= 0)
      std::snprintf(body, sizeof body, "%s %d of finger %d", what, link + 1, finger + 1);
    else
      std::snprintf(body, sizeof body, "%s", what);
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "diverged at t = %.4g s: %s: speed %.3g m/s, %.3g rad/s (limit %g)", time_, body,
                  v.norm(), om.norm(), vmax);
    divergence_ = buf;
    return false;
  };
  if (!check(w.object, "the object", -1, -1)) return StepStatus::kDiverged;
  for (int f = 0; f < static_cast<int>(w.fingers.size()); ++f)
    for (int k = 0; k < w.fingers[f].dof; ++k)
      if (w.fingers[f].bodies[k] && !check(w.fingers[f].bodies[k], "link", f, k))
        return StepStatus::kDiverged;
  return StepStatus::kOk;
}

void World::begin_period() {
  period_steps_ = 0;
  impl_->support_sum.setZero();
  for (auto& f : impl_->finger_sum) f.setZero();
  sensors_.link_contacts = 0;
  sensors_.palm_on_object = false;
  sensors_.finger_support_contacts = 0;
  sensors_.finger_finger_contacts = 0;
  for (auto& f : sensors_.fingers) {
    f.contact_steps = 0;
    f.slip = 0;
    f.links_on_object = 0;
    f.fingers_touching = 0;
    f.touches_palm = false;
    f.on_support = false;
  }
}

const Sensors& World::sensors() {
  Impl& w = *impl_;
  sensors_.time = time_;
  sensors_.p_WO = vec(dBodyGetPosition(w.object));
  const dReal* q = dBodyGetQuaternion(w.object);
  sensors_.q_WO = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  sensors_.v_WO = vec(dBodyGetLinearVel(w.object));
  sensors_.w_WO = vec(dBodyGetAngularVel(w.object));
  for (int f = 0; f < static_cast<int>(w.fingers.size()); ++f)
    joint_state(f, sensors_.fingers[f].q, sensors_.fingers[f].qd);
  // Averages over the steps of the period so far.
  const double inv = period_steps_ > 0 ? 1.0 / period_steps_ : 0.0;
  sensors_.support_force_W = w.support_sum * inv;
  for (std::size_t f = 0; f < sensors_.fingers.size(); ++f)
    sensors_.fingers[f].force_W = w.finger_sum[f] * inv;
  return sensors_;
}

}  // namespace handsim::sim
