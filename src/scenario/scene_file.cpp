#include "handsim/scenario/scene_file.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>

#include "handsim/model/finger_kinematics.h"
#include "handsim/render/renderer.h"
#include "handsim/scenario/grasp_file.h"
#include "yaml_reader.h"

#include <yaml-cpp/yaml.h>

namespace handsim::scenario {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Physical ranges. Wide enough for any real hand and object, narrow enough that nothing
// reaching ODE trips its assertions (a 1e-9 kg box or a 1e-300 m radius does, in its LCP
// or its quaternion normalisation) and that no run takes more than minutes.
constexpr double kMinLength = 1e-4, kMaxLength = 10;  // m: sizes and radii
constexpr double kMinMass = 1e-5, kMaxMass = 1e3;     // kg
constexpr double kMaxCoordinate = 100;                // m: any position
constexpr double kMaxFriction = 100;
constexpr double kMinTimeStep = 1e-6, kMaxTimeStep = 0.1;  // s
constexpr double kMaxGravity = 1e3;                        // m/s^2
constexpr double kMaxGain = 1e9;                           // contact stiffness and damping
constexpr double kMaxSpeed =
    1e4;  // m/s: the divergence check must stop a run long before ODE's state overflows
constexpr double kMaxTorque = 1e4;  // N m
constexpr double kMaxYawDeg = 360;

// Name of a scenario or a camera: it names a directory, so letters, digits, '.', '_' and
// '-' only, not starting with '.' or '-'.
constexpr std::size_t kMaxNameLength = 64;
void check_plain_name(const YamlNode& n, const std::string& name) {
  const bool chars_ok = std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
  if (name.empty() || name.size() > kMaxNameLength || !chars_ok || name[0] == '.' || name[0] == '-')
    n.error(
        "must be a plain name of 1 to " + std::to_string(kMaxNameLength) +
        " letters, digits, '.', '_' or '-', not starting with '.' or '-' (it names a directory)");
}

Eigen::Vector3d vec3(const YamlNode& n) { return n.as_vector(3); }
Eigen::Vector3d position3(const YamlNode& n) {
  const Eigen::Vector3d v = n.as_vector(3);
  if (!(v.cwiseAbs().maxCoeff() <= kMaxCoordinate))
    n.error("every coordinate must be within +-" + format_number(kMaxCoordinate) + " m");
  return v;
}
Eigen::Vector3d size3(const YamlNode& n) {
  const Eigen::Vector3d v = n.as_vector(3);
  if (!(v.minCoeff() >= kMinLength && v.maxCoeff() <= kMaxLength))
    n.error("every component must be in [" + format_number(kMinLength) + ", " +
            format_number(kMaxLength) + "] m");
  return v;
}
double length(const YamlNode& n) { return n.as_in(kMinLength, kMaxLength, false, false, "m"); }
double mass(const YamlNode& n) { return n.as_in(kMinMass, kMaxMass, false, false, "kg"); }
double friction(const YamlNode& n) { return n.as_in(0, kMaxFriction, true, false); }
double gain(const YamlNode& n) { return n.as_in(0, kMaxGain, true, false); }

void read_physics(const YamlNode& n, model::PhysicsModel& p) {
  n.check_keys({"time_step", "gravity", "contact_stiffness", "contact_damping", "surface_layer",
                "max_correcting_velocity", "stepper", "quickstep_iterations",
                "max_contacts_per_pair", "max_speed"});
  if (auto v = n.find("time_step"))
    p.time_step = v->as_in(kMinTimeStep, kMaxTimeStep, false, false, "s");
  if (auto v = n.find("gravity"))
    p.gravity = v->as_in(-kMaxGravity, kMaxGravity, false, false, "m/s^2");
  if (auto v = n.find("contact_stiffness")) p.contact_stiffness = gain(*v);
  if (auto d = n.find("contact_damping")) p.contact_damping = d->as_in(0, kMaxGain, false, false);
  if (auto d = n.find("surface_layer")) p.surface_layer = d->as_in(0, 0.01, false, false);
  if (auto v = n.find("max_correcting_velocity"))
    p.max_correcting_velocity = v->as_in(0, kMaxSpeed, true, false, "m/s");
  if (auto s = n.find("stepper"))
    p.stepper = s->as_choice({"step", "quickstep"}) == "step" ? model::Stepper::kStep
                                                              : model::Stepper::kQuickStep;
  if (auto q = n.find("quickstep_iterations")) {
    p.quickstep_iterations = q->as_int();
    if (p.quickstep_iterations < 1 || p.quickstep_iterations > 10000)
      q->error("must be in [1, 10000]");
  }
  if (auto c = n.find("max_contacts_per_pair")) {
    p.max_contacts_per_pair = c->as_int();
    if (p.max_contacts_per_pair < 1 || p.max_contacts_per_pair > 8) c->error("must be in [1, 8]");
  }
  if (auto v = n.find("max_speed")) p.max_speed = v->as_in(0, kMaxSpeed, true, false, "m/s");
}

void read_finger_design(const YamlNode& n, model::FingerModel& f) {
  n.check_keys({"joints", "links", "tip", "knuckle"});
  const auto joints = n.at("joints").as_list();
  if (joints.size() != model::kJointsPerFinger) n.at("joints").error("expected 3 joints");
  for (int k = 0; k < model::kJointsPerFinger; ++k) {
    const YamlNode& j = joints[k];
    j.check_keys({"anchor", "axis", "limits_deg", "torque_limit"});
    model::JointModel& jm = f.joints[k];
    jm.anchor = position3(j.at("anchor"));
    const YamlNode axis = j.at("axis");
    jm.axis = vec3(axis);
    if (!(jm.axis.norm() > 1e-9)) axis.error("axis must not be zero");
    jm.axis.normalize();
    const YamlNode lim = j.at("limits_deg");
    const Eigen::VectorXd l = lim.as_vector(2);
    if (!(l(0) < l(1)) || l(0) < -180 || l(1) > 180)
      lim.error("expected [lower, upper] within [-180, 180]");
    jm.lower = l(0) * kDeg;
    jm.upper = l(1) * kDeg;
    jm.torque_limit = j.at("torque_limit").as_in(0, kMaxTorque, true, false, "N m");
  }
  const auto links = n.at("links").as_list();
  if (links.size() != model::kJointsPerFinger) n.at("links").error("expected 3 links");
  for (int k = 0; k < model::kJointsPerFinger; ++k) {
    const YamlNode& l = links[k];
    l.check_keys({"from", "to", "radius", "mass"});
    f.links[k].from = position3(l.at("from"));
    f.links[k].to = position3(l.at("to"));
    f.links[k].radius = length(l.at("radius"));
    f.links[k].mass = mass(l.at("mass"));
  }
  const YamlNode tip = n.at("tip");
  tip.check_keys({"position", "radius", "mass"});
  f.tip_F = position3(tip.at("position"));
  f.tip_radius = length(tip.at("radius"));
  f.tip_mass = mass(tip.at("mass"));
  if (auto k = n.find("knuckle")) {
    const std::string v = k->as_choice({"auto", "universal", "hinges"});
    f.knuckle = v == "auto"        ? model::Knuckle::kAuto
                : v == "universal" ? model::Knuckle::kUniversal
                                   : model::Knuckle::kHinges;
    if (f.knuckle == model::Knuckle::kUniversal && !model::universal_knuckle_fits(f))
      k->error(
          "a universal knuckle needs joints 1 and 2 on one anchor with perpendicular axes, "
          "and link 1 a sphere on it");
  }
}

void read_grasp(const YamlNode& n, control::GraspConfig& g) {
  n.check_keys({"clearance", "close_force", "squeeze_ramp", "target_position", "target_yaw_deg",
                "lift_duration", "kp", "kv", "kr", "kw", "force_gain", "break_ramp", "withdraw",
                "friction_margin", "alpha", "dead_band", "max_iterations", "warm_start"});
  g.clearance = n.get_positive("clearance", g.clearance);
  g.close_force = n.get_positive("close_force", g.close_force);
  g.squeeze_ramp = n.get_positive("squeeze_ramp", g.squeeze_ramp);
  if (auto v = n.find("target_position")) g.target_position_W = position3(*v);
  if (auto v = n.find("target_yaw_deg"))
    g.target_yaw = v->as_in(-kMaxYawDeg, kMaxYawDeg, false, false, "deg") * kDeg;
  g.lift_duration = n.get_positive("lift_duration", g.lift_duration);
  g.kp = n.get_positive("kp", g.kp);
  g.kv = n.get_positive("kv", g.kv);
  g.kr = n.get_positive("kr", g.kr);
  g.kw = n.get_positive("kw", g.kw);
  if (auto v = n.find("force_gain")) g.force_gain = v->as_in(0, 10, false, false);
  g.break_ramp = n.get_positive("break_ramp", g.break_ramp);
  g.withdraw = n.get_positive("withdraw", g.withdraw);
  if (auto v = n.find("friction_margin")) g.friction_margin = v->as_in(0, 1, true, false);
  if (auto v = n.find("alpha")) g.alpha = v->as_in(0, 1, true, true);
  if (auto v = n.find("dead_band")) g.dead_band = v->as_in(0, 1, true, false);
  if (auto v = n.find("max_iterations")) {
    g.max_iterations = v->as_int();
    if (g.max_iterations < 1 || g.max_iterations > kMaxSigmaIterations)
      v->error("must be in [1, " + std::to_string(kMaxSigmaIterations) + "]");
  }
  if (auto v = n.find("warm_start")) g.warm_start = v->as_bool();
}

void read_hand(const YamlNode& n, std::vector<model::FingerModel>& fingers) {
  n.check_keys({"finger", "fingers"});
  model::FingerModel design;
  read_finger_design(n.at("finger"), design);
  const auto list = n.at("fingers").as_list();
  if (list.empty() || list.size() > 8) n.at("fingers").error("expected 1 to 8 fingers");
  for (const YamlNode& item : list) {
    item.check_keys({"name", "base", "yaw_deg", "initial_joints_deg", "initial_tip"});
    model::FingerModel f = design;
    f.name = item.at("name").as_string();
    f.base_W = position3(item.at("base"));
    f.yaw = item.at("yaw_deg").as_in(-kMaxYawDeg, kMaxYawDeg, false, false, "deg") * kDeg;
    const bool joints = item.has("initial_joints_deg"), tip = item.has("initial_tip");
    if (joints == tip) item.error("give exactly one of initial_joints_deg and initial_tip");
    if (joints) {
      const YamlNode q = item.at("initial_joints_deg");
      f.initial_joints = q.as_vector(3) * kDeg;
      for (int k = 0; k < model::kJointsPerFinger; ++k)
        if (f.initial_joints(k) < f.joints[k].lower || f.initial_joints(k) > f.joints[k].upper)
          q.error("joint " + std::to_string(k + 1) + " is outside its limits");
    } else {
      const YamlNode t = item.at("initial_tip");
      // Elbow up and out, away from the object: the branch the IK starts on.
      const Eigen::Vector3d q_start(0.0, -0.3, 1.8);
      Eigen::Vector3d q;
      if (!model::FingerKinematics(f).inverse(vec3(t), q_start, q, 1e-6))
        t.error("the fingertip cannot reach this point within the joint limits");
      f.initial_joints = q;
    }
    fingers.push_back(f);
  }
}

}  // namespace

