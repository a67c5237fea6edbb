// The grasp-force solve against the bare linear algebra it is built on. Compare the
// ratios within one run; absolute times on a shared machine are not stable.
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>

#include "gfo/paper_examples.h"
#include "handsim/gfo/grasp_matrix.h"
#include "handsim/gfo/sigma_solver.h"

namespace handsim::gfo {
namespace {

const SigmaParams kParams{.alpha = 0.9, .dead_band = 0.7};

enum class Start { kCold, kWarm };

// Solves one grasp repeatedly in one solver object, as a control loop would.
template <class Solver>
void solve_loop(benchmark::State& state, ContactModel model, const std::vector<Contact>& c,
                const Vector6d& Q, Start start) {
  const GraspProblem p{model, c, Q, 1.0};
  Solver solver;
  solver.solve(p, kParams);  // the warm start's converged sigma
  for (auto _ : state) {
    const auto& r =
        start == Start::kCold ? solver.solve(p, kParams) : solver.solve_warm(p, kParams);
    benchmark::DoNotOptimize(r.norm);
  }
  state.counters["iterations"] = solver.last().iterations;
}

void BM_Example1Cold(benchmark::State& state) {
  solve_loop<HandSigmaSolver>(state, ContactModel::kPoint, testing::example1_contacts(),
                              testing::example1_wrench(), Start::kCold);
}
BENCHMARK(BM_Example1Cold);

void BM_Example1ColdGeneral(benchmark::State& state) {
  solve_loop<SigmaSolver>(state, ContactModel::kPoint, testing::example1_contacts(),
                          testing::example1_wrench(), Start::kCold);
}
BENCHMARK(BM_Example1ColdGeneral);

void BM_Example1Warm(benchmark::State& state) {
  solve_loop<HandSigmaSolver>(state, ContactModel::kPoint, testing::example1_contacts(),
                              testing::example1_wrench(), Start::kWarm);
}
BENCHMARK(BM_Example1Warm);

void BM_Example2Cold(benchmark::State& state) {
  solve_loop<HandSigmaSolver>(state, ContactModel::kSoft, testing::example2_contacts(),
                              testing::example2_wrench(), Start::kCold);
}
BENCHMARK(BM_Example2Cold);

// The bare linear algebra: W and W+ = W^T (W W^T)^-1 for Example 1, fixed size.
void BM_Example1PseudoInverse(benchmark::State& state) {
  const auto c = testing::example1_contacts();
  for (auto _ : state) {
    Eigen::Matrix<double, 6, 12> W;
    fill_grasp_matrix(ContactModel::kPoint, c, grasp_length_scale(c), W);
    const Eigen::Matrix<double, 6, 6> A = W * W.transpose();
    const Eigen::Matrix<double, 12, 6> W_pinv =
        W.transpose() * A.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
    benchmark::DoNotOptimize(W_pinv.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Example1PseudoInverse);

}  // namespace
}  // namespace handsim::gfo
