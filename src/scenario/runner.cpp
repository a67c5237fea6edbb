#include "handsim/scenario/runner.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "criteria_json.h"
#include "handsim/control/controller.h"
#include "handsim/scenario/report.h"
#include "handsim/scenario/run_dir.h"
#include "handsim/scenario/scene_view.h"
#include "handsim/scenario/simulation_loop.h"
#include "handsim/sim/world.h"
#include "run_sinks.h"

namespace handsim::scenario {
namespace fs = std::filesystem;
namespace {

void progress_bar(double fraction) {
  const int width = 40;
  const int filled = static_cast<int>(fraction * width);
  std::fprintf(stderr, "\r[%.*s%*s] %3.0f%%", filled, "########################################",
               width - filled, "", 100 * fraction);
  std::fflush(stderr);
}

}  // namespace

// ---- Unplanned contacts ----

UnplannedPlaces::UnplannedPlaces(const std::vector<model::FingerModel>& fingers)
    : on_palm_(fingers.size(), 0), on_support_(fingers.size(), 0) {
  for (std::size_t f = 0; f < fingers.size(); ++f) {
    names_.push_back(fingers[f].name);
    links_.emplace_back(fingers[f].links.size(), 0);
    fingers_.emplace_back(fingers.size(), 0);
  }
}

void UnplannedPlaces::count(const model::Sensors& s) {
  palm_ += s.palm_on_object;
  for (std::size_t f = 0; f < s.fingers.size() && f < names_.size(); ++f) {
    const model::FingerSensors& fs = s.fingers[f];
    for (std::size_t k = 0; k < links_[f].size(); ++k)
      links_[f][k] += (fs.links_on_object >> k) & 1u;
    for (std::size_t g = f; g < names_.size(); ++g)
      fingers_[f][g] += (fs.fingers_touching >> g) & 1u;
    on_palm_[f] += fs.touches_palm;
    on_support_[f] += fs.on_support;
  }
}

std::vector<std::pair<std::string, long>> UnplannedPlaces::named() const {
  std::vector<std::pair<std::string, long>> out;
  const auto add = [&](std::string name, long periods) {
    if (periods > 0) out.emplace_back(std::move(name), periods);
  };
  for (std::size_t f = 0; f < names_.size(); ++f)
    for (std::size_t k = 0; k < links_[f].size(); ++k)
      add(names_[f] + ".link" + std::to_string(k + 1), links_[f][k]);
  add("palm", palm_);
  for (std::size_t f = 0; f < names_.size(); ++f)
    for (std::size_t g = f; g < names_.size(); ++g)
      add(names_[f] + "-" + names_[g], fingers_[f][g]);
  for (std::size_t f = 0; f < names_.size(); ++f) add(names_[f] + "-palm", on_palm_[f]);
  for (std::size_t f = 0; f < names_.size(); ++f) add(names_[f] + "-support", on_support_[f]);
  return out;
}

// ---- summary.json ----

std::string summary_json(const Scenario& sc, const RunSummary& summary) {
  nlohmann::ordered_json j;
  j["status"] = to_string(summary.status);
  j["message"] = summary.message;
  if (summary.grasp_lost_t >= 0)
    j["grasp_lost_t"] = summary.grasp_lost_t;
  else
    j["grasp_lost_t"] = nullptr;
  j["scenario"] = sc.name;
  j["simulated_s"] = summary.simulated_s;
  j["physics_steps"] = summary.physics_steps;
  j["control_periods"] = summary.control_periods;
  j["wall_s"] = summary.wall_s;
  j["real_time_factor"] = summary.wall_s > 0 ? summary.simulated_s / summary.wall_s : 0.0;
  j["controller_s"] = summary.controller_s;
  j["dropped_contacts"] = summary.counters.dropped_contacts;
  j["capped_contacts"] = summary.counters.capped_contacts;
  j["ode_messages"] = summary.counters.ode_messages;
  j["contact_friction_ratio_max"] = summary.counters.max_friction_ratio;
  j["friction_resolved_steps"] = summary.counters.resolved_steps;
  j["friction_unresolved_steps"] = summary.counters.unresolved_steps;
  // Per finger, in mm.
  auto per_finger_mm = [](const std::vector<double>& m) {
    nlohmann::ordered_json v = nlohmann::ordered_json::object();
    for (std::size_t f = 0; f < m.size(); ++f) v["f" + std::to_string(f + 1)] = 1e3 * m[f];
    return v;
  };
  j["contact_travel_mm"] = per_finger_mm(summary.contact_travel_m);
  j["slip_mm"] = per_finger_mm(summary.slip_m);
  // Control periods by the solver that gave their forces ("none": no solve, or held).
  nlohmann::ordered_json from;
  for (std::size_t k = 0; k < control::kForcesFromNames.size(); ++k)
    from[k == 0 ? "none" : control::kForcesFromNames[k]] = summary.forces_from[k];
  j["solver_periods"] = from;
  // Control periods that ended with a contact no controller plans.
  nlohmann::ordered_json places = nlohmann::ordered_json::object();
  for (const auto& [place, periods] : summary.unplanned_places.named()) places[place] = periods;
  j["unplanned_contact_periods"] = {{"link_on_object", summary.link_on_object_periods},
                                    {"finger_on_support", summary.finger_on_support_periods},
                                    {"finger_on_finger", summary.finger_on_finger_periods},
                                    {"by_place", places}};
  j["frames"] = summary.frames;
  // Scene update, drawing and waiting for a free frame slot on the simulation's thread;
  // PNG encoding and feeding ffmpeg on the writer's.
  if (summary.arrow_scale > 0) j["arrow_scale_m_per_N"] = summary.arrow_scale;
  // Each finger's colour in the frames, for plots to use the same.
  nlohmann::ordered_json colors = nlohmann::ordered_json::object();
  for (std::size_t f = 0; f < sc.world.fingers.size(); ++f)
    colors["f" + std::to_string(f + 1)] = hex(finger_color(static_cast<int>(f)));
  j["finger_colors"] = colors;
  j["render_s"] = {{"scene", summary.scene_s},
                   {"draw", summary.draw_s},
                   {"wait", summary.frame_wait_s},
                   {"png", summary.png_s},
                   {"video", summary.video_s}};
  j["video"] = summary.video_status;
  if (!summary.video_message.empty()) j["video_message"] = summary.video_message;
  if (!summary.criteria_json.empty()) {
    j["criteria_s"] = summary.criteria_s;
    j["criteria"] = nlohmann::ordered_json::parse(summary.criteria_json);
  }
  // Invalid UTF-8 (a message quoting a file) is replaced, so that the file always parses.
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::vector<std::string> log_columns(const std::vector<model::FingerModel>& fingers) {
  std::vector<std::string> names;
  for (const Column& c : kColumns) names.push_back(c.name);
  for (std::size_t k = 1; k <= fingers.size(); ++k) {
    const std::string f = "f" + std::to_string(k) + "_";
    for (const FingerColumn& c : kFingerColumns) names.push_back(f + c.name);
    for (int j = 1; j <= fingers[k - 1].dof(); ++j) names.push_back(f + "q" + std::to_string(j));
  }
  return names;
}

RunSummary run_scenario(const Scenario& sc, const RunOptions& options) {
  RunSummary summary;
  summary.unplanned_places = UnplannedPlaces(sc.world.fingers);
  // Everything is written into the staging directory and moved to `requested` at the end.
  std::optional<RunDirectory> out_dir;
  fs::path dir;
  if (options.write_files) {
    const fs::path requested =
        options.out_dir.empty() ? fs::path(sc.output_dir) : fs::path(options.out_dir);
    summary.out_dir = requested.string();
    out_dir.emplace(requested, options.force);
    dir = out_dir->staging();
  }
  // The run's outputs, fed every period and finished after the last in this order.
  std::vector<std::unique_ptr<RunSink>> sinks;
  std::unique_ptr<FrameSink> frames;
  if (options.write_files && options.render && sc.render.enabled)
    frames = std::make_unique<FrameSink>(sc, dir, options.frames);
  if (options.write_files)
    write_atomically(dir / "scenario.yaml",
                     "# " + sc.file +
                         " as run: every value resolved (handsim run can replay it)\n" +
                         resolved_yaml(sc));
  const int num_fingers = static_cast<int>(sc.world.fingers.size());
  if (options.write_files) sinks.push_back(std::make_unique<LogSink>(dir, sc.world.fingers));
  const long periods = sc.control_periods();
  // The log in memory: the caller's, or the page's and the criteria's.
  LogTable own_table;
  LogTable* log_table = options.table;
  if (log_table == nullptr && ((options.write_files && options.report) || has_criteria(sc)))
    log_table = &own_table;
  if (log_table != nullptr)
    sinks.push_back(std::make_unique<TableSink>(*log_table, sc.world.fingers, periods));
  sinks.push_back(std::make_unique<TravelSink>(num_fingers));

  sim::World world(sc.world);
  auto controller = control::make_controller(sc.control, sc.world, options.force_method);
  control::ControlOutput out;
  out.fingers.resize(num_fingers);
  SimulationLoop loop(sc, world, *controller);
  if (frames) sinks.push_back(std::move(frames));
  ReplaySink* replay = nullptr;
  if (options.write_files && options.replay) {
    auto r = std::make_unique<ReplaySink>(sc, world);
    replay = r.get();
    sinks.push_back(std::move(r));
  }
  const auto wall0 = Clock::now();
  summary.status = RunStatus::kCompleted;
  for (long p = 0; p < periods; ++p) {
    if (options.wall_limit_s > 0 && seconds_since(wall0) > options.wall_limit_s) {
      char why[120];
      std::snprintf(why, sizeof why, "stopped at t = %.3f s: over the time limit of %g s",
                    world.time(), options.wall_limit_s);
      throw TimeLimitExceeded(why);
    }
    if (!loop.period(p * sc.control.period, out)) {
      summary.status = RunStatus::kDiverged;
      summary.message = world.divergence_message();
      break;  // the rows so far are complete; this period's is not written
    }
    ++summary.control_periods;
    ++summary.forces_from[static_cast<int>(out.forces_from)];
    const model::Sensors& sensed = world.sensors();
    summary.link_on_object_periods += sensed.link_contacts > 0;
    summary.finger_on_support_periods += sensed.finger_support_contacts > 0;
    summary.finger_on_finger_periods += sensed.finger_finger_contacts > 0;
    summary.unplanned_places.count(sensed);
    if (out.grasp_lost() && summary.grasp_lost_t < 0) {
      summary.grasp_lost_t = p * sc.control.period;
      char why[200];
      std::snprintf(why, sizeof why, "grasp lost at t = %.3f s: %s", summary.grasp_lost_t,
                    to_string(out.loss));
      summary.message = why;
    }
    const Period period{world.time(), world.sensors(), out};
    for (const auto& sink : sinks) sink->period(world, period, summary);
    if (options.progress && (p % 10 == 0 || p + 1 == periods)) progress_bar((p + 1.0) / periods);
  }
  if (options.progress) std::fputc('\n', stderr);
  if (summary.status == RunStatus::kCompleted && summary.grasp_lost_t >= 0)
    summary.status = RunStatus::kGraspLost;
  summary.video_status = "off";
  for (const auto& sink : sinks) sink->finish(summary);

  summary.wall_s = seconds_since(wall0);
  summary.controller_s = loop.controller_s();
  summary.simulated_s = world.time();
  summary.physics_steps = world.steps();
  summary.counters = world.counters();
  if (has_criteria(sc)) {
    const auto criteria0 = Clock::now();
    RunFacts facts{summary.status,
                   summary.message,
                   summary.slip_m,
                   summary.finger_on_support_periods,
                   summary.finger_on_finger_periods,
                   summary.unplanned_places.named()};
    const nlohmann::ordered_json c = task_criteria(*log_table, sc, facts);
    summary.criteria_met = c["ok"].get<bool>();
    summary.criteria_json = c.dump();
    summary.criteria_s = seconds_since(criteria0);
  }
  if (options.write_files) {
    std::string replay_json;
    if (replay) {
      replay_json = replay->json(summary.arrow_scale);
      write_atomically(dir / "replay.json", replay_json);
    }
    write_atomically(dir / "summary.json", summary_json(sc, summary));
    if (options.report) {
      ReportInput input;
      input.log = log_table;
      input.lock = false;  // the staging directory is this run's
      input.replay = replay != nullptr;
      if (replay) input.replay_json = &replay_json;
      write_report(dir, input);
    }
    out_dir->commit();
  }
  return summary;
}

}  // namespace handsim::scenario
