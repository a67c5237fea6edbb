#include "handsim/scenario/scene_file.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>

#include "fields.h"
#include "handsim/control/contact_placement.h"
#include "handsim/control/gait_planner.h"
#include "handsim/control/grasp_model.h"
#include "handsim/model/finger_kinematics.h"
#include "handsim/model/link_clearance.h"
#include "handsim/render/renderer.h"
#include "handsim/scenario/grasp_file.h"
#include "mesh_file.h"
#include "urdf_hand.h"
#include "yaml_reader.h"

#include <yaml-cpp/yaml.h>
#include "handsim/model/tolerances.h"
#include "scene_fields_control.h"

namespace handsim::scenario {
namespace {

bool whole(double x) {
  return std::abs(x - std::round(x)) <= model::kCountTolerance * std::max(1.0, std::abs(x));
}

// A finger whose links start inside the object: the first physics steps would throw the
// two apart, and the run would start with contacts no controller planned. The error is at
// the finger's start (initial_tip or initial_joints_deg), else at its item.
void check_start_clear(const model::WorldModel& w, const YamlNode& hand) {
  const std::optional<YamlNode> fingers = hand.find("fingers");
  if (!fingers) return;
  const std::vector<YamlNode> items = fingers->as_list();
  const model::ObjectGeometry geometry(w.object);
  const Eigen::Matrix3d R = control::yaw_rotation(w.object.yaw);
  for (std::size_t k = 0; k < w.fingers.size() && k < items.size(); ++k) {
    const model::FingerKinematics kin(w.fingers[k]);
    const model::LinkClearance gap =
        model::link_clearance(kin, w.fingers[k].initial_joints, geometry, w.object.position_W, R);
    if (!(gap.gap < -control::kInsideTolerance)) continue;
    const std::optional<YamlNode> start = items[k].find("initial_tip")
                                              ? items[k].find("initial_tip")
                                              : items[k].find("initial_joints_deg");
    char what[160];
    std::snprintf(what, sizeof what,
                  "finger %s starts with its link %d %.1f mm inside the object: start it "
                  "clear of the object",
                  w.fingers[k].name.c_str(), gap.link + 1, -1000 * gap.gap);
    (start ? *start : items[k]).error(what);
  }
}

// After defaults: the period is a whole number of physics steps, the duration a whole
// number of periods, and the run within kMaxPhysicsSteps and kMaxSolverSweeps. The error
// names the key that the file set (the period, else the time step; the iterations), or the
// duration.
void check_timing(const Scenario& s, const YamlNode& duration,
                  const std::optional<YamlNode>& time_step, const std::optional<YamlNode>& period,
                  const std::optional<YamlNode>& iterations) {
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
  // The solver's cost: each step's QuickStep sweeps.
  const double sweeps = s.duration / h * s.world.physics.quickstep_iterations;
  if (sweeps > kMaxSolverSweeps) {
    const std::string why = "at most " + format_number(kMaxSolverSweeps) +
                            " physics steps x QuickStep iterations, here " +
                            format_number(s.duration / h) + " x " +
                            std::to_string(s.world.physics.quickstep_iterations);
    if (iterations) iterations->error(why);
    duration.error(why);
  }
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

template <typename A>
void scenario_fields(A& a, Scenario& s, const std::vector<std::string>& overrides) {
  a.field("name", s.name, PlainName{}, Presence::kRequired);
  a.field("duration", s.duration, kSeconds, Presence::kRequired);
  model::WorldModel& w = s.world;
  a.section("physics", [&](auto& p) { fields(p, w.physics); });
  a.section("support", [&](auto& p) { fields(p, w.support); });
  a.section(
      "object", [&](auto& o) { fields(o, w.object); }, Presence::kRequired);
  a.section(
      "hand", [&](auto& h) { hand_fields(h, w.fingers, w.palm); }, Presence::kRequired);
  a.section("collisions", [&](auto& c) {
    c.list("exclude", w.collisions.exclude, Count{.noun = "pairs"},
           [&](auto& item, std::array<std::string, 2>& pair) {
             item.value(pair, BodyPair{w.fingers});
           });
    c.field("finger_friction", w.collisions.finger_friction, kFriction);
  });
  // The controller's object model is the truth unless the file says otherwise.
  if constexpr (A::kReading) s.control.model = control::true_object_model(w.object);
  a.section("control", [&](auto& c) { fields(c, s.control, w); });
  if constexpr (A::kReading) {
    const YamlNode& root = a.node();
    const auto physics = root.find("physics");
    const auto control = root.find("control");
    check_timing(s, root.at("duration"), physics ? physics->find("time_step") : std::nullopt,
                 control ? control->find("period") : std::nullopt,
                 physics ? physics->find("quickstep_iterations") : std::nullopt);
    check_start_clear(w, root.at("hand"));
    // Defaults that depend on the values read so far.
    for (double f : {0.1, 0.4, 0.7, 0.97}) s.render.snapshots.push_back(f * s.duration);
    // Each set of overrides has its own default directory, so variants never share one.
    s.output_dir = "runs/" + s.name + (overrides.empty() ? "" : "-set-" + overrides_tag(overrides));
  }
  a.section("sensors", [&](auto& n) {
    n.field("force_noise", s.sensors.force, Number{.lo = 0, .hi = kMaxForce, .unit = "N"});
    n.field("position_noise", s.sensors.position, Number{.lo = 0, .hi = kMaxLength, .unit = "m"});
    n.field("orientation_noise", s.sensors.orientation, Number{.lo = 0, .hi = 1, .unit = "rad"});
    n.field("seed", s.sensors.seed, Seed{});
  });
  const int fingers = static_cast<int>(w.fingers.size());
  const double last_start = (s.control_periods() - 1) * s.control.period;
  a.list("timeline", s.timeline, Count{.noun = "events"},
         [&](auto& e, control::TimelineEvent& event) {
           event_fields(e, event, s.timeline, s.duration, last_start, fingers);
         });
  if constexpr (A::kReading) add_gait_events(a.node(), s);
  a.section("output", [&](auto& o) { o.field("dir", s.output_dir, Text{}); });
  a.section("render", [&](auto& r) { render_fields(r, s.render, s.duration); });
  a.section("criteria", [&](auto& c) { fields(c, s.criteria); });
}

Scenario read_scenario(YamlNode root, const std::string& path,
                       const std::vector<std::string>& overrides) {
  root.require_map();
  // The hand may come from a file (hand.file, which --set may change first); its keys,
  // and the file's own below them, are then overridden by --set like any other.
  std::vector<std::string> file_sets, other_sets;
  for (const std::string& o : overrides)
    (o.rfind("hand.file=", 0) == 0 ? file_sets : other_sets).push_back(o);
  root.apply_overrides(file_sets);
  root.include_file("hand");
  root.apply_overrides(other_sets);
  Scenario s;
  s.file = path;
  Reader::map(root, [&](auto& a) { scenario_fields(a, s, overrides); });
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

std::string resolved_yaml(const Scenario& scenario) {
  Scenario s = scenario;
  YAML::Emitter out;
  {
    Writer w(out);
    scenario_fields(w, s, {});
  }
  return std::string(out.c_str()) + "\n";
}

std::string scenario_key_table() {
  Scenario s;
  std::vector<KeyDoc> rows;
  DocWriter doc(rows, "");
  scenario_fields(doc, s, {});
  return key_table(rows);
}

}  // namespace handsim::scenario
