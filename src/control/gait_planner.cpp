#include "handsim/control/gait_planner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "handsim/control/grasp_model.h"
#include "handsim/gfo/exact_solver.h"
#include "handsim/model/finger_kinematics.h"
#include "handsim/model/tolerances.h"

namespace handsim::control {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// s: the object holds still this long after the last regrasp, for the end-of-run
// criteria (docs/finger-gaiting.md).
constexpr double kFinalHold = 0.5;
// m: a moving fingertip's surface stays this far off the object's widest section.
constexpr double kMoveMargin = 0.002;
// Points checked along a regrasping finger's way around the object.
constexpr int kArcSamples = 8;
// m: a regrasp that would move a contact less than this is left out of the plan (and one
// that would keep a box's contact on its face).
constexpr double kSameContact = 1e-3;
// m: a box's contact this far off the point it should have rolled to is regrasped there.
constexpr double kDrift = 0.003;

std::string format(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.4g", v);
  return s;
}

// The first period start at or after t.
double on_grid(double t, double period) {
  return std::ceil(t / period - model::kCountTolerance) * period;
}

// What the planner works on: the scene, the step, and where each finger touches.
struct Gait {
  const ControlConfig& config;
  const model::WorldModel& world;
  const model::ObjectGeometry geometry;
  Vector3d center;             // the object's centre at the lift's end: it turns there
  std::vector<Vector3d> home;  // per finger: from the centre to its first joint
  gfo::HandExactSolver exact;

  double radius(int f) const { return world.fingers[f].tip_radius; }

  // Whether the contacts (object frame, outward normals) other than `without` hold the
  // object in orientation R against gravity, every normal force at least the floor,
  // within friction_margin x mu (the exact solver's word).
  bool holds(const std::vector<model::SurfacePoint>& contacts, int without, const Matrix3d& R) {
    const GraspConfig& g = config.grasp;
    const double mu = g.friction_margin * config.model.friction;
    const double floor = std::max(g.min_normal_force, g.sigma_min_normal_force);
    std::vector<gfo::Contact> c;
    gfo::Vector6d Q = gfo::Vector6d::Zero();
    Q(2) = config.model.mass * world.physics.gravity;
    for (int f = 0; f < static_cast<int>(contacts.size()); ++f) {
      if (f == without) continue;
      const Vector3d p = R * contacts[f].point_O, n = -(R * contacts[f].normal_O);
      c.push_back({p, n, mu, 1.0});
      Q.head<3>() -= floor * n;
      Q.tail<3>() -= p.cross(floor * n);
    }
    if (static_cast<int>(c.size()) > gfo::kHandMaxContacts) return false;
    return exact.solve({gfo::ContactModel::kPoint, c, Q, config.model.mass}).optimal();
  }

  // Finger f's regrasp contact with the others where `now` has them.
  model::SurfacePoint target(const std::vector<model::SurfacePoint>& now, int f, const Matrix3d& R,
                             bool& fits) const {
    std::vector<Occupant> others;
    for (int j = 0; j < static_cast<int>(now.size()); ++j)
      if (j != f) others.push_back({now[j].point_O, radius(j)});
    return regrasp_contact(geometry, R, home[f], config.grasp, radius(f), others, fits);
  }

  // An order in which the fingers not `done` regrasp, one at a time, the others holding,
  // until `keep` of them are left (to regrasp after the next turn): each release must
  // leave a grasp that holds, and each new contact must find room beside the tips
  // already on its face. Depth first, fingers in index order; `now` ends with the new
  // contacts. False if there is none.
  bool order(std::vector<model::SurfacePoint>& now, std::vector<char>& done, int left,
             const Matrix3d& R, std::vector<int>& out, int keep = 0) {
    if (left == keep) return true;
    for (int f = 0; f < static_cast<int>(now.size()); ++f) {
      if (done[f] || !holds(now, f, R)) continue;
      bool fits;
      const model::SurfacePoint next = target(now, f, R, fits);
      if (!fits) continue;
      const model::SurfacePoint before = now[f];
      now[f] = next;
      done[f] = 1;
      out.push_back(f);
      if (order(now, done, left - 1, R, out, keep)) return true;
      out.pop_back();
      done[f] = 0;
      now[f] = before;
    }
    return false;
  }

