// The grasp-force solve against the bare linear algebra it is built on. Compare the
// ratios within one run; absolute times on a shared machine are not stable.
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>

#include "gfo/paper_examples.h"
#include "handsim/gfo/grasp_matrix.h"
#include "handsim/gfo/sigma_solver.h"

namespace handsim::gfo {
namespace {

const SigmaParams kExample1Params{.alpha = 0.9, .dead_band = 0.7};

void BM_Example1Cold(benchmark::State& state) {
  const auto c = testing::example1_contacts();
  const GraspProblem p{ContactModel::kPoint, c, testing::example1_wrench(), 1.0};
  HandSigmaSolver solver;
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve(p, kExample1Params).norm);
  state.counters["iterations"] = solver.last().iterations;
}
BENCHMARK(BM_Example1Cold);

void BM_Example1ColdGeneral(benchmark::State& state) {
  const auto c = testing::example1_contacts();
  const GraspProblem p{ContactModel::kPoint, c, testing::example1_wrench(), 1.0};
  SigmaSolver solver;
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve(p, kExample1Params).norm);
}
BENCHMARK(BM_Example1ColdGeneral);

void BM_Example1Warm(benchmark::State& state) {
  const auto c = testing::example1_contacts();
  const GraspProblem p{ContactModel::kPoint, c, testing::example1_wrench(), 1.0};
  HandSigmaSolver solver;
  solver.solve(p, kExample1Params);
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve_warm(p, kExample1Params).norm);
  state.counters["iterations"] = solver.last().iterations;
}
BENCHMARK(BM_Example1Warm);

void BM_Example2Cold(benchmark::State& state) {
  const auto c = testing::example2_contacts();
  const GraspProblem p{ContactModel::kSoft, c, testing::example2_wrench(), 1.0};
  HandSigmaSolver solver;
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve(p, kExample1Params).norm);
  state.counters["iterations"] = solver.last().iterations;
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
