// A solve whose allocation fails throws std::bad_alloc and leaves the solver as good as
// new: every allocation of a solve that grows the general solvers' workspace is made to
// fail in turn, and after each the same solver must give a fresh solver's answers. This
// binary replaces malloc (Eigen allocates through it, operator new too), so it is not
// built under the sanitizers, whose runtime owns malloc.
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "handsim/gfo/exact_solver.h"
#include "handsim/gfo/sigma_solver.h"
#include "paper_examples.h"

extern "C" void* __libc_malloc(std::size_t size);

namespace {
long g_calls = 0;     // test instrumentation only
long g_fail_at = -1;  // the call that returns null; -1: none
}  // namespace

extern "C" void* malloc(std::size_t size) {
  if (g_fail_at >= 0 && g_calls++ == g_fail_at) return nullptr;
  return __libc_malloc(size);
}

namespace handsim::gfo {
namespace {

// Eight contacts on a box: the grasp that makes the workspace grow past Example 1's four.
std::vector<Contact> eight_contacts() {
  std::vector<Contact> c = testing::example1_contacts();
  for (Contact k : testing::example1_contacts()) {
    k.p_OC_W *= 0.5;
    c.push_back(k);
  }
  return c;
}

template <class Solver, class Params>
void survives_every_failed_allocation(const Params& params) {
  const std::vector<Contact> four = testing::example1_contacts(), eight = eight_contacts();
  const GraspProblem small{ContactModel::kPoint, four, testing::example1_wrench(), 1.0};
  const GraspProblem large{ContactModel::kPoint, eight, testing::example1_wrench(), 1.0};
  Solver fresh;
  const auto want_large = fresh.solve(large, params);
  const auto want_small = fresh.solve(small, params);
  ASSERT_GT(want_large.norm, 0);
  int failures = 0;
  for (long k = 0;; ++k) {
    Solver solver;
    solver.solve(small, params);
    g_calls = 0;
    g_fail_at = k;
    bool threw = false;
    try {
      solver.solve(large, params);
    } catch (const std::bad_alloc&) {
      threw = true;
    }
    g_fail_at = -1;
    if (!threw) break;  // k is past the solve's last allocation
    ++failures;
    const auto& again = solver.solve(large, params);
    EXPECT_EQ(again.status, want_large.status) << "allocation " << k;
    EXPECT_EQ(again.iterations, want_large.iterations) << "allocation " << k;
    EXPECT_EQ(again.forces, want_large.forces) << "allocation " << k;
    const auto& back = solver.solve(small, params);
    EXPECT_EQ(back.forces, want_small.forces) << "allocation " << k;
  }
  EXPECT_GT(failures, 3) << "the solve allocated less than the workspace needs?";
}

TEST(SolverOutOfMemory, TheSigmaSolverStaysValid) {
  survives_every_failed_allocation<SigmaSolver>(SigmaParams{});
}

TEST(SolverOutOfMemory, TheExactSolverStaysValid) {
  survives_every_failed_allocation<ExactSolver>(ExactParams{});
}

}  // namespace
}  // namespace handsim::gfo