  // Where a turn by `step` leaves a contact: a fingertip rolls on the face the object
  // turns under it, its contact moving r x step along the face, backward (a round
  // object's contact stays where the object carries it).
  model::SurfacePoint rolled(const model::SurfacePoint& c, double r, double step) const {
    model::SurfacePoint out = c;
    if (world.object.shape == model::ShapeKind::kBox)
      out.point_O -= r * step * Vector3d::UnitZ().cross(c.normal_O);
    return out;
  }
  // Whether a box's contact is kEdgeShare of a tip radius inside its face's side edges.
  bool on_face(const model::SurfacePoint& c, double r) const {
    if (world.object.shape != model::ShapeKind::kBox) return true;
    const int along = std::abs(c.normal_O.x()) > 0.5 ? 1 : 0;
    return std::abs(c.point_O(along)) <=
           0.5 * world.object.size(along) - kEdgeShare * r + model::kLengthTolerance;
  }
};

}  // namespace

Vector3d around_axis(const Vector3d& center_W, const Vector3d& a_W, const Vector3d& c_W, double s,
                     Vector3d* d_ds) {
  const Vector3d a = a_W - center_W, c = c_W - center_W;
  const double ra = a.head<2>().norm(), rc = c.head<2>().norm();
  const double tha = std::atan2(a.y(), a.x());
  const double dth = std::remainder(std::atan2(c.y(), c.x()) - tha, 2 * M_PI);
  const double r = ra + s * (rc - ra), th = tha + s * dth;
  const Vector3d e_r(std::cos(th), std::sin(th), 0), e_t(-std::sin(th), std::cos(th), 0);
  if (d_ds) *d_ds = (rc - ra) * e_r + r * dth * e_t + Vector3d::UnitZ() * (c.z() - a.z());
  return center_W + r * e_r + Vector3d::UnitZ() * (a.z() + s * (c.z() - a.z()));
}

model::SurfacePoint regrasp_contact(const model::ObjectGeometry& geometry, const Matrix3d& R,
                                    const Vector3d& home_W, const GraspConfig& grasp, double radius,
                                    const std::vector<Occupant>& others, bool& fits) {
  const double back = -0.5 * std::copysign(grasp.gait.max_step, grasp.target_yaw);
  model::SurfacePoint sp =
      geometry.grasp_point(R.transpose() * (Eigen::AngleAxisd(back, Vector3d::UnitZ()) * home_W));
  fits = true;
  const model::ObjectModel& o = geometry.object();
  if (o.shape != model::ShapeKind::kBox) return sp;
  // The face's axis and the one along it. A fingertip rolls on a face that turns under
  // it, its contact moving r x (the turn) backward along t = z x n; so the contact that
  // rolls through the face centre when the face looks straight at the finger sits at
  // -r phi along t, phi the angle from the finger's direction to the face's normal.
  const int axis = std::abs(sp.normal_O.x()) > 0.5 ? 0 : 1, along = 1 - axis;
  const double half = 0.5 * o.size(axis);
  const double limit = 0.5 * o.size(along) - kEdgeShare * radius;
  const Vector3d n_W = R * sp.normal_O, h(home_W.x(), home_W.y(), 0);
  const double phi = std::atan2(h.cross(n_W).z(), h.dot(n_W));
  const double ideal =
      std::clamp(-radius * phi * Vector3d::UnitZ().cross(sp.normal_O)(along), -limit, limit);
  constexpr double kOnFace = 1e-3;  // m: an occupant this near the face's plane is on it
  const auto on_face = [&](const Occupant& other) {
    return std::abs(other.point_O(axis) - sp.normal_O(axis) * half) < kOnFace;
  };
  // The candidates: the ideal point, and beside each occupant of the face; the nearest
  // to the ideal that is clear of them all.
  // A fixed array: the controller calls this in a control period, which must not
  // allocate (hands have at most 8 fingers).
  std::array<double, 1 + 2 * 8> candidates{ideal};
  std::size_t count = 1;
  for (const Occupant& other : others)
    if (on_face(other) && count + 2 <= candidates.size())
      for (const double side : {-1.0, 1.0})
        candidates[count++] = other.point_O(along) + side * (radius + other.radius + kTipGap);
  double best = HUGE_VAL;
  for (std::size_t i = 0; i < count; ++i) {
    const double x = candidates[i];
    if (std::abs(x) > limit + model::kLengthRounding ||
        std::abs(x - ideal) >= std::abs(best - ideal))
      continue;
    bool clear = true;
    for (const Occupant& other : others)
      if (on_face(other) && std::abs(x - other.point_O(along)) <
                                radius + other.radius + kTipGap - model::kLengthTolerance)
        clear = false;
    if (clear) best = x;
  }
  if (best == HUGE_VAL) {
    fits = false;
    return sp;
  }
  sp.point_O(along) = best;
  return sp;
}

