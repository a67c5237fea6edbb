// Field lists of the control, the timeline, the rendering and the criteria.
// Included by scene_file.cpp alone, inside its unnamed namespace's scope: the field
// lists are templates that the readers, the writer and the key table instantiate there.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>

#include "fields.h"
#include "handsim/control/gait_planner.h"
#include "handsim/control/grasp_model.h"
#include "handsim/model/finger_kinematics.h"
#include "handsim/render/renderer.h"
#include "handsim/scenario/grasp_file.h"
#include "mesh_file.h"
#include "urdf_hand.h"
#include "yaml_reader.h"

#include <yaml-cpp/yaml.h>
#include "scene_fields_hand.h"

namespace handsim::scenario {
namespace {

// control.grasp.contacts: each item a finger and a point of the object's surface that
// the finger reaches (control::contact_reach_problem()), the error at the item's key.
template <typename A>
void contact_fields(A& a, control::ContactChoice& c,
                    const std::vector<control::ContactChoice>& before,
                    const control::GraspConfig& g, const model::WorldModel& w) {
  const int fingers = static_cast<int>(w.fingers.size());
  a.field("finger", c.finger, FingerNumber{fingers}, Presence::kRequired);
  a.check("finger", [&]() -> std::string {
    for (const control::ContactChoice& other : before)
      if (other.finger == c.finger)
        return "two contacts for finger " + std::to_string(c.finger + 1);
    return "";
  });
  a.field("point", c.point_O, Vector3{.bound = kMaxLength, .unit = "m"}, Presence::kRequired);
  a.check("point", [&]() -> std::string {
    const model::ObjectGeometry geometry(w.object);
    const model::SurfacePoint sp = geometry.nearest_surface(c.point_O);
    const double off = (sp.point_O - c.point_O).norm();
    if (off > control::kOnSurface) {
      char why[200];
      std::snprintf(why, sizeof why,
                    "%.1f mm off the object's surface (at most %g mm; the nearest surface point "
                    "is [%.4g, %.4g, %.4g] m, object frame)",
                    off * 1e3, control::kOnSurface * 1e3, sp.point_O.x(), sp.point_O.y(),
                    sp.point_O.z());
      return why;
    }
    return control::contact_reach_problem(g, w, model::FingerKinematics(w.fingers[c.finger]),
                                          c.finger, sp);
  });
}

template <typename A>
void fields(A& a, control::GraspConfig& g, const model::WorldModel& w) {
  a.field("clearance", g.clearance, Positive{"m"});
  a.field("approach_duration", g.approach_duration,
          Number{.lo = 0, .hi = kMaxRampTime, .unit = "s"});
  a.field("close_speed", g.close_speed, Number{.lo = 0, .hi = 1, .lo_open = true, .unit = "m/s"});
  a.field("close_force", g.close_force, Positive{"N"});
  a.field("squeeze_ramp", g.squeeze_ramp, kSeconds);
  a.field("target_position", g.target_position_W, kPosition);
  a.field("target_yaw_deg", g.target_yaw, kYaw);
  a.field("lift_duration", g.lift_duration, kSeconds);
  a.field("kp", g.kp, Positive{"1/s^2"});
  a.field("kv", g.kv, Positive{"1/s"});
  a.field("ki", g.ki, Number{.lo = 0, .hi = 1e9, .unit = "1/s^3"});
  a.field("kr", g.kr, Positive{"1/s^2"});
  a.field("kw", g.kw, Positive{"1/s"});
  a.field("force_gain", g.force_gain, Number{.lo = 0, .hi = 10});
  a.field("break_ramp", g.break_ramp, Number{.lo = 0, .hi = kMaxRampTime, .unit = "s"});
  a.field("withdraw", g.withdraw, Positive{"m"});
  a.field("friction_margin", g.friction_margin, Number{.lo = 0, .hi = 1, .lo_open = true});
  a.field("alpha", g.alpha, Number{.lo = 0, .hi = 1, .lo_open = true, .hi_open = true});
  a.field("dead_band", g.dead_band, Number{.lo = 0, .hi = 1, .lo_open = true});
  a.field("max_iterations", g.max_iterations, kSigmaIterations);
  a.field("warm_start", g.warm_start, Boolean{});
  a.field("solver", g.solver, choice<control::SolverPolicy>(control::kSolverPolicyNames));
  a.field("min_normal_force", g.min_normal_force, Number{.lo = 0, .hi = kMaxForce, .unit = "N"});
  a.field("sigma_min_normal_force", g.sigma_min_normal_force,
          Number{.lo = 0, .hi = kMaxForce, .unit = "N"});
  a.list("contacts", g.contacts, Count{0, 8, "contacts", "one per finger"},
         [&](auto& item, control::ContactChoice& c) { contact_fields(item, c, g.contacts, g, w); });
  a.section("gait", [&](auto& t) {
    control::GaitConfig& gait = g.gait;
    t.field("plan", gait.plan, Boolean{});
    t.field("max_step_deg", gait.max_step,
            Number{.lo = 0, .hi = 90, .lo_open = true, .unit = "deg", .scale = kDeg});
    t.field("turn_duration", gait.turn_duration, kSeconds);
    t.field("move_duration", gait.move_duration, kSeconds);
    t.field("settle", gait.settle, Number{.lo = 0, .hi = kMaxRampTime, .unit = "s"});
  });
}

// What the controller believes about the object; the loader starts it at the truth.
template <typename A>
void fields(A& a, control::ObjectBelief& m) {
  a.field("mass", m.mass, SameAsObject<Number>{kMass, "the object's"});
  a.field("friction", m.friction, SameAsObject<Number>{kFriction, "the object's"});
  a.field("inertia", m.inertia, SameAsObject<Inertia>{Inertia{}, "the object's"});
}

template <typename A>
void fields(A& a, control::ControlConfig& c, const model::WorldModel& w) {
  a.field("period", c.period, kSeconds);
  a.field("controller", c.controller, choice<control::ControllerKind>(control::kControllerNames));
  a.field("joint_kp", c.joint_kp, Positive{"N m/rad"});
  a.field("joint_kd", c.joint_kd, Number{.lo = 0, .hi = 1e6, .unit = "N m s/rad"});
  a.field("press_force", c.press_force_W, Vector3{.unit = "N"});
  a.field("force_ramp", c.force_ramp, kSeconds);
  a.section("grasp", [&](auto& g) { fields(g, c.grasp, w); });
  a.section("model", [&](auto& m) { fields(m, c.model); });
}

// Events fire at the start of a control period; the last one starts at `last_start`.
template <typename A>
void event_fields(A& a, control::TimelineEvent& e,
                  const std::vector<control::TimelineEvent>& before, double duration,
                  double last_start, int fingers) {
  a.field("time", e.time, Number{.lo = 0, .hi = duration, .unit = "s", .hi_name = "duration"},
          Presence::kRequired);
  a.check("time", [&]() -> std::string {
    if (!before.empty() && e.time < before.back().time) return "events must be in time order";
    if (e.time > last_start + kTimeTolerance)
      return "never fires: events fire at the start of a control period, the last at t = " +
             format_number(last_start) + " s";
    return "";
  });
  a.field("event", e.event, choice<control::Event>(control::kEventNames), Presence::kRequired);
  a.check("finger", [&]() -> std::string {
    if (control::event_has_finger(e.event) && !a.has("finger"))
      return "missing required key 'finger'";
    if (!control::event_has_finger(e.event) && a.has("finger"))
      return std::string("'") + to_string(e.event) + "' concerns the whole hand, not a finger";
    return "";
  });
  a.field("finger", e.finger, FingerNumber{fingers});
  const bool push = e.event == control::Event::kPush, turn = e.event == control::Event::kTurn;
  a.check(nullptr, [&]() -> std::string {
    for (const char* key : {"force", "point"})
      if (!push && a.has(key))
        return std::string("'") + key + "' belongs to a push event, not to '" + to_string(e.event) +
               "'";
    if (!push && !turn && a.has("duration"))
      return std::string("'duration' belongs to a push or turn event, not to '") +
             to_string(e.event) + "'";
    if (!turn && a.has("yaw_deg"))
      return std::string("'yaw_deg' belongs to a turn event, not to '") + to_string(e.event) + "'";
    if (push && !a.has("force")) return "missing required key 'force'";
    if (turn && !a.has("yaw_deg")) return "missing required key 'yaw_deg'";
    if (turn && !a.has("duration")) return "missing required key 'duration'";
    return "";
  });
  if (push || !A::kReading) {
    a.field("force", e.force_W,
            EventOnly<Vector3>{{.bound = kMaxForce, .unit = "N"}, push, "push events only"});
    a.field("point", e.point_O,
            EventOnly<Vector3>{{.bound = kMaxLength, .unit = "m"}, push, "push events only"});
  }
  if (push || turn || !A::kReading)
    a.field("duration", e.duration,
            EventOnly<Number>{
                {.lo = 0, .hi = duration, .lo_open = true, .unit = "s", .hi_name = "duration"},
                push || turn,
                "push and turn events only"});
  if (turn || !A::kReading)
    a.field("yaw_deg", e.yaw, EventOnly<Number>{kYaw, turn, "turn events only"});
  a.check("time", [&]() -> std::string {
    if (!turn) return "";
    for (auto it = before.rbegin(); it != before.rend(); ++it)
      if (it->event == control::Event::kTurn && it->time + it->duration > e.time + kTimeTolerance)
        return "a turn starts before the turn at t = " + format_number(it->time) + " s has ended";
    return "";
  });
}

template <typename A>
void camera_fields(A& a, render::Camera& cam, const std::vector<render::Camera>& before) {
  a.field("name", cam.name, PlainName{}, Presence::kRequired);
  a.check("name", [&]() -> std::string {
    for (const auto& other : before)
      if (other.name == cam.name) return "two cameras named '" + cam.name + "'";
    return "";
  });
  a.field("position", cam.position_W, kAnyVector);
  a.field("target", cam.target_W, kAnyVector);
  a.field("fov_deg", cam.fov_deg,
          Number{.lo = 0, .hi = 180, .lo_open = true, .hi_open = true, .unit = "deg"});
  a.field("width", cam.width, Integer{.lo = 1, .hi = render::kMaxImageSide});
  a.field("height", cam.height, Integer{.lo = 1, .hi = render::kMaxImageSide});
  a.check(nullptr, [&] { return render::camera_problem(cam); });
}

template <typename A>
void render_fields(A& a, RenderConfig& r, double duration) {
  a.field("enabled", r.enabled, Boolean{});
  a.field("fps", r.fps, Number{.lo = 0, .hi = kMaxFps, .lo_open = true});
  a.check("fps", [&]() -> std::string {
    if (!r.enabled || duration * r.fps <= kMaxFrames) return "";
    return "at most " + format_number(kMaxFrames) + " frames per camera (duration x fps)";
  });
  // 0: the scale that draws the run's largest force kAutoArrowLength long.
  a.field("arrow_scale", r.arrow_scale, Number{.lo = 0, .hi = kMaxLength, .unit = "m/N"});
  a.field("cones", r.cones, Boolean{});
  a.list("cameras", r.cameras, Count{1, kMaxCameras, "cameras"},
         [&](auto& c, render::Camera& cam) { camera_fields(c, cam, r.cameras); });
  a.list("snapshots", r.snapshots, Count{0, 4, "snapshots", "one per panel"},
         [&](auto& item, double& t) {
           item.value(t, Number{.lo = 0, .hi = duration, .unit = "s", .hi_name = "duration"});
           item.check(nullptr, [&]() -> std::string {
             return !r.snapshots.empty() && t < r.snapshots.back()
                        ? "snapshot times must be in order"
                        : "";
           });
         });
}

// control.grasp.gait.plan: the gait planner's turn and regrasp events join the timeline
// (the resolved file holds them, and plan: false); then the sum of the turns, which the
// lift's own turn leaves out.
void add_gait_events(const YamlNode& root, Scenario& s) {
  control::GraspConfig& g = s.control.grasp;
  if (g.gait.plan) {
    if (!g.contacts.empty())
      root.find("control")
          ->find("grasp")
          ->find("contacts")
          ->error(
              "the gait planner chooses every contact itself: contacts by hand need gait.plan: "
              "false");
    control::GaitPlan plan;
    const std::string why = control::plan_gait(s.control, s.world, s.timeline, s.duration, plan);
    if (!why.empty()) {
      const auto node = root.find("control")->find("grasp")->find("gait")->find("plan");
      node->error(why);
    }
    s.timeline.insert(s.timeline.end(), plan.events.begin(), plan.events.end());
    std::stable_sort(s.timeline.begin(), s.timeline.end(),
                     [](const auto& a, const auto& b) { return a.time < b.time; });
    g.gait.plan = false;
  }
  g.turns_total = 0;
  for (const control::TimelineEvent& e : s.timeline)
    if (e.event == control::Event::kTurn) g.turns_total += e.yaw;
}

template <typename A>
void fields(A& a, CriteriaLimits& c) {
  const Number mm{.lo = 0, .hi = 1e4, .lo_open = true, .unit = "mm"};
  const Number rad{.lo = 0, .hi = 4, .lo_open = true, .unit = "rad"};
  const Number window{.lo = 0, .hi = 10, .unit = "s"};
  a.field("max_position_error_mm", c.max_position_error_mm, mm);
  a.field("max_orientation_error_rad", c.max_orientation_error_rad, rad);
  a.field("end_position_error_mm", c.end_position_error_mm, mm);
  a.field("end_orientation_error_rad", c.end_orientation_error_rad, rad);
  a.field("min_hold_s", c.min_hold_s, Number{.lo = 0, .hi = 1e6, .unit = "s"});
  a.field("max_slip_mm", c.max_slip_mm, mm);
  a.field("max_fall_mm", c.max_fall_mm, mm);
  a.field("slip_window_s", c.slip_window_s, window);
  a.field("force_window_s", c.force_window_s, window);
  a.field("force_rms_fraction", c.force_rms_fraction, Number{.lo = 0, .hi = 10, .lo_open = true});
  a.field("settle_iterations", c.settle_iterations, Integer{.lo = 1, .hi = 100000});
  a.field("settle_s", c.settle_s, window);
  a.field("max_residual_force", c.max_residual_force,
          Number{.lo = 0, .hi = kMaxForce, .lo_open = true, .unit = "N"});
  a.field("max_residual_moment", c.max_residual_moment,
          Number{.lo = 0, .hi = kMaxForce, .lo_open = true, .unit = "N m"});
  a.field("max_cone_excess", c.max_cone_excess,
          Number{.lo = 0, .hi = kMaxForce, .lo_open = true, .unit = "N"});
}

}  // namespace
}  // namespace handsim::scenario
