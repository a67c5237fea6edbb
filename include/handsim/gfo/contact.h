// Contacts between fingertips and a grasped object, and the two contact models of the
// grasp-force method: point contact with friction (PCWF) and soft finger with the
// elliptic approximation of its friction cone (SFCE).
#pragma once

#include <array>
#include <limits>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace handsim::gfo {

using Vector6d = Eigen::Matrix<double, 6, 1>;

enum class ContactModel {
  kPoint,  // PCWF: the finger applies a force in R^3.
  kSoft,   // SFCE: a force in R^3 and a moment about the contact normal.
};

// Unknowns per contact: 3 for PCWF, 4 for SFCE (force, then moment about n).
constexpr int vars_per_contact(ContactModel model) { return model == ContactModel::kPoint ? 3 : 4; }

// Fewest contacts that can apply an arbitrary wrench: three non-collinear points for
// PCWF; two soft fingers (their torsional moments supply the moment about the line
// joining them).
constexpr int min_contacts(ContactModel model) { return model == ContactModel::kPoint ? 3 : 2; }

// The grasp files' words for ContactModel, indexed by its value.
inline constexpr std::array<const char*, 2> kContactModelNames = {"point", "soft"};
const char* to_string(ContactModel model);

// Contacts of the simulated hand (four fingers, one spare): the capacity of the solvers
// with inline storage.
inline constexpr int kHandMaxContacts = 5;

// One contact. Position relative to the object's centre of mass, in world axes (m);
// inward normal (into the object: the direction the finger pushes), world axes.
struct Contact {
  Eigen::Vector3d p_OC_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();
  double mu = 1.0;          // Coulomb friction coefficient, > 0
  double mu_torsion = 1.0;  // torsional coefficient of SFCE (m), > 0; unused for PCWF
  // Upper bound on the normal force (N), > 0. Only the exact solver honours it: the
  // sigma method has no way to cap a force.
  double max_normal_force = std::numeric_limits<double>::infinity();
};

// What the fingers must balance. `contacts` is not copied; it must stay alive for the
// duration of the call.
struct GraspProblem {
  ContactModel model = ContactModel::kPoint;
  std::span<const Contact> contacts;
  Vector6d wrench_W = Vector6d::Zero();  // Q: force (N) then moment about CoM (N m)
  double mass = 0;  // kg: the sigma method's initial weights; unused by the exact solver
};

}  // namespace handsim::gfo