namespace {

// "" and the lift event's time in `lift`, or why gaiting cannot be planned on this hand
// and timeline.
std::string check_timeline(const ControlConfig& config, const model::WorldModel& world,
                           const std::vector<TimelineEvent>& timeline, double& lift) {
  const int n = static_cast<int>(world.fingers.size());
  if (config.controller != ControllerKind::kGrasp) return "finger gaiting needs controller: grasp";
  if (n < 4)
    return "finger gaiting needs four fingers or more (three hold while one moves); the hand "
           "has " +
           std::to_string(n);
  lift = -1;
  for (const TimelineEvent& e : timeline) {
    if (e.event == Event::kLift && lift < 0) lift = e.time;
    if (e.event == Event::kBreak)
      return "finger gaiting needs every finger; the timeline breaks finger " +
             world.fingers[e.finger].name;
    if (e.event == Event::kTurn || e.event == Event::kRegrasp)
      return "the timeline has turn or regrasp events already: give them or plan them, not both";
  }
  if (lift < 0) return "finger gaiting starts after the lift: the timeline has no lift event";
  return "";
}

// The walk, step by step: each finger's contact (object frame) and the joints its tip
// was last solved at. The points a finger passes through are solved each from the last,
// the posture the controller's own inverse kinematics follows.
struct Walk {
  Gait gait;
  int steps;
  double step;  // rad, each turn's
  std::vector<model::SurfacePoint> contact;
  std::vector<model::JointVector> q;
  std::vector<model::FingerKinematics> kin;

  Walk(const ControlConfig& config, const model::WorldModel& world, int steps)
      : gait{config, world, model::ObjectGeometry(world.object), config.grasp.target_position_W,
             {},     {}},
        steps(steps),
        step(config.grasp.target_yaw / steps) {
    for (const model::FingerModel& fm : world.fingers) {
      kin.emplace_back(fm);
      gait.home.push_back(finger_root_W(fm, kin.back()) - gait.center);
      contact.push_back(
          gait.geometry.grasp_point(yaw_rotation(world.object.yaw).transpose() * gait.home.back()));
      q.push_back(fm.initial_joints);
    }
  }

  int fingers() const { return static_cast<int>(kin.size()); }
  const std::string& name(int f) const { return gait.world.fingers[f].name; }
  double yaw_after(int k) const { return gait.world.object.yaw + k * step; }
  std::string where(int k) const {
    return "control.grasp.target_yaw_deg " + format(gait.config.grasp.target_yaw * 180 / M_PI) +
           ": step " + std::to_string(k + 1) + " of " + std::to_string(steps) +
           " (the object turned to " + format(yaw_after(k + 1) * 180 / M_PI) + " deg)";
  }
  // "" with q[f] solved at `point`, or why finger f cannot reach it in step k.
  std::string reach(int f, const Vector3d& point, int k, const char* what) {
    model::JointVector next;
    if (kin[f].inverse(point, q[f], next, kIkTolerance)) {
      q[f] = next;
      return "";
    }
    return where(k) + ": finger " + name(f) + " cannot reach " + what + " within its joint limits";
  }
  // The tip's centre touching contact c, `off` beyond it, with the object at R.
  Vector3d tip(const model::SurfacePoint& c, int f, const Matrix3d& R, double off) const {
    return tip_centre_W(c, gait.radius(f), off, gait.center, R);
  }

