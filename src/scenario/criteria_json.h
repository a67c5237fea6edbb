// The grasp task's criteria as summary.json's "criteria" object (criteria.h).
#pragma once

#include <nlohmann/json.hpp>

#include "handsim/scenario/criteria.h"
#include "handsim/scenario/runner.h"
#include "handsim/scenario/scene_file.h"

namespace handsim::scenario {

// Whether a run of this scenario has criteria: the grasp controller's.
bool has_criteria(const Scenario& scenario);

// The criteria of a run of `scenario` (has_criteria()) from its log and facts. Groups
// "run", "tracking", "no_slip", "force_tracking", "solver" and "forces", each with its
// values, its "limits" ({"key": ["<", bound]}) and "ok"; a group the run ended before
// (no grasp, nothing after it) says {"reached": false, "why": ..., "ok": false}. Then
// "gait" (turns and regrasps, no limits) where the scenario has any, and "ok" over the
// groups. Throws std::invalid_argument when the log lacks a column the criteria read.
nlohmann::ordered_json task_criteria(const LogTable& log, const Scenario& scenario,
                                     const RunFacts& facts);

}  // namespace handsim::scenario
