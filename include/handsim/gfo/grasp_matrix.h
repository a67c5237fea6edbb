// The grasp matrix W (W F = Q) and the per-contact checks of the method: friction ratio,
// cone membership, equilibrium residual, and a rank/conditioning analysis of a grasp.
//
// Block i of W is [I3; [r_i]x] for PCWF and [[I3, 0]; [[r_i]x, n_i]] for SFCE. The moment
// rows can be divided by a length scale L: this changes neither W+ Q nor the null-space
// projector I - W+ W (both are invariant to scaling rows of W), but makes the rank test
// independent of the unit of length.
#pragma once

#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "handsim/gfo/contact.h"

namespace handsim::gfo {

// Reported as the friction ratio of a contact whose normal force is not positive: it is
// outside every cone, and the value stays finite so that no infinity leaks into results.
inline constexpr double kRatioNotPushing = std::numeric_limits<double>::max();

// Writes W (6 x vars_per_contact*m) into `W`, moment rows divided by `length_scale`.
// `W` must already have that size. Normals are used as given (unit normals expected).
template <class Derived>
void fill_grasp_matrix(ContactModel model, std::span<const Contact> contacts, double length_scale,
                       Eigen::MatrixBase<Derived>& W) {
  const int d = vars_per_contact(model);
  const double inv_l = 1.0 / length_scale;
  W.setZero();
  for (int i = 0; i < static_cast<int>(contacts.size()); ++i) {
    const Eigen::Vector3d r = contacts[i].p_OC_W * inv_l;
    const int c = d * i;
    W(0, c) = 1.0;
    W(1, c + 1) = 1.0;
    W(2, c + 2) = 1.0;
    // [r]x: moment r x f.
    W(3, c + 1) = -r.z();
    W(3, c + 2) = r.y();
    W(4, c + 0) = r.z();
    W(4, c + 2) = -r.x();
    W(5, c + 0) = -r.y();
    W(5, c + 1) = r.x();
    if (d == 4) W.template block<3, 1>(3, c + 3) = contacts[i].n_W * inv_l;
  }
}

// W in SI units (length scale 1), allocating: for analysis and tests.
Eigen::MatrixXd grasp_matrix(ContactModel model, std::span<const Contact> contacts);

// A length for the moment rows: the largest |r_i|, or 1 if all contacts are at the
// centre of mass (then the grasp is degenerate anyway).
double grasp_length_scale(std::span<const Contact> contacts);

// Friction ratio of one contact with force `f` (3 or 4 values, see ContactModel):
// PCWF ||F_t|| / f_n; SFCE sqrt(||F_t||^2 + (mu/mut)^2 m^2) / f_n. kRatioNotPushing
// when f_n <= 0. The contact is inside its cone iff ratio < mu.
double friction_ratio(ContactModel model, const Contact& contact,
                      const Eigen::Ref<const Eigen::VectorXd>& f);

inline bool inside_cone(ContactModel model, const Contact& contact,
                        const Eigen::Ref<const Eigen::VectorXd>& f) {
  return friction_ratio(model, contact, f) < contact.mu;
}

// Relative equilibrium residual ||W F - Q|| / max(||Q||, ||F||), with moment rows and
// moment components of F scaled by the grasp length scale so that the number is
// dimensionless. F stacks the contacts' forces (vars_per_contact values each).
double equilibrium_error(ContactModel model, std::span<const Contact> contacts,
                         const Eigen::Ref<const Eigen::VectorXd>& F, const Vector6d& Q);

// Rank and conditioning of a grasp (from the singular values of the scaled W).
struct GraspAnalysis {
  int rank = 0;                 // numerical rank, tolerance kRankTolerance
  double condition_number = 0;  // sigma_max / sigma_min of scaled W (inf if rank < 6)
  Eigen::Matrix<double, 6, 1> singular_values = Eigen::Matrix<double, 6, 1>::Zero();
  double length_scale = 1;  // m, used to scale the moment rows
};

// Relative singular-value threshold below which W counts as rank deficient.
inline constexpr double kRankTolerance = 1e-6;

GraspAnalysis analyze_grasp(ContactModel model, std::span<const Contact> contacts);

}  // namespace handsim::gfo