  // Step k: the turn, every finger holding; the order of its regrasps (`order`); each
  // move. "" or why the step cannot be made.
  std::string plan_step(int k, std::vector<int>& order) {
    const Matrix3d R = yaw_rotation(yaw_after(k + 1));
    std::vector<model::SurfacePoint> now;
    if (std::string why = turn(k, now); !why.empty()) return why;
    const std::vector<model::SurfacePoint> before = now;
    if (std::string why = regrasp_order(k, R, now, order); !why.empty()) return why;
    for (const int f : order)
      if (std::string why = move(k, f, R, before[f], now[f]); !why.empty()) return why;
    contact = now;
    return "";
  }

  // The turn of step k, every finger holding: each contact before it and where it rolls
  // to (`now`) within reach and on its face.
  std::string turn(int k, std::vector<model::SurfacePoint>& now) {
    const Matrix3d R0 = yaw_rotation(yaw_after(k)), R = yaw_rotation(yaw_after(k + 1));
    now.resize(fingers());
    for (int f = 0; f < fingers(); ++f) {
      if (std::string why = reach(f, tip(contact[f], f, R0, 0), k, "its contact before the turn");
          !why.empty())
        return why;
      now[f] = gait.rolled(contact[f], gait.radius(f), step);
      if (!gait.on_face(now[f], gait.radius(f)))
        return where(k) + ": finger " + name(f) +
               "'s contact would roll off its face: lower control.grasp.gait.max_step_deg";
      if (std::string why = reach(f, tip(now[f], f, R, 0), k, "its contact after the turn");
          !why.empty())
        return why;
    }
    return "";
  }

  // The regrasps after the turn of step k, in an order that holds: first the fingers
  // whose contact moves to another face (or round a round object), then those whose
  // contact has come more than kDrift off the point it should have rolled to (one that
  // found its face crowded) and now can get there. `now` ends with the new contacts.
  std::string regrasp_order(int k, const Matrix3d& R, std::vector<model::SurfacePoint>& now,
                            std::vector<int>& order) {
    const bool box = gait.world.object.shape == model::ShapeKind::kBox;
    for (const bool correcting : {false, true}) {
      std::vector<char> done(fingers(), 0);
      int left = 0;
      for (int f = 0; f < fingers(); ++f) {
        bool fits;
        const model::SurfacePoint ideal = regrasp_contact(
            gait.geometry, R, gait.home[f], gait.config.grasp, gait.radius(f), {}, fits);
        const bool same_face =
            (ideal.normal_O - now[f].normal_O).norm() < model::kDirectionTolerance;
        const double off = (ideal.point_O - now[f].point_O).norm();
        if (!correcting) {
          done[f] = box ? same_face : off <= kSameContact;
        } else {
          const bool moved = std::find(order.begin(), order.end(), f) != order.end();
          const model::SurfacePoint there = gait.target(now, f, R, fits);
          done[f] = !box || !same_face || moved || off <= kDrift || !fits ||
                    (there.point_O - ideal.point_O).norm() > kDrift;
        }
        left += !done[f];
      }
      // Where no order moves them all, the fewest fingers possible hold on through the
      // next turn on the face they are leaving, and move after it (never after the
      // last turn).
      bool ordered = gait.order(now, done, left, R, order);
      for (int keep = 1; !ordered && !correcting && k + 1 < steps && keep < left; ++keep)
        ordered = gait.order(now, done, left, R, order, keep);
      if (!ordered)
        return where(k) +
               ": no order of its regrasps leaves a grasp that holds while each finger "
               "moves, with room on each face for the fingertips";
    }
    return "";
  }

