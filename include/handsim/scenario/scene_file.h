// Scenario files: a scene (support, object, hand, physics), its controller settings, a
// timeline of scripted events and output options, in YAML (see scenes/*.yaml). Loading is
// strict and validates everything, so that a bad file fails before the run starts.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "handsim/control/controller.h"
#include "handsim/model/hand_model.h"
#include "handsim/model/tolerances.h"
#include "handsim/scenario/criteria.h"
#include "handsim/scenario/scene_view.h"

namespace handsim::scenario {

using model::kTimeTolerance;  // model/tolerances.h

struct Scenario {
  std::string name;
  std::string file;
  double duration = 1.0;  // s
  model::WorldModel world;
  control::ControlConfig control;
  model::SensorNoise sensors;                    // what the controller senses
  std::vector<control::TimelineEvent> timeline;  // sorted by time
  std::string output_dir;                        // default runs/<name>
  RenderConfig render;
  CriteriaLimits criteria;  // of a grasp run (criteria.h)

  // Whole numbers: the loader rejects a period that is not a whole number of physics
  // steps and a duration that is not a whole number of periods.
  int steps_per_period() const {
    return static_cast<int>(std::lround(control.period / world.physics.time_step));
  }
  long control_periods() const { return std::lround(duration / control.period); }
};

// Loads, applies `--set` overrides and validates. Throws LoadError.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {});
// The same from text; `name` stands for the file in messages.
Scenario parse_scenario(const std::string& text, const std::string& name,
                        const std::vector<std::string>& overrides = {});

// The scenario with every value resolved (defaults included, initial poses as joint
// angles), in the same format: load_scenario() reads it back. Assumes, as the format does,
// that all fingers share finger 1's design.
std::string resolved_yaml(const Scenario& scenario);

// Every key of the format with its default and allowed values, as the Markdown table of
// docs/scenario-format.md (from the same field list that reads and writes scenarios).
std::string scenario_key_table();

}  // namespace handsim::scenario
