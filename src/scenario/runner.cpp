#include "handsim/scenario/runner.h"

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <system_error>

#include <nlohmann/json.hpp>

#include "handsim/control/controller.h"
#include "handsim/render/renderer.h"
#include "handsim/scenario/run_dir.h"
#include "handsim/scenario/scene_view.h"
#include "handsim/sim/world.h"
#include "video.h"

namespace handsim::scenario {
namespace fs = std::filesystem;
namespace {

// Writes `text` to `path` through a temporary file and a rename: readers never see half.
void write_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw WriteError(tmp.string() + ": cannot write: " + std::strerror(errno));
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const int err = errno;
  if (std::fclose(f) != 0 || !written)
    throw WriteError(tmp.string() + ": cannot write: " + std::strerror(written ? errno : err));
  fs::rename(tmp, path);
}

// A CSV row built in a fixed buffer: no allocation per period.
class Row {
 public:
  // As printf's %.10g (the standard defines to_chars so), at a fraction of its cost.
  void number(double v) {
    sep();
    const auto r = std::to_chars(buf_ + n_, end(), v, std::chars_format::general, 10);
    if (r.ec != std::errc()) throw std::length_error("log row longer than its buffer");
    n_ = static_cast<int>(r.ptr - buf_);
  }
  void blank() { sep(); }
  void text(const char* s) {
    sep();
    const std::size_t len = std::strlen(s);
    if (len > static_cast<std::size_t>(end() - (buf_ + n_)))
      throw std::length_error("log row longer than its buffer");
    std::memcpy(buf_ + n_, s, len);
    n_ += static_cast<int>(len);
  }
  void write(std::FILE* f) {
    buf_[n_++] = '\n';
    std::fwrite(buf_, 1, n_, f);
    n_ = 0;
    first_ = true;
  }

 private:
  void sep() {
    if (!first_) {
      if (buf_ + n_ == end()) throw std::length_error("log row longer than its buffer");
      buf_[n_++] = ',';
    }
    first_ = false;
  }
  char* end() { return buf_ + sizeof buf_ - 1; }  // one byte kept for the newline
  char buf_[8192];
  int n_ = 0;
  bool first_ = true;
};

void progress_bar(double fraction) {
  const int width = 40;
  const int filled = static_cast<int>(fraction * width);
  std::fprintf(stderr, "\r[%.*s%*s] %3.0f%%", filled, "########################################",
               width - filled, "", 100 * fraction);
  std::fflush(stderr);
}

}  // namespace

std::vector<std::string> log_columns(int num_fingers) {
  std::vector<std::string> c = {
      "t",      "phase",  "obj_x",      "obj_y",    "obj_z",        "obj_qw",     "obj_qx",
      "obj_qy", "obj_qz", "des_x",      "des_y",    "des_z",        "des_qw",     "des_qx",
      "des_qy", "des_qz", "iterations", "solve_us", "solve_status", "support_fz", "link_contacts"};
  for (int k = 1; k <= num_fingers; ++k) {
    const std::string f = "f" + std::to_string(k) + "_";
    for (const char* s : {"contact", "des_x", "des_y", "des_z", "meas_x", "meas_y", "meas_z",
                          "sigma", "n_x", "n_y", "n_z", "q1", "q2", "q3"})
      c.push_back(f + s);
  }
  return c;
}