  // Finger f's move from contact `from` to `to` (out, around the object, in:
  // GraspController::start_move()), clear of the object and within reach.
  std::string move(int k, int f, const Matrix3d& R, const model::SurfacePoint& from,
                   const model::SurfacePoint& to) {
    const GraspConfig& g = gait.config.grasp;
    const double r = gait.radius(f), clear = gait.geometry.horizontal_reach();
    const Vector3d a = tip(from, f, R, g.withdraw), c = tip(to, f, R, g.withdraw);
    const double ra = (a - gait.center).head<2>().norm(), rc = (c - gait.center).head<2>().norm();
    if (std::min(ra, rc) < clear + r + kMoveMargin)
      return where(k) + ": finger " + name(f) +
             " would touch the object on its way round it: raise control.grasp.withdraw to " +
             format(clear + r + kMoveMargin - std::min(ra, rc) + g.withdraw) + " m";
    for (int i = 0; i <= kArcSamples; ++i) {
      const Vector3d point = around_axis(gait.center, a, c, static_cast<double>(i) / kArcSamples);
      if (std::string why = reach(f, point, k, "a point of its way round the object"); !why.empty())
        return why;
    }
    if (std::string why = reach(f, tip(to, f, R, g.clearance), k, "its new pre-grasp point");
        !why.empty())
      return why;
    return reach(f, tip(to, f, R, 0), k, "its new contact");
  }
};

// The schedule on the control period's grid, from the lift's end and its settling: each
// turn by `step`, then its regrasps one after another (regrasp_duration()), and a hold of
// kFinalHold before the run's end. "" or why the run is too short.
std::string schedule(const ControlConfig& config, double lift, double step,
                     const std::vector<std::vector<int>>& orders, double duration, GaitPlan& plan) {
  const GraspConfig& g = config.grasp;
  const double period = config.period;
  const double regrasp = regrasp_duration(g);
  double t = on_grid(lift + g.lift_duration + g.gait.settle, period);
  for (const std::vector<int>& order : orders) {
    TimelineEvent turn;
    turn.time = t;
    turn.event = Event::kTurn;
    turn.yaw = step;
    turn.duration = g.gait.turn_duration;
    plan.events.push_back(turn);
    ++plan.turns;
    t = on_grid(t + g.gait.turn_duration + g.gait.settle, period);
    for (const int f : order) {
      TimelineEvent e;
      e.time = t;
      e.event = Event::kRegrasp;
      e.finger = f;
      plan.events.push_back(e);
      ++plan.regrasps;
      t = on_grid(t + regrasp, period);
    }
  }
  plan.end_time = t;
  if (t + kFinalHold > duration + model::kTimeTolerance)
    return "the gait's " + std::to_string(plan.turns) + " turns and " +
           std::to_string(plan.regrasps) + " regrasps end at t = " + format(t) +
           " s: the run needs a duration of at least " + format(t + kFinalHold) + " s (a " +
           format(kFinalHold) + " s hold after them)";
  return "";
}

}  // namespace

std::string plan_gait(const ControlConfig& config, const model::WorldModel& world,
                      const std::vector<TimelineEvent>& timeline, double duration, GaitPlan& plan) {
  plan = {};
  double lift = -1;
  if (std::string why = check_timeline(config, world, timeline, lift); !why.empty()) return why;
  const double target = config.grasp.target_yaw;
  if (std::abs(target) < model::kAngleRounding) return "";
  const int steps = static_cast<int>(
      std::ceil(std::abs(target) / config.grasp.gait.max_step - model::kCountTolerance));
  Walk walk(config, world, steps);
  std::vector<std::vector<int>> orders(steps);
  for (int k = 0; k < steps; ++k)
    if (std::string why = walk.plan_step(k, orders[k]); !why.empty()) return why;
  return schedule(config, lift, target / steps, orders, duration, plan);
}

}  // namespace handsim::control
