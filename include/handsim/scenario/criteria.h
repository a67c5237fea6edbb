// The grasp task's criteria (docs/screwing-task.md): whether a run of the grasp
// controller held, tracked and balanced the object as the scenario's `criteria:` limits
// ask. One implementation: the runner writes them into every grasp run's summary.json
// (key "criteria") and page, `handsim run --check` exits on them, and Python's
// handsim.criteria() calls them.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace handsim::scenario {

// The thresholds, the scenario's `criteria:` section (its field list is in
// scene_fields_control.h;
// the defaults are the screwing task's). Windows after an event cover the periods from
// the event's time to before its end, to 1e-9 s.
struct CriteriaLimits {
  double max_position_error_mm = 3;  // after the grasp
  double max_orientation_error_rad = 0.03;
  double end_position_error_mm = 1;  // at the end, after a hold of at least min_hold_s
  double end_orientation_error_rad = 0.01;
  double min_hold_s = 0.5;
  double max_slip_mm = 1;  // a fingertip's slide over the object during one contact
  double max_fall_mm = 3;  // the object below its desired height after the grasp
  // The friction ratio (measured, < mu) is not checked within this after an event.
  double slip_window_s = 0.02;
  double force_window_s = 0.05;     // nor force tracking within this
  double force_rms_fraction = 0.1;  // RMS of measured minus desired over mean desired
  // After the grasp and each break, the sigma method's evaluations are back to at most
  // settle_iterations within settle_s (or the exact solver or a user's method served).
  int settle_iterations = 2;
  double settle_s = 0.2;
  // The commanded forces after the grasp, whoever gave them: against the planned wrench
  // and the cones at the object's friction.
  double max_residual_force = 1e-6;   // N
  double max_residual_moment = 1e-7;  // N m
  double max_cone_excess = 1e-6;      // N
};

// kGraspLost: the run went to its end, but the controller lost the grasp (the contacts
// left could not hold the object) at RunSummary::grasp_lost_t, runner.h.
enum class RunStatus { kCompleted, kDiverged, kGraspLost };
inline constexpr std::array<const char*, 3> kRunStatusNames = {"completed", "diverged",
                                                               "grasp_lost"};
inline const char* to_string(RunStatus s) { return kRunStatusNames[static_cast<int>(s)]; }

// What the criteria read of a run besides its log and scenario (summary.json's).
struct RunFacts {
  RunStatus status = RunStatus::kCompleted;
  std::string message;         // why, for a run that did not complete
  std::vector<double> slip_m;  // per finger, the largest slide during one contact
  long finger_on_support_periods = 0, finger_on_finger_periods = 0;
  // Where those and the links' were, with their periods (UnplannedPlaces::named()).
  std::vector<std::pair<std::string, long>> unplanned_places;
};

// Whether `value op bound` holds, for the ops of a criterion's "limits" ("<", "<=",
// ">=", ">", "="): false for another op, and for a NaN value.
bool within_limit(const std::string& op, double bound, double value);

// The criteria of the run in `dir` (its log.csv, scenario.yaml and summary.json), as JSON
// text: what the run wrote into its summary.json, computed again from its files. Throws
// OutputError (run_dir.h) naming a file that cannot be read, or a run of a controller that
// has no criteria (hold, press).
std::string run_criteria_json(const std::filesystem::path& dir);

}  // namespace handsim::scenario
