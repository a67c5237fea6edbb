// A rendering run's frames, snapshot sheet and video (FrameRecorder).
#pragma once

#include <chrono>
#include <filesystem>
#include <future>
#include <optional>
#include <string>
#include <vector>

#include "frame_writer.h"
#include "handsim/render/renderer.h"
#include "handsim/scenario/run_dir.h"
#include "handsim/scenario/runner.h"
#include "handsim/scenario/scene_view.h"
#include "handsim/sim/world.h"
#include "log_rows.h"
#include "video.h"

namespace handsim::scenario {
namespace fs = std::filesystem;

// ---- Frames, the snapshot sheet and the video. ----

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A scene with one thing of each kind a frame draws (a shape that hides arrows, an arrow,
// a friction cone, the time bar): drawing it makes llvmpipe compile the shaders of every
// pass, which takes as long as drawing a few dozen frames.
inline render::Scene warm_up_scene() {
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

}  // namespace handsim::scenario
