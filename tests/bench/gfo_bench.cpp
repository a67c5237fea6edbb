// The grasp-force solve against the bare linear algebra it is built on. Compare the
// ratios within one run; absolute times on a shared machine are not stable.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <vector>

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

// The cost of one evaluation of F(sigma) against the number of contacts (state.range(0)):
// m fingertips around a 3 cm cylinder at alternating heights, pushing towards its axis,
// mu 0.2, asked for a moment about the axis that the weights need a hundred or more
// evaluations to reach (or stall on). Each round solves the grasp twice, with the full
// budget and with one evaluation, and `ns_per_eval` is the difference over the
// evaluations between them: the build of W+ cancels out.
std::vector<Contact> ring_of_contacts(int m) {
  std::vector<Contact> c(m);
  for (int i = 0; i < m; ++i) {
    const double a = 2 * M_PI * i / m;
    c[i].p_OC_W = Eigen::Vector3d(0.03 * std::cos(a), 0.03 * std::sin(a), i % 2 ? 0.01 : -0.01);
    c[i].n_W = -Eigen::Vector3d(std::cos(a), std::sin(a), 0);
    c[i].mu = 0.2;
  }
  return c;
}

template <class Solver>
void per_evaluation(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  const int m = static_cast<int>(state.range(0));
  const std::vector<Contact> c = ring_of_contacts(m);
  Vector6d Q;
  Q << 0, 0, 1.0, 0, 0, 0.05;
  const GraspProblem p{ContactModel::kPoint, c, Q, 0.1};
  const SigmaParams full{.alpha = 0.99, .dead_band = 0.7, .max_iterations = 400};
  SigmaParams one = full;
  one.max_iterations = 1;
  Solver solver;
  double full_ns = 0, one_ns = 0;
  long extra = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const int n = solver.solve(p, full).iterations;
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(solver.solve(p, one).norm);
    const auto t2 = Clock::now();
    full_ns += std::chrono::duration<double, std::nano>(t1 - t0).count();
    one_ns += std::chrono::duration<double, std::nano>(t2 - t1).count();
    extra += n - 1;
  }
  state.counters["evaluations"] = static_cast<double>(solver.solve(p, full).iterations);
  state.counters["ns_per_eval"] = extra > 0 ? (full_ns - one_ns) / static_cast<double>(extra) : 0;
}
void BM_SigmaPerEvaluation(benchmark::State& state) { per_evaluation<SigmaSolver>(state); }
BENCHMARK(BM_SigmaPerEvaluation)->DenseRange(3, 8)->Arg(12)->Arg(24);
// The hand's solver (inline storage, at most kHandMaxContacts contacts).
void BM_HandSigmaPerEvaluation(benchmark::State& state) { per_evaluation<HandSigmaSolver>(state); }
BENCHMARK(BM_HandSigmaPerEvaluation)->DenseRange(3, kHandMaxContacts);

}  // namespace
}  // namespace handsim::gfo