RunSummary run_scenario(const Scenario& sc, const RunOptions& options) {
  RunSummary summary;
  const fs::path requested =
      options.out_dir.empty() ? fs::path(sc.output_dir) : fs::path(options.out_dir);
  summary.out_dir = requested.string();
  // Everything is written into the staging directory and moved to `requested` at the end.
  RunDirectory out_dir(requested, options.force);
  const fs::path dir = out_dir.staging();
  const fs::path partial = dir / "log.csv.partial";
  const fs::path frames_dir = dir / "frames";
  const bool rendering = options.render && sc.render.enabled;
  // One renderer per camera (each has its image size), frames in frames/<camera>/.
  std::vector<std::unique_ptr<render::Renderer>> renderers;
  if (rendering) {
    for (const render::Camera& cam : sc.render.cameras) {
      std::error_code ec;
      fs::create_directories(frames_dir / cam.name, ec);
      if (ec)
        throw OutputError((frames_dir / cam.name).string() +
                          ": cannot create directory: " + ec.message());
      renderers.push_back(std::make_unique<render::Renderer>(cam.width, cam.height));
    }
  }
  render::Scene view;
  render::Image image, sheet;
  double next_frame_t = 0;
  std::size_t next_snapshot = 0;
  if (rendering) {
    sheet.width = sc.render.cameras.front().width;
    sheet.height = sc.render.cameras.front().height;
    sheet.rgb.assign(static_cast<std::size_t>(sheet.width) * sheet.height * 3, 255);
  }
  write_atomically(dir / "scenario.yaml",
                   "# " + sc.file + " as run: every value resolved (handsim run can replay it)\n" +
                       resolved_yaml(sc));

  // Closed on every path out, an exception included (the staging directory then goes).
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> log_file(std::fopen(partial.c_str(), "wb"),
                                                                 &std::fclose);
  std::FILE* log = log_file.get();
  if (log == nullptr)
    throw WriteError(partial.string() + ": cannot write: " + std::strerror(errno));
  const int num_fingers = static_cast<int>(sc.world.fingers.size());
  {
    std::string header;
    for (const auto& c : log_columns(num_fingers)) header += (header.empty() ? "" : ",") + c;
    header += "\n";
    std::fputs(header.c_str(), log);
  }

  sim::World world(sc.world);
  auto controller = control::make_controller(sc.control, sc.world);
  control::ControlOutput out;
  out.fingers.resize(num_fingers);
  // Whole numbers, as the loader checked.
  const int steps_per_period = sc.steps_per_period();
  const long periods = sc.control_periods();
  std::size_t next_event = 0;
  Row row;
  using Clock = std::chrono::steady_clock;
  const auto wall0 = Clock::now();
  double controller_s = 0;
  summary.status = RunStatus::kCompleted;

  const model::Sensors* s = &world.sensors();
  for (long p = 0; p < periods; ++p) {
    const double t = p * sc.control.period;
    while (next_event < sc.timeline.size() && sc.timeline[next_event].time <= t + kTimeTolerance)
      controller->on_event(sc.timeline[next_event++]);
    const auto c0 = Clock::now();
    controller->update(t, *s, out);
    controller_s += std::chrono::duration<double>(Clock::now() - c0).count();
    world.begin_period();
    bool diverged = false;
    for (int k = 0; k < steps_per_period && !diverged; ++k) {
      // The finger servo closes the joint loop at the physics rate.
      for (int f = 0; f < num_fingers; ++f) {
        Eigen::Vector3d q, qd;
        world.joint_state(f, q, qd);
        world.set_torques(f, control::servo_torque(out.fingers[f], q, qd));
      }
      diverged = world.step() == sim::StepStatus::kDiverged;
    }
    if (diverged) {
      summary.status = RunStatus::kDiverged;
      summary.message = world.divergence_message();
      break;  // the rows so far are complete; this period's is not written
    }
    s = &world.sensors();
    ++summary.control_periods;

    // One row: the command held over the period, what was measured over it, the pose at
    // its end.
    row.number(world.time());
    row.text(to_string(out.phase));
    row.number(s->p_WO.x());
    row.number(s->p_WO.y());
    row.number(s->p_WO.z());
    row.number(s->q_WO.w());
    row.number(s->q_WO.x());
    row.number(s->q_WO.y());
    row.number(s->q_WO.z());
    if (out.has_desired_pose) {
      for (int i = 0; i < 3; ++i) row.number(out.p_des_W(i));
      row.number(out.q_des_W.w());
      row.number(out.q_des_W.x());
      row.number(out.q_des_W.y());
      row.number(out.q_des_W.z());
    } else {
      for (int i = 0; i < 7; ++i) row.blank();
    }
    row.number(out.iterations);
    row.number(out.solve_us);
    row.text(out.solve_status);
    row.number(s->support_force_W.z());
    row.number(s->link_contacts);
    for (int f = 0; f < num_fingers; ++f) {
      const model::FingerSensors& fsn = s->fingers[f];
      const control::FingerCommand& cmd = out.fingers[f];
      row.number(fsn.in_contact ? 1 : 0);
      for (int i = 0; i < 3; ++i) {
        if (cmd.has_desired_force)
          row.number(cmd.desired_force_W(i));
        else
          row.blank();
      }
      for (int i = 0; i < 3; ++i) row.number(fsn.force_W(i));
      row.number(cmd.sigma);
      for (int i = 0; i < 3; ++i) row.number(fsn.normal_W(i));  // inward, last contact
      for (int i = 0; i < 3; ++i) row.number(fsn.q(i));
    }
    row.write(log);
    const bool snapshot = rendering && next_snapshot < sc.render.snapshots.size() &&
                          next_snapshot < 4 &&
                          world.time() + kTimeTolerance >= sc.render.snapshots[next_snapshot];
    if (rendering && (world.time() + kTimeTolerance >= next_frame_t || snapshot)) {
      const auto r0 = Clock::now();
      describe(world, *s, out, world.time() / sc.duration, sc.render.arrow_scale, view);
      const auto r1 = Clock::now();
      const bool frame = world.time() + kTimeTolerance >= next_frame_t;
      double png_s = 0;
      for (std::size_t c = 0; c < renderers.size(); ++c) {
        if (c > 0 && !frame) break;  // snapshots come from the first camera only
        renderers[c]->render(view, sc.render.cameras[c], image);
        if (c == 0 && snapshot) put_panel(image, static_cast<int>(next_snapshot++), sheet);
        if (frame) {
          const auto p0 = Clock::now();
          char name[32];
          std::snprintf(name, sizeof name, "frame_%05ld.png", summary.frames);
          render::write_png((frames_dir / sc.render.cameras[c].name / name).string(), image);
          png_s += std::chrono::duration<double>(Clock::now() - p0).count();
        }
      }
      const auto r2 = Clock::now();
      if (frame) {
        ++summary.frames;
        next_frame_t += 1.0 / sc.render.fps;
      }
      summary.scene_s += std::chrono::duration<double>(r1 - r0).count();
      summary.draw_s += std::chrono::duration<double>(r2 - r1).count() - png_s;
      summary.png_s += png_s;
    }
    if (options.progress && (p % 10 == 0 || p + 1 == periods)) progress_bar((p + 1.0) / periods);
  }
  if (options.progress) std::fputc('\n', stderr);
  const bool write_ok = std::fflush(log) == 0 && !std::ferror(log);
  const int write_err = errno;
  if (!write_ok) throw WriteError(partial.string() + ": cannot write: " + std::strerror(write_err));
  fs::rename(partial, dir / "log.csv");
  if (rendering && next_snapshot > 0) render::write_png((dir / "snapshots.png").string(), sheet);
  std::string video = "off";
  if (rendering && summary.frames > 0) {
    const VideoResult v =
        encode_video(frames_dir / sc.render.cameras.front().name, sc.render.fps, dir);
    video = to_string(v.status);
    summary.video = v.status == VideoResult::Status::kWritten;
    summary.video_message = v.message;
  }

  summary.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  summary.simulated_s = world.time();
  summary.physics_steps = world.steps();
  summary.controller_s = controller_s;
  summary.counters = world.counters();

  // Invalid UTF-8 (a message quoting a file) is replaced, so that the file always parses.
  nlohmann::ordered_json j;
  j["status"] = to_string(summary.status);
  j["message"] = summary.message;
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
  j["frames"] = summary.frames;
  j["render_s"] = {{"scene", summary.scene_s}, {"draw", summary.draw_s}, {"png", summary.png_s}};
  j["video"] = video;
  if (!summary.video_message.empty()) j["video_message"] = summary.video_message;
  write_atomically(dir / "summary.json",
                   j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  out_dir.commit();
  return summary;
}

}  // namespace handsim::scenario
