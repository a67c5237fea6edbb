// Runs a scenario: steps the world, calls the controller once per control period, fires
// timeline events, and writes the run's outputs to a directory:
//   log.csv        one row per control period (columns: see log_columns())
//   summary.json   status, durations, real-time factor, what the controller reported
//   scenario.yaml  the scenario as run, every value resolved
//   frames/        frame_00000.png ... at render.fps of simulated time (unless --no-render
//                  or --frames none), written by a thread of their own
//   snapshots.png  four panels at render.snapshots; run.mp4 where ffmpeg is installed,
//                  encoded while the run goes
//   replay.json    what the page's 3D replay shows: every shape's pose and each contact's
//                  forces, every control period (unless RunOptions::replay is false)
//   report.html    the run on one page (scenario/report.h)
// Everything is written into a staging directory beside the output directory, which
// replaces the output directory in one rename when the run ends, completed or diverged
// (run_dir.h: the lock, what may be replaced, what is never deleted). A crash or kill
// therefore leaves the output directory as it was.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "handsim/model/sensors.h"
#include "handsim/scenario/scene_file.h"

namespace handsim::scenario {

// What a rendering run keeps of its frames besides the video: frames/<camera>/*.png, or
// nothing (--frames none).
enum class FrameFiles { kNone, kPng };
inline constexpr std::array<const char*, 2> kFrameFilesNames = {"none", "png"};

// The log in memory (RunOptions::table): one row per control period, the columns of
// log_columns().
struct LogTable {
  std::vector<std::string> columns;
  std::vector<bool> text;          // per column: its cells are words (phase, solver, status)
  std::vector<double> cells;       // rows x columns, row-major: blank NaN, a word its index
  std::vector<std::string> words;  // the words the text cells name
  long rows = 0;
  double at(long row, std::size_t column) const {
    return cells[static_cast<std::size_t>(row) * columns.size() + column];
  }
};

struct RunOptions {
  std::string out_dir;    // empty: the scenario's output.dir
  bool force = false;     // replace a previous run in out_dir
  bool progress = false;  // progress bar on stderr
  bool render = true;     // frames when the scenario's render.enabled; false: --no-render
  FrameFiles frames = FrameFiles::kPng;
  // false: nothing is written, and out_dir, force, render and frames do not apply; the
  // returned summary (summary_json()) and `table` are the run's outputs.
  bool write_files = true;
  bool report = true;         // with write_files: report.html (scenario/report.h)
  bool replay = true;         // with write_files: replay.json, and the page's 3D replay
  LogTable* table = nullptr;  // when set, filled with the log
  // When set, the grasp controller's forces come from it in place of its solver
  // (control::ForceMethod). Its exceptions end the run and reach the caller.
  control::ForceMethod* force_method = nullptr;
  // > 0: the run stops with TimeLimitExceeded once it has taken this much wall time,
  // checked every control period (a sweep's per-point timeout when the point runs in the
  // sweep's own process). Nothing is written then.
  double wall_limit_s = 0;
};

// Thrown by run_scenario() when RunOptions::wall_limit_s is reached.
class TimeLimitExceeded : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Control periods with a contact no controller plans at any of their physics steps, by
// where it was (model::FingerSensors).
class UnplannedPlaces {
 public:
  explicit UnplannedPlaces(const std::vector<model::FingerModel>& fingers = {});
  void count(const model::Sensors& s);
  // The places that had any, with their periods, in this order: each finger's links on
  // the object ("f1.link3"), the palm on it ("palm"), two fingers touching ("f1-f2"; a
  // finger's own links meeting, "f1-f1"), a finger on the palm ("f1-palm") and on the
  // support ("f1-support"). Finger names are the scene's.
  std::vector<std::pair<std::string, long>> named() const;

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<long>> links_;  // [finger][link]
  long palm_ = 0;
  std::vector<std::vector<long>> fingers_;  // [f][g], g >= f
  std::vector<long> on_palm_, on_support_;  // [finger]
};

struct RunSummary {
  RunStatus status = RunStatus::kCompleted;
  std::string message;
  double simulated_s = 0;
  long physics_steps = 0;
  long control_periods = 0;
  double wall_s = 0;
  double controller_s = 0;  // wall time inside Controller::update
  long frames = 0;
  // Rendering: on the simulation's thread the scene update, drawing with read-back, and
  // waits for a free frame slot; on the writer's thread PNG encoding and feeding ffmpeg.
  double scene_s = 0, draw_s = 0, frame_wait_s = 0, png_s = 0, video_s = 0;
  double arrow_scale = 0;            // m per N the frames drew forces at (0: no frames)
  bool video = false;                // run.mp4 written
  std::string video_status = "off";  // summary.json's "video"
  std::string video_message;         // why not, where rendering asked for it
  model::RunCounters counters;       // dropped and capped contacts, physics-engine messages
  // Per finger: the largest distance its contact point moved over the object while a
  // contact lasted (object frame, from where it was made), m. Slip shows here; so does a
  // fingertip rolling along a face.
  std::vector<double> contact_travel_m;
  // Per finger: the largest distance its fingertip slid over the object during one
  // contact (FingerSensors::slip summed), m. Rolling does not count.
  std::vector<double> slip_m;
  // Control periods by the solver that gave their forces, indexed by control::ForcesFrom.
  std::array<long, control::kForcesFromNames.size()> forces_from{};
  // Control periods that ended with a finger link on the object, a finger on the support,
  // or fingers on each other.
  long link_on_object_periods = 0, finger_on_support_periods = 0, finger_on_finger_periods = 0;
  UnplannedPlaces unplanned_places;  // the same, by where
  std::string out_dir;
  double grasp_lost_t = -1;  // s: when the grasp was lost (status kGraspLost), else -1
  // A grasp run's criteria (criteria.h): summary.json's "criteria" object as JSON text
  // ("" for a controller that has none), whether every one is met, and the wall time
  // they took.
  std::string criteria_json;
  bool criteria_met = false;
  double criteria_s = 0;
};

// The header of log.csv for these fingers: the columns of the run, then per finger its
// contact, forces and joint angles (one column per joint).
std::vector<std::string> log_columns(const std::vector<model::FingerModel>& fingers);

// summary.json's text for a run of `scenario`.
std::string summary_json(const Scenario& scenario, const RunSummary& summary);

// Throws OutputError (run_dir.h) when the outputs cannot be written: an unusable
// directory, a previous run without `force`, a run holding the lock, a failed write. A
// divergence is a status, not an exception.
RunSummary run_scenario(const Scenario& scenario, const RunOptions& options);

}  // namespace handsim::scenario
