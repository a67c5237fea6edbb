#include "handsim/scenario/runner.h"

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <system_error>

#include <nlohmann/json.hpp>

#include "criteria_json.h"
#include "frame_writer.h"
#include "handsim/control/controller.h"
#include "handsim/render/renderer.h"
#include "handsim/scenario/report.h"
#include "handsim/scenario/run_dir.h"
#include "handsim/scenario/scene_view.h"
#include "handsim/scenario/simulation_loop.h"
#include "handsim/sim/world.h"
#include "replay.h"
#include "video.h"

namespace handsim::scenario {
namespace fs = std::filesystem;
namespace {

// Where a log row's cells go: a CSV line (Row) or the in-memory table (TableRow).
class Cells {
 public:
  virtual void number(double v) = 0;
  virtual void blank() = 0;
  virtual void text(const char* s) = 0;  // a static string (a status or phase name)

 protected:
  ~Cells() = default;
};

// A CSV row built in a fixed buffer: no allocation per period.
class Row final : public Cells {
 public:
  // As printf's %.10g (the standard defines to_chars so), at a fraction of its cost.
  void number(double v) override {
    sep();
    const auto r = std::to_chars(buf_ + n_, end(), v, std::chars_format::general, 10);
    if (r.ec != std::errc()) throw std::length_error("log row longer than its buffer");
    n_ = static_cast<int>(r.ptr - buf_);
  }
  void blank() override { sep(); }
  void text(const char* s) override {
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

// A row of LogTable: numbers as they are (not rounded as the CSV's), blanks NaN, text by
// its index in LogTable::words. The table's storage is reserved for the whole run, so a
// row allocates only for a word not seen before.
class TableRow final : public Cells {
 public:
  explicit TableRow(LogTable& table) : table_(table) {}
  void number(double v) override { put(v); }
  void blank() override { put(std::numeric_limits<double>::quiet_NaN()); }
  void text(const char* s) override {
    std::size_t k = 0;
    while (k < table_.words.size() && table_.words[k] != s) ++k;
    if (k == table_.words.size()) table_.words.emplace_back(s);
    table_.text[col_] = true;
    put(static_cast<double>(k));
  }
  void end_row() {
    col_ = 0;
    ++table_.rows;
  }

 private:
  void put(double v) {
    table_.cells.push_back(v);
    ++col_;
  }
  LogTable& table_;
  std::size_t col_ = 0;
};

void progress_bar(double fraction) {
  const int width = 40;
  const int filled = static_cast<int>(fraction * width);
  std::fprintf(stderr, "\r[%.*s%*s] %3.0f%%", filled, "########################################",
               width - filled, "", 100 * fraction);
  std::fflush(stderr);
}

// ---- log.csv: its columns, each with what it writes, in one table. ----

// What one row of the log shows: the command held over the period, what was measured
// over it, and the pose at its end.
struct Period {
  double t;
  const model::Sensors& sensors;
  const control::ControlOutput& out;
};

// A blank cell where the controller has no desired pose.
void desired(Cells& row, const Period& p, double v) {
  if (p.out.has_desired_pose)
    row.number(v);
  else
    row.blank();
}

void checked(Cells& row, const Period& p, double v) {
  if (p.out.force_check.checked)
    row.number(v);
  else
    row.blank();
}

struct Column {
  const char* name;
  void (*write)(Cells&, const Period&);
};
constexpr Column kColumns[] = {
    {"t", [](Cells& r, const Period& p) { r.number(p.t); }},
    {"phase", [](Cells& r, const Period& p) { r.text(to_string(p.out.phase)); }},
    {"obj_x", [](Cells& r, const Period& p) { r.number(p.sensors.p_WO.x()); }},
    {"obj_y", [](Cells& r, const Period& p) { r.number(p.sensors.p_WO.y()); }},
    {"obj_z", [](Cells& r, const Period& p) { r.number(p.sensors.p_WO.z()); }},
    {"obj_qw", [](Cells& r, const Period& p) { r.number(p.sensors.q_WO.w()); }},
    {"obj_qx", [](Cells& r, const Period& p) { r.number(p.sensors.q_WO.x()); }},
    {"obj_qy", [](Cells& r, const Period& p) { r.number(p.sensors.q_WO.y()); }},
    {"obj_qz", [](Cells& r, const Period& p) { r.number(p.sensors.q_WO.z()); }},
    {"des_x", [](Cells& r, const Period& p) { desired(r, p, p.out.p_des_W.x()); }},
    {"des_y", [](Cells& r, const Period& p) { desired(r, p, p.out.p_des_W.y()); }},
    {"des_z", [](Cells& r, const Period& p) { desired(r, p, p.out.p_des_W.z()); }},
    {"des_qw", [](Cells& r, const Period& p) { desired(r, p, p.out.q_des_W.w()); }},
    {"des_qx", [](Cells& r, const Period& p) { desired(r, p, p.out.q_des_W.x()); }},
    {"des_qy", [](Cells& r, const Period& p) { desired(r, p, p.out.q_des_W.y()); }},
    {"des_qz", [](Cells& r, const Period& p) { desired(r, p, p.out.q_des_W.z()); }},
    {"iterations", [](Cells& r, const Period& p) { r.number(p.out.iterations); }},
    {"exact_iterations", [](Cells& r, const Period& p) { r.number(p.out.exact_iterations); }},
    // Which solver gave this period's forces: sigma, exact, or blank (none: no solve, or
    // the last forces held).
    {"solver", [](Cells& r, const Period& p) { r.text(to_string(p.out.forces_from)); }},
    {"solve_us", [](Cells& r, const Period& p) { r.number(p.out.solve_us); }},
    {"solve_status", [](Cells& r, const Period& p) { r.text(p.out.solve_status); }},
    // The commanded forces checked, whoever gave them (ControlOutput::ForceCheck): blank
    // where no grasp's forces were commanded.
    {"residual_force",
     [](Cells& r, const Period& p) { checked(r, p, p.out.force_check.residual_force); }},
    {"residual_moment",
     [](Cells& r, const Period& p) { checked(r, p, p.out.force_check.residual_moment); }},
    {"cone_excess",
     [](Cells& r, const Period& p) { checked(r, p, p.out.force_check.cone_excess); }},
    {"torque_limited",
     [](Cells& r, const Period& p) { checked(r, p, p.out.force_check.torque_limited); }},
    {"support_fz", [](Cells& r, const Period& p) { r.number(p.sensors.support_force_W.z()); }},
    {"link_contacts", [](Cells& r, const Period& p) { r.number(p.sensors.link_contacts); }},
    // Contacts no controller plans: a finger on the support, fingers on each other.
    {"finger_support_contacts",
     [](Cells& r, const Period& p) { r.number(p.sensors.finger_support_contacts); }},
    {"finger_finger_contacts",
     [](Cells& r, const Period& p) { r.number(p.sensors.finger_finger_contacts); }},
};

// Per finger k, as f<k>_<name>.
struct FingerView {
  const model::FingerSensors& sensors;
  const control::FingerCommand& command;
  Eigen::Vector3d p_O;  // the contact point in the object frame (if in contact)
};
using Finger = FingerView;
struct FingerColumn {
  const char* name;
  void (*write)(Cells&, const Finger&);
};
// A blank cell where the finger has no force command, or no contact.
void commanded(Cells& row, const Finger& f, int axis) {
  if (f.command.has_desired_force)
    row.number(f.command.desired_force_W(axis));
  else
    row.blank();
}
void contact_point(Cells& row, const Finger& f, int axis) {
  if (f.sensors.in_contact)
    row.number(f.p_O(axis));
  else
    row.blank();
}
constexpr FingerColumn kFingerColumns[] = {
    {"contact", [](Cells& r, const Finger& f) { r.number(f.sensors.in_contact ? 1 : 0); }},
    {"des_x", [](Cells& r, const Finger& f) { commanded(r, f, 0); }},
    {"des_y", [](Cells& r, const Finger& f) { commanded(r, f, 1); }},
    {"des_z", [](Cells& r, const Finger& f) { commanded(r, f, 2); }},
    {"meas_x", [](Cells& r, const Finger& f) { r.number(f.sensors.force_W.x()); }},
    {"meas_y", [](Cells& r, const Finger& f) { r.number(f.sensors.force_W.y()); }},
    {"meas_z", [](Cells& r, const Finger& f) { r.number(f.sensors.force_W.z()); }},
    {"sigma", [](Cells& r, const Finger& f) { r.number(f.command.sigma); }},
    // The inward normal of the finger's last contact.
    {"n_x", [](Cells& r, const Finger& f) { r.number(f.sensors.normal_W.x()); }},
    {"n_y", [](Cells& r, const Finger& f) { r.number(f.sensors.normal_W.y()); }},
    {"n_z", [](Cells& r, const Finger& f) { r.number(f.sensors.normal_W.z()); }},
    // Where it touches the object, in the object's frame: slip shows as motion here.
    {"p_x", [](Cells& r, const Finger& f) { contact_point(r, f, 0); }},
    {"p_y", [](Cells& r, const Finger& f) { contact_point(r, f, 1); }},
    {"p_z", [](Cells& r, const Finger& f) { contact_point(r, f, 2); }},
    // How far the fingertip slid over the object this period, m (rolling excluded).
    {"slip", [](Cells& r, const Finger& f) { r.number(f.sensors.slip); }},
};
// Then the finger's joint angles, q1 to qn.

// The contact point of finger f in the object frame.
Eigen::Vector3d point_in_object(const model::Sensors& s, int f) {
  return s.q_WO.conjugate() * (s.fingers[f].contact_point_W - s.p_WO);
}

// Per finger and contact (from when it is made until it is lost): how far the contact
// point moves over the object (in the object frame, from where it was made), and how far
// the fingertip slides (the sum of the periods' slip). The largest of each over the run.
class ContactTravel {
 public:
  explicit ContactTravel(int num_fingers)
      : start_O_(num_fingers),
        touching_(num_fingers, false),
        slip_(num_fingers, 0.0),
        travel_(num_fingers, 0.0),
        largest_slip_(num_fingers, 0.0) {}
  void update(const model::Sensors& s) {
    for (std::size_t f = 0; f < travel_.size(); ++f) {
      const model::FingerSensors& finger = s.fingers[f];
      if (!finger.in_contact) {
        touching_[f] = false;
        continue;
      }
      const Eigen::Vector3d p_O = point_in_object(s, static_cast<int>(f));
      if (!touching_[f]) {
        touching_[f] = true;
        start_O_[f] = p_O;
        slip_[f] = 0;
      }
      slip_[f] += finger.slip;
      travel_[f] = std::max(travel_[f], (p_O - start_O_[f]).norm());
      largest_slip_[f] = std::max(largest_slip_[f], slip_[f]);
    }
  }
  const std::vector<double>& travel() const { return travel_; }
  const std::vector<double>& slip() const { return largest_slip_; }

 private:
  std::vector<Eigen::Vector3d> start_O_;
  std::vector<bool> touching_;
  std::vector<double> slip_;                   // m, of the current contact
  std::vector<double> travel_, largest_slip_;  // m
};

// One period's cells, in the order of log_columns().
void write_cells(Cells& cells, const Period& p) {
  for (const Column& c : kColumns) c.write(cells, p);
  for (std::size_t f = 0; f < p.sensors.fingers.size(); ++f) {
    const int k = static_cast<int>(f);
    const FingerView finger{p.sensors.fingers[f], p.out.fingers[f], point_in_object(p.sensors, k)};
    for (const FingerColumn& c : kFingerColumns) c.write(cells, finger);
    for (int j = 0; j < finger.sensors.q.size(); ++j) cells.number(finger.sensors.q(j));
  }
}

// log.csv, growing as log.csv.partial and renamed when complete.
class LogWriter {
 public:
  LogWriter(const fs::path& dir, const std::vector<model::FingerModel>& fingers)
      : dir_(dir), partial_(dir / "log.csv.partial") {
    file_.reset(std::fopen(partial_.c_str(), "wb"));
    if (file_ == nullptr)
      throw WriteError(partial_.string() + ": cannot write: " + std::strerror(errno));
    std::string header;
    for (const auto& c : log_columns(fingers)) header += (header.empty() ? "" : ",") + c;
    header += "\n";
    std::fputs(header.c_str(), file_.get());
  }
  void write(const Period& p) {
    write_cells(row_, p);
    row_.write(file_.get());
  }
  void finish() {
    std::FILE* f = file_.get();
    const bool ok = std::fflush(f) == 0 && !std::ferror(f);
    const int err = errno;
    if (!ok) throw WriteError(partial_.string() + ": cannot write: " + std::strerror(err));
    fs::rename(partial_, dir_ / "log.csv");
  }

 private:
  fs::path dir_, partial_;
  // Closed on every path out, an exception included (the staging directory then goes).
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_{nullptr, &std::fclose};
  Row row_;
};

// ---- Frames, the snapshot sheet and the video. ----

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A scene with one thing of each kind a frame draws (a shape that hides arrows, an arrow,
// a friction cone, the time bar): drawing it makes llvmpipe compile the shaders of every
// pass, which takes as long as drawing a few dozen frames.
render::Scene warm_up_scene() {
  render::Scene scene;
  render::Shape box;
  box.size = Eigen::Vector3d(0.03, 0.03, 0.06);
  scene.shapes.push_back(box);
  scene.arrows.push_back({Eigen::Vector3d(0.015, 0, 0), Eigen::Vector3d(-0.02, 0, 0), {}, 1.0});
  render::Cone cone;
  cone.apex_W = Eigen::Vector3d(0.015, 0, 0);
  cone.axis_W = Eigen::Vector3d::UnitX();
  cone.half_angle = 0.5;
  cone.length = 0.016;
  scene.cones.push_back(cone);
  scene.progress = 0.5;
  return scene;
}

// Frames are described while the run goes and drawn when it ends, so that the arrows'
// scale can come from the run's largest force (render.arrow_scale 0). Each frame is then
// drawn on this thread and handed to the writer's (PNG and video). Meanwhile, while the
// run steps, a thread of its own draws warm_up_scene() with each renderer.
class FrameRecorder {
 public:
  FrameRecorder(const Scenario& sc, const fs::path& dir, FrameFiles files)
      : sc_(sc),
        frames_dir_(dir / "frames"),
        files_(files),
        writer_(dir, FrameWriter::VideoSpec{sc.render.cameras.front().width,
                                            sc.render.cameras.front().height, sc.render.fps}) {
    // One renderer per camera (each has its image size), frames in frames/<camera>/.
    for (const render::Camera& cam : sc.render.cameras) {
      if (files_ == FrameFiles::kPng) {
        std::error_code ec;
        fs::create_directories(frames_dir_ / cam.name, ec);
        if (ec)
          throw OutputError((frames_dir_ / cam.name).string() +
                            ": cannot create directory: " + ec.message());
      }
      renderers_.push_back(std::make_unique<render::Renderer>(cam.width, cam.height));
    }
    warming_up_ = std::async(std::launch::async, [this] {
      const render::Scene scene = warm_up_scene();
      render::Image scratch;
      for (std::size_t c = 0; c < renderers_.size(); ++c)
        renderers_[c]->render(scene, sc_.render.cameras[c], scratch);
    });
    sheet_.width = sc.render.cameras.front().width;
    sheet_.height = sc.render.cameras.front().height;
    sheet_.rgb.assign(static_cast<std::size_t>(sheet_.width) * sheet_.height * 3, 255);
    // Every description the run will record, sized now: recording never allocates.
    const std::size_t fingers = sc.world.fingers.size();
    // Support, object, the palm's shapes; per finger its links' shapes and its tip.
    std::size_t shapes = 2 + sc.world.palm.size();
    for (const model::FingerModel& f : sc.world.fingers) {
      shapes += 1;
      for (const model::LinkModel& l : f.links) shapes += l.capsule() ? 1 : l.shapes.size();
    }
    recorded_.resize(static_cast<std::size_t>(std::ceil(sc.duration * sc.render.fps)) + 6);
    for (Recorded& r : recorded_) {
      r.scene.shapes.reserve(shapes);
      r.scene.arrows.reserve(2 * fingers);
      r.scene.cones.reserve(fingers);
    }
  }

  // Describes a frame (every camera) when one is due at the world's time, and a snapshot
  // panel (the first camera) when one is, in force units: finish() scales the arrows.
  void record(const sim::World& world, const Period& p, RunSummary& summary) {
    const double t = world.time() + kTimeTolerance;
    const auto& snapshots = sc_.render.snapshots;
    const bool snapshot =
        next_snapshot_ < snapshots.size() && next_snapshot_ < 4 && t >= snapshots[next_snapshot_];
    const bool frame = t >= next_frame_t_;
    if (!frame && !snapshot) return;
    if (count_ == recorded_.size()) recorded_.emplace_back();
    Recorded& r = recorded_[count_++];
    const auto r0 = Clock::now();
    describe(world, p.sensors, p.out, world.time() / sc_.duration, 1.0, r.scene, sc_.render.cones);
    summary.scene_s += seconds_since(r0);
    r.frame = frame;
    r.t = world.time();
    r.phase = to_string(p.out.phase);
    r.snapshot = snapshot ? static_cast<int>(next_snapshot_++) : -1;
    if (frame) {
      ++summary.frames;
      next_frame_t_ += 1.0 / sc_.render.fps;
    }
  }

  // m per N: the scenario's, else the one that draws the largest force recorded
  // kAutoArrowLength long.
  double arrow_scale() const {
    double largest = 0;
    for (std::size_t i = 0; i < count_; ++i)
      for (const render::Arrow& a : recorded_[i].scene.arrows)
        largest = std::max(largest, a.vector_W.norm());
    return arrow_scale_for(sc_.render.arrow_scale, largest);
  }

  // Draws what was recorded, then writes snapshots.png, the last frames and run.mp4.
  // Returns the video's status for summary.json.
  std::string finish(const fs::path& dir, RunSummary& summary) {
    warming_up_.get();  // rethrows what drawing it threw
    summary.arrow_scale = arrow_scale();
    long frame_number = 0;
    for (std::size_t i = 0; i < count_; ++i) {
      Recorded& r = recorded_[i];
      for (render::Arrow& a : r.scene.arrows) a.vector_W *= summary.arrow_scale;
      const auto d0 = Clock::now();
      double wait_s = 0;
      for (std::size_t c = 0; c < renderers_.size(); ++c) {
        if (c > 0 && !r.frame) break;  // snapshots come from the first camera only
        const auto w0 = Clock::now();
        FrameWriter::Slot& slot = writer_.acquire();
        wait_s += seconds_since(w0);
        renderers_[c]->render(r.scene, sc_.render.cameras[c], slot.image);
        draw_caption(r.t, r.phase, slot.image);
        if (c == 0 && r.snapshot >= 0) put_panel(slot.image, r.snapshot, sheet_);
        if (!r.frame) {
          writer_.release(slot);
          continue;
        }
        slot.png.clear();
        if (files_ == FrameFiles::kPng) {
          char name[32];
          std::snprintf(name, sizeof name, "frame_%05ld.png", frame_number);
          slot.png = frames_dir_ / sc_.render.cameras[c].name / name;
        }
        slot.video = c == 0;
        writer_.submit(slot);
      }
      frame_number += r.frame;
      summary.draw_s += seconds_since(d0) - wait_s;
      summary.frame_wait_s += wait_s;
    }
    const std::optional<VideoResult> v = writer_.finish();
    summary.png_s = writer_.png_s();
    summary.video_s = writer_.video_s();
    if (next_snapshot_ > 0) {
      draw_legend(static_cast<int>(sc_.world.fingers.size()), summary.arrow_scale, sheet_);
      render::write_png((dir / "snapshots.png").string(), sheet_);
    }
    if (summary.frames == 0 || !v) return "off";
    summary.video = v->status == VideoResult::Status::kWritten;
    summary.video_message = v->message;
    return to_string(v->status);
  }

 private:
  struct Recorded {
    render::Scene scene;
    bool frame = false;  // a frame of every camera, else a snapshot only
    int snapshot = -1;   // its panel of snapshots.png, or -1
    double t = 0;        // s, simulated
    const char* phase = "";
  };
  const Scenario& sc_;
  fs::path frames_dir_;
  FrameFiles files_;
  FrameWriter writer_;
  std::vector<std::unique_ptr<render::Renderer>> renderers_;
  // The warm-up drawing; declared after renderers_, so that an early end (the
  // destructor) waits for it before the renderers go.
  std::future<void> warming_up_;
  std::vector<Recorded> recorded_;
  std::size_t count_ = 0;
  render::Image sheet_;
  double next_frame_t_ = 0;
  std::size_t next_snapshot_ = 0;
};

// ---- summary.json ----

// ---- The run's outputs ----

// One of a run's outputs: fed every period, finished once after the last, in the order
// the runner made them.
class RunSink {
 public:
  virtual ~RunSink() = default;
  virtual void period(const sim::World& world, const Period& p, RunSummary& summary) = 0;
  virtual void finish(RunSummary& summary) = 0;
};

class LogSink final : public RunSink {
 public:
  LogSink(const fs::path& dir, const std::vector<model::FingerModel>& fingers)
      : log_(dir, fingers) {}
  void period(const sim::World&, const Period& p, RunSummary&) override { log_.write(p); }
  void finish(RunSummary&) override { log_.finish(); }

 private:
  LogWriter log_;
};

// The log in memory (LogTable), for the caller, the page and the criteria.
class TableSink final : public RunSink {
 public:
  TableSink(LogTable& table, const std::vector<model::FingerModel>& fingers, long periods)
      : row_(emptied(table, fingers, periods)) {}
  void period(const sim::World&, const Period& p, RunSummary&) override {
    write_cells(row_, p);
    row_.end_row();
  }
  void finish(RunSummary&) override {}

 private:
  // `table` with no rows, its columns those of the log, its cells reserved for the run.
  static LogTable& emptied(LogTable& table, const std::vector<model::FingerModel>& fingers,
                           long periods) {
    table = LogTable{};
    table.columns = log_columns(fingers);
    table.text.assign(table.columns.size(), false);
    table.cells.reserve(table.columns.size() * static_cast<std::size_t>(periods));
    return table;
  }
  TableRow row_;
};

class TravelSink final : public RunSink {
 public:
  explicit TravelSink(int num_fingers) : travel_(num_fingers) {}
  void period(const sim::World&, const Period& p, RunSummary&) override {
    travel_.update(p.sensors);
  }
  void finish(RunSummary& summary) override {
    summary.contact_travel_m = travel_.travel();
    summary.slip_m = travel_.slip();
  }

 private:
  ContactTravel travel_;
};

class FrameSink final : public RunSink {
 public:
  FrameSink(const Scenario& sc, const fs::path& dir, FrameFiles files)
      : dir_(dir), frames_(sc, dir, files) {}
  void period(const sim::World& world, const Period& p, RunSummary& summary) override {
    frames_.record(world, p, summary);
  }
  void finish(RunSummary& summary) override {
    summary.video_status = frames_.finish(dir_, summary);
  }

 private:
  fs::path dir_;
  FrameRecorder frames_;
};

// The 3D replay; its JSON is asked for once the frames have set the arrows' scale.
class ReplaySink final : public RunSink {
 public:
  ReplaySink(const Scenario& sc, sim::World& world) : replay_(sc, world, world.sensors()) {}
  void period(const sim::World& world, const Period& p, RunSummary&) override {
    replay_.record(world, p.sensors, p.out);
  }
  void finish(RunSummary&) override {}
  std::string json(double arrow_scale) const { return replay_.json(arrow_scale); }

 private:
  ReplayRecorder replay_;
};

}  // namespace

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
  j["unplanned_contact_periods"] = {{"link_on_object", summary.link_on_object_periods},
                                    {"finger_on_support", summary.finger_on_support_periods},
                                    {"finger_on_finger", summary.finger_on_finger_periods}};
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
    if (out.grasp_lost && summary.grasp_lost_t < 0) {
      summary.grasp_lost_t = p * sc.control.period;
      char why[200];
      std::snprintf(why, sizeof why, "grasp lost at t = %.3f s: %s", summary.grasp_lost_t,
                    out.grasp_lost_reason);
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
    RunFacts facts{to_string(summary.status), summary.message, summary.slip_m,
                   summary.finger_on_support_periods, summary.finger_on_finger_periods};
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
