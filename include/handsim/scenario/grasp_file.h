// Grasp files: one grasp-force problem in YAML (contacts, wrench, mass, solver
// parameters), the input of `handsim solve`. See scenes/grasps/ for examples.
#pragma once

#include <string>
#include <vector>

#include "handsim/gfo/contact.h"
#include "handsim/gfo/sigma_solver.h"

namespace handsim::scenario {

// Limits of a grasp file, so that the largest accepted grasp solves, and its margin is
// found, in seconds.
inline constexpr int kMaxGraspContacts = 64;
inline constexpr int kMaxSigmaIterations = 10'000;

struct GraspFile {
  gfo::ContactModel model = gfo::ContactModel::kPoint;
  double mass = 0;                               // kg
  gfo::Vector6d wrench = gfo::Vector6d::Zero();  // Q: force (N), then moment (N m)
  std::vector<gfo::Contact> contacts;
  gfo::SigmaParams solver;  // includes gravity

  gfo::GraspProblem problem() const { return {model, contacts, wrench, mass}; }
};

// Parses and validates a grasp file. Throws LoadError (`file:line:col: key ...: what`)
// on a syntax error, an unknown key, a wrong type, a missing key or a value out of range.
GraspFile load_grasp_file(const std::string& path);
GraspFile parse_grasp_file(const std::string& text, const std::string& name);

}  // namespace handsim::scenario