namespace {

constexpr long kMaxPhysicsSteps = 10'000'000;  // minutes of wall time headless
constexpr std::size_t kMaxCameras = 8;
constexpr double kMaxFps = 1000;
constexpr double kMaxFrames = 100'000;

bool whole(double x) { return std::abs(x - std::round(x)) <= 1e-9 * std::max(1.0, std::abs(x)); }

// After defaults: the period is a whole number of physics steps, the duration a whole
// number of periods, and the run within kMaxPhysicsSteps. The error names the key that
// the file set (the period, else the time step), or the duration.
void check_timing(const Scenario& s, const YamlNode& duration,
                  const std::optional<YamlNode>& time_step, const std::optional<YamlNode>& period) {
  const double h = s.world.physics.time_step, T = s.control.period;
  const double steps = T / h;
  if (!whole(steps) || std::round(steps) < 1) {
    const std::string why = "control.period " + format_number(T) +
                            " s must be a whole number of physics steps (time_step " +
                            format_number(h) + " s)";
    if (period)
      period->error("must be a whole number of physics steps (time_step " + format_number(h) +
                    " s)");
    if (time_step) time_step->error(why + "; set control.period too");
    duration.error(why);
  }
  const double periods = s.duration / T;
  if (periods > static_cast<double>(kMaxPhysicsSteps) / std::round(steps))
    duration.error("at most " + std::to_string(kMaxPhysicsSteps) + " physics steps (" +
                   format_number(kMaxPhysicsSteps * h) + " s at time_step " + format_number(h) +
                   " s)");
  if (!whole(periods) || std::round(periods) < 1)
    duration.error("must be a whole number of control periods (" + format_number(T) + " s)");
}

// 8 hex digits of FNV-1a over the overrides, in order.
std::string overrides_tag(const std::vector<std::string>& overrides) {
  std::uint64_t h = 1469598103934665603ull;
  for (const std::string& o : overrides)
    for (unsigned char c : o + '\n') h = (h ^ c) * 1099511628211ull;
  char buf[9];
  std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(h ^ (h >> 32)));
  return buf;
}

