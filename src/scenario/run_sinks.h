// The run's outputs behind one interface (RunSink): the log file, the table in memory,
// the contacts' travel, the frames and video, the 3D replay.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "frame_recorder.h"
#include "handsim/scenario/runner.h"
#include "handsim/sim/world.h"
#include "log_rows.h"
#include "replay.h"

namespace handsim::scenario {
namespace fs = std::filesystem;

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

}  // namespace handsim::scenario
