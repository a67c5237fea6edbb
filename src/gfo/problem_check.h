// Checks shared by the solvers of gfo: the numbers of a grasp problem, and the rank of
// its grasp matrix through the 3x3 Schur complement of W W^T. Internal to gfo.
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "handsim/gfo/contact.h"
#include "handsim/gfo/detail/small_cholesky.h"

namespace handsim::gfo::detail {

// The wrench, the number of contacts (at least min_contacts(model), at most `capacity`;
// capacity < 0 means unbounded) and each contact's position, normal, friction
// coefficients and normal-force bound. On the first problem found, writes a message
// naming the contact (counted from 1, as files and tables do) and returns false.
bool check_problem(const GraspProblem& problem, int capacity, char* message, std::size_t size);

// W W^T = [m I, -S; S, A_mm] in moment rows scaled by 1/L (S = [sum s_i]x, s_i = r_i / L),
// reduced to its 3x3 Schur complement C = A_mm + S S / m. W has full row rank exactly
// when C is non-singular.
struct GramSchur {
  Eigen::Matrix3d S;
  Eigen::Matrix3d C;
  PivotedCholesky<3> chol;  // of C
  bool full_rank = false;   // against kRankTolerance, as analyze_grasp() decides
};

// `contacts` with unit normals; `inv_l` = 1 / grasp_length_scale().
GramSchur gram_schur(ContactModel model, const Contact* contacts, int m, double inv_l);

}  // namespace handsim::gfo::detail
