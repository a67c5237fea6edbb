// Automatic contact placement: where the fingers without a chosen contact
// (GraspConfig::contacts) grasp first. Candidates are the default grasp points
// (model::ObjectGeometry::grasp_point(), at the centre's height; fingers that face one
// side of a box spread along it) raised or lowered together, level by level; a level serves where
// every finger reaches its contact and pre-grasp point within its joint limits, at the scene's pose
// and at the lift's target, with every link clearing the object by kLinkMargin at both (a redundant
// finger's pre-grasp posture cleared first, clear_of_object()). The level nearest the centre that
// serves is chosen; where none clears, the reachable one whose links come closest to
// clearing, unless a finger without a spare joint then has a link inside the object;
// where no level is reachable, or that, a refusal that names the finger and why.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "handsim/control/controller.h"
#include "handsim/model/hand_model.h"
#include "handsim/model/object_model.h"

namespace handsim::control {

// m: the levels' spacing, and how far off the centre they go, as a share of the object's
// half height (its vertical extent from the centre).
inline constexpr double kLevelStep = 0.005;
inline constexpr double kLevelReach = 0.6;
// m: between the fingertips of fingers that face one side of a box, spread along it.
inline constexpr double kTipSpacing = 0.004;
// m: a link less than this inside the object is taken as touching it (at the placed
// contact, and at the scene's start: the loader's check).
inline constexpr double kInsideTolerance = 1e-4;

struct PlacedContacts {
  // Per finger, object frame: its placed contact, or none where it grasps at the default
  // point (level 0, or a contact the scene chose).
  std::vector<std::optional<model::SurfacePoint>> points;
  double level = 0;  // m: above the centre's height (negative: below)
  // m: the least link gap over the fingers at the scene's pose and the lift's target.
  double gap = 0;
  std::string refusal;  // "" or which finger cannot grasp at any level, and why
};

PlacedContacts place_contacts(const ControlConfig& config, const model::WorldModel& world,
                              const model::ObjectGeometry& geometry);

}  // namespace handsim::control
