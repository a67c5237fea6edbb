// No heap allocation per solve: global operator new is replaced in this test binary and
// counts calls while a solve runs.

#include <gtest/gtest.h>

#include "handsim/gfo/exact_solver.h"
#include "handsim/gfo/sigma_solver.h"
#include "paper_examples.h"

#include "alloc_counter.h"

using handsim::testing::allocations;

namespace handsim::gfo {
namespace {

template <class Solver>
long allocations_of_solves(Solver& solver, const GraspProblem& p, ContactModel) {
  const long before = allocations();
  for (int k = 0; k < 10; ++k) {
    solver.solve(p, {.alpha = 0.9});
    solver.solve_warm(p, {.alpha = 0.9});
  }
  return allocations() - before;
}

TEST(SigmaSolverAllocation, HandSolverNeverAllocates) {
  const auto c1 = testing::example1_contacts();
  const auto c2 = testing::example2_contacts();
  HandSigmaSolver solver;
  const GraspProblem p1{ContactModel::kPoint, c1, testing::example1_wrench(), 1.0};
  const GraspProblem p2{ContactModel::kSoft, c2, testing::example2_wrench(), 1.0};
  EXPECT_EQ(allocations_of_solves(solver, p1, ContactModel::kPoint), 0);
  EXPECT_EQ(allocations_of_solves(solver, p2, ContactModel::kSoft), 0);
  // A change of contact count (a finger breaks contact) stays inline too.
  const std::vector<Contact> three(c1.begin(), c1.begin() + 3);
  const GraspProblem p3{ContactModel::kPoint, three, testing::example1_wrench(), 1.0};
  EXPECT_EQ(allocations_of_solves(solver, p3, ContactModel::kPoint), 0);
}

TEST(SigmaSolverAllocation, GeneralSolverAllocatesOnlyWhenTheSizeGrows) {
  const auto c1 = testing::example1_contacts();
  SigmaSolver solver;
  const GraspProblem p1{ContactModel::kPoint, c1, testing::example1_wrench(), 1.0};
  solver.solve(p1, {});  // sizes the workspace
  EXPECT_EQ(allocations_of_solves(solver, p1, ContactModel::kPoint), 0);
}

TEST(ExactSolverAllocation, HandSolverNeverAllocates) {
  const auto c1 = testing::example1_contacts();
  const auto c2 = testing::example2_contacts();
  HandExactSolver solver;
  const GraspProblem p1{ContactModel::kPoint, c1, testing::example1_wrench(), 1.0};
  const GraspProblem p2{ContactModel::kSoft, c2, testing::example2_wrench(), 1.0};
  const long before = allocations();
  for (int k = 0; k < 10; ++k) {
    EXPECT_TRUE(solver.solve(p1).optimal());
    EXPECT_TRUE(solver.solve(p2).optimal());
  }
  EXPECT_EQ(allocations() - before, 0);
}

}  // namespace
}  // namespace handsim::gfo