Scenario read_scenario(YamlNode root, const std::string& path,
                       const std::vector<std::string>& overrides) {
  root.require_map();
  root.apply_overrides(overrides);
  root.check_keys({"name", "duration", "physics", "support", "object", "hand", "control",
                   "timeline", "output", "render"});
  Scenario s;
  s.file = path;
  s.name = root.at("name").as_string();
  check_plain_name(root.at("name"), s.name);
  const YamlNode duration = root.at("duration");
  s.duration = duration.as_positive();
  model::WorldModel& w = s.world;
  const std::optional<YamlNode> physics = root.find("physics");
  if (physics) read_physics(*physics, w.physics);

  if (auto n = root.find("support")) {
    n->check_keys({"size", "position", "friction"});
    if (auto v = n->find("size")) w.support.size = size3(*v);
    if (auto v = n->find("position")) w.support.position_W = position3(*v);
    if (auto v = n->find("friction")) w.support.friction = friction(*v);
  }
  const YamlNode obj = root.at("object");
  obj.check_keys({"size", "mass", "position", "yaw_deg", "friction"});
  w.box.size = size3(obj.at("size"));
  w.box.mass = mass(obj.at("mass"));
  w.box.position_W = position3(obj.at("position"));
  if (auto v = obj.find("yaw_deg"))
    w.box.yaw = v->as_in(-kMaxYawDeg, kMaxYawDeg, false, false, "deg") * kDeg;
  if (auto v = obj.find("friction")) w.box.friction = friction(*v);

  read_hand(root.at("hand"), w.fingers);
  const int num_fingers = static_cast<int>(w.fingers.size());

  const std::optional<YamlNode> control = root.find("control");
  if (const auto& c = control) {
    c->check_keys(
        {"period", "controller", "joint_kp", "joint_kd", "press_force", "force_ramp", "grasp"});
    control::ControlConfig& cc = s.control;
    if (auto p = c->find("period")) cc.period = p->as_positive();
    if (auto k = c->find("controller"))
      cc.controller = k->as_enum<control::ControllerKind>(control::kControllerNames);
    cc.joint_kp = c->get_positive("joint_kp", cc.joint_kp);
    if (auto k = c->find("joint_kd")) cc.joint_kd = k->as_in(0, 1e6, false, false);
    if (auto f = c->find("press_force")) cc.press_force_W = vec3(*f);
    cc.force_ramp = c->get_positive("force_ramp", cc.force_ramp);
    if (auto g = c->find("grasp")) read_grasp(*g, cc.grasp);
  }
  check_timing(s, duration, physics ? physics->find("time_step") : std::nullopt,
               control ? control->find("period") : std::nullopt);
  // Events fire at the start of a control period: the last one starts here.
  const double last_period_start = (s.control_periods() - 1) * s.control.period;

  if (auto t = root.find("timeline")) {
    double last = 0;
    for (const YamlNode& e : t->as_list()) {
      e.check_keys({"time", "event", "finger"});
      control::TimelineEvent ev;
      const YamlNode time = e.at("time");
      ev.time = time.as_in(0, s.duration, false, false);
      if (ev.time < last) time.error("events must be in time order");
      if (ev.time > last_period_start + kTimeTolerance)
        time.error("never fires: events fire at the start of a control period, the last at t = " +
                   format_number(last_period_start) + " s");
      last = ev.time;
      ev.event = e.at("event").as_enum<control::Event>(control::kEventNames);
      if (control::event_has_finger(ev.event)) {
        const YamlNode finger = e.at("finger");
        ev.finger = finger.as_int() - 1;
        if (ev.finger < 0 || ev.finger >= num_fingers)
          finger.error("no finger " + std::to_string(ev.finger + 1) + " (the hand has " +
                       std::to_string(num_fingers) + ")");
      } else if (e.has("finger")) {
        e.at("finger").error(std::string("'") + to_string(ev.event) +
                             "' concerns the whole hand, not a finger");
      }
      s.timeline.push_back(ev);
    }
  }
  for (double f : {0.1, 0.4, 0.7, 0.97}) s.render.snapshots.push_back(f * s.duration);
  if (auto r = root.find("render")) {
    r->check_keys({"enabled", "fps", "arrow_scale", "cameras", "snapshots"});
    if (auto sn = r->find("snapshots")) {
      s.render.snapshots.clear();
      for (const YamlNode& t : sn->as_list()) {
        s.render.snapshots.push_back(t.as_in(0, s.duration, false, false));
        if (s.render.snapshots.size() > 1 &&
            s.render.snapshots.back() < s.render.snapshots[s.render.snapshots.size() - 2])
          t.error("snapshot times must be in order");
      }
      if (s.render.snapshots.size() > 4) sn->error("at most 4 snapshots (one per panel)");
    }
    if (auto e = r->find("enabled")) s.render.enabled = e->as_bool();
    if (auto f = r->find("fps")) {
      s.render.fps = f->as_in(0, kMaxFps, true, false);
      if (s.render.enabled && s.duration * s.render.fps > kMaxFrames)
        f->error("at most " + format_number(kMaxFrames) + " frames per camera (duration x fps)");
    }
    if (auto a = r->find("arrow_scale"))
      s.render.arrow_scale = a->as_in(0, kMaxLength, true, false);
    if (auto list = r->find("cameras")) {
      s.render.cameras.clear();
      const auto cameras = list->as_list();
      if (cameras.size() > kMaxCameras)
        list->error("at most " + std::to_string(kMaxCameras) + " cameras");
      for (const YamlNode& c : cameras) {
        c.check_keys({"name", "position", "target", "fov_deg", "width", "height"});
        render::Camera cam;
        cam.name = c.at("name").as_string();
        check_plain_name(c.at("name"), cam.name);
        for (const auto& other : s.render.cameras)
          if (other.name == cam.name) c.at("name").error("two cameras named '" + cam.name + "'");
        if (auto v = c.find("position")) cam.position_W = vec3(*v);
        if (auto v = c.find("target")) cam.target_W = vec3(*v);
        if (auto v = c.find("fov_deg")) cam.fov_deg = v->as_double();
        if (auto v = c.find("width")) cam.width = v->as_int();
        if (auto v = c.find("height")) cam.height = v->as_int();
        if (const std::string why = render::camera_problem(cam); !why.empty()) c.error(why);
        s.render.cameras.push_back(cam);
      }
      if (s.render.cameras.empty()) list->error("at least one camera");
    }
  }
  // Each set of overrides has its own default directory, so variants never share one.
  s.output_dir = "runs/" + s.name + (overrides.empty() ? "" : "-set-" + overrides_tag(overrides));
  if (auto o = root.find("output")) {
    o->check_keys({"dir"});
    if (auto d = o->find("dir")) s.output_dir = d->as_string();
  }
  return s;
}

}  // namespace

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  return read_scenario(YamlNode::load_file(path), path, overrides);
}

Scenario parse_scenario(const std::string& text, const std::string& name,
                        const std::vector<std::string>& overrides) {
  return read_scenario(YamlNode::parse(text, name), name, overrides);
}

namespace {

// The shortest text that reads back as the same double.
std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void emit_vec(YAML::Emitter& out, const Eigen::Vector3d& v) {
  out << YAML::Flow << YAML::BeginSeq << num(v.x()) << num(v.y()) << num(v.z()) << YAML::EndSeq;
}

}  // namespace

std::string resolved_yaml(const Scenario& s) {
  YAML::Emitter out;
  const model::WorldModel& w = s.world;
  const model::PhysicsModel& p = w.physics;
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << s.name;
  out << YAML::Key << "duration" << YAML::Value << num(s.duration);
  out << YAML::Key << "physics" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "time_step" << YAML::Value << num(p.time_step);
  out << YAML::Key << "gravity" << YAML::Value << num(p.gravity);
  out << YAML::Key << "contact_stiffness" << YAML::Value << num(p.contact_stiffness);
  out << YAML::Key << "contact_damping" << YAML::Value << num(p.contact_damping);
  out << YAML::Key << "surface_layer" << YAML::Value << num(p.surface_layer);
  out << YAML::Key << "max_correcting_velocity" << YAML::Value << num(p.max_correcting_velocity);
  out << YAML::Key << "stepper" << YAML::Value
      << (p.stepper == model::Stepper::kStep ? "step" : "quickstep");
  out << YAML::Key << "quickstep_iterations" << YAML::Value << p.quickstep_iterations;
  out << YAML::Key << "max_contacts_per_pair" << YAML::Value << p.max_contacts_per_pair;
  out << YAML::Key << "max_speed" << YAML::Value << num(p.max_speed);
  out << YAML::EndMap;
  out << YAML::Key << "support" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "size" << YAML::Value;
  emit_vec(out, w.support.size);
  out << YAML::Key << "position" << YAML::Value;
  emit_vec(out, w.support.position_W);
  out << YAML::Key << "friction" << YAML::Value << num(w.support.friction) << YAML::EndMap;
  out << YAML::Key << "object" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "size" << YAML::Value;
  emit_vec(out, w.box.size);
  out << YAML::Key << "mass" << YAML::Value << num(w.box.mass);
  out << YAML::Key << "position" << YAML::Value;
  emit_vec(out, w.box.position_W);
  out << YAML::Key << "yaw_deg" << YAML::Value << num(w.box.yaw / kDeg);
  out << YAML::Key << "friction" << YAML::Value << num(w.box.friction) << YAML::EndMap;

  out << YAML::Key << "hand" << YAML::Value << YAML::BeginMap;
  const model::FingerModel& d = w.fingers.front();
  out << YAML::Key << "finger" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "joints" << YAML::Value << YAML::BeginSeq;
  for (const auto& j : d.joints) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "anchor" << YAML::Value;
    emit_vec(out, j.anchor);
    out << YAML::Key << "axis" << YAML::Value;
    emit_vec(out, j.axis);
    out << YAML::Key << "limits_deg" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << num(j.lower / kDeg) << num(j.upper / kDeg) << YAML::EndSeq;
    out << YAML::Key << "torque_limit" << YAML::Value << num(j.torque_limit) << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::Key << "links" << YAML::Value << YAML::BeginSeq;
  for (const auto& l : d.links) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "from" << YAML::Value;
    emit_vec(out, l.from);
    out << YAML::Key << "to" << YAML::Value;
    emit_vec(out, l.to);
    out << YAML::Key << "radius" << YAML::Value << num(l.radius);
    out << YAML::Key << "mass" << YAML::Value << num(l.mass) << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::Key << "tip" << YAML::Value << YAML::Flow << YAML::BeginMap
      << YAML::Key << "position" << YAML::Value;
  emit_vec(out, d.tip_F);
  out << YAML::Key << "radius" << YAML::Value << num(d.tip_radius);
  out << YAML::Key << "mass" << YAML::Value << num(d.tip_mass) << YAML::EndMap;
  out << YAML::Key << "knuckle" << YAML::Value
      << (d.knuckle == model::Knuckle::kAuto        ? "auto"
          : d.knuckle == model::Knuckle::kUniversal ? "universal"
                                                    : "hinges");
  out << YAML::EndMap;  // finger
  out << YAML::Key << "fingers" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : w.fingers) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << f.name;
    out << YAML::Key << "base" << YAML::Value;
    emit_vec(out, f.base_W);
    out << YAML::Key << "yaw_deg" << YAML::Value << num(f.yaw / kDeg);
    out << YAML::Key << "initial_joints_deg" << YAML::Value;
    emit_vec(out, f.initial_joints / kDeg);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;  // hand

  const control::ControlConfig& c = s.control;
  out << YAML::Key << "control" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "period" << YAML::Value << num(c.period);
  out << YAML::Key << "controller" << YAML::Value << to_string(c.controller);
  out << YAML::Key << "joint_kp" << YAML::Value << num(c.joint_kp);
  out << YAML::Key << "joint_kd" << YAML::Value << num(c.joint_kd);
  out << YAML::Key << "press_force" << YAML::Value;
  emit_vec(out, c.press_force_W);
  out << YAML::Key << "force_ramp" << YAML::Value << num(c.force_ramp);
  const control::GraspConfig& g = c.grasp;
  out << YAML::Key << "grasp" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "clearance" << YAML::Value << num(g.clearance);
  out << YAML::Key << "close_force" << YAML::Value << num(g.close_force);
  out << YAML::Key << "squeeze_ramp" << YAML::Value << num(g.squeeze_ramp);
  out << YAML::Key << "target_position" << YAML::Value;
  emit_vec(out, g.target_position_W);
  out << YAML::Key << "target_yaw_deg" << YAML::Value << num(g.target_yaw / kDeg);
  out << YAML::Key << "lift_duration" << YAML::Value << num(g.lift_duration);
  out << YAML::Key << "kp" << YAML::Value << num(g.kp);
  out << YAML::Key << "kv" << YAML::Value << num(g.kv);
  out << YAML::Key << "kr" << YAML::Value << num(g.kr);
  out << YAML::Key << "kw" << YAML::Value << num(g.kw);
  out << YAML::Key << "force_gain" << YAML::Value << num(g.force_gain);
  out << YAML::Key << "break_ramp" << YAML::Value << num(g.break_ramp);
  out << YAML::Key << "withdraw" << YAML::Value << num(g.withdraw);
  out << YAML::Key << "friction_margin" << YAML::Value << num(g.friction_margin);
  out << YAML::Key << "alpha" << YAML::Value << num(g.alpha);
  out << YAML::Key << "dead_band" << YAML::Value << num(g.dead_band);
  out << YAML::Key << "max_iterations" << YAML::Value << g.max_iterations;
  out << YAML::Key << "warm_start" << YAML::Value << g.warm_start;
  out << YAML::EndMap << YAML::EndMap;
  out << YAML::Key << "timeline" << YAML::Value << YAML::BeginSeq;
  for (const auto& e : s.timeline) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "time" << YAML::Value << num(e.time)
        << YAML::Key << "event" << YAML::Value << to_string(e.event);
    if (e.finger >= 0) out << YAML::Key << "finger" << YAML::Value << e.finger + 1;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "output" << YAML::Value << YAML::BeginMap << YAML::Key << "dir" << YAML::Value
      << s.output_dir << YAML::EndMap;
  const RenderConfig& rc = s.render;
  out << YAML::Key << "render" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "enabled" << YAML::Value << rc.enabled;
  out << YAML::Key << "fps" << YAML::Value << num(rc.fps);
  out << YAML::Key << "arrow_scale" << YAML::Value << num(rc.arrow_scale);
  out << YAML::Key << "cameras" << YAML::Value << YAML::BeginSeq;
  for (const render::Camera& cam : rc.cameras) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << cam.name;
    out << YAML::Key << "position" << YAML::Value;
    emit_vec(out, cam.position_W);
    out << YAML::Key << "target" << YAML::Value;
    emit_vec(out, cam.target_W);
    out << YAML::Key << "fov_deg" << YAML::Value << num(cam.fov_deg);
    out << YAML::Key << "width" << YAML::Value << cam.width;
    out << YAML::Key << "height" << YAML::Value << cam.height << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "snapshots" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double t : rc.snapshots) out << num(t);
  out << YAML::EndSeq << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace handsim::scenario
