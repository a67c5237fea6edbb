// The online grasp-force method of the IROS 2005 paper ("sigma method"): the minimiser of
// F^T F - sum_i sigma_i f_n,i subject to W F = Q is F(sigma) = W+ Q + 1/2 (I - W+ W) N
// sigma, and the m weights sigma_i are tuned (Jacobi, factor alpha, dead band b) until
// every force is inside its friction cone. docs/library.md describes the method.
//
// SigmaSolverT<MaxContacts> keeps its workspace and its last result, so that a control
// loop solves without heap allocation: with a fixed MaxContacts all storage is inline;
// with Eigen::Dynamic it is allocated on the first solve of a given size and reused.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "handsim/gfo/contact.h"

namespace handsim::gfo {

struct SigmaParams {
  double alpha = 0.9;          // (0, 1): weight factor per iteration
  double dead_band = 0.7;      // (0, 1]: b; 0.7 reproduces the paper's Example 1
  int max_iterations = 10000;  // bound on evaluations of F(sigma), >= 1
  double gravity = 9.81;       // m/s^2, > 0: initial weights M g / (mu_i m)
};

enum class SolveStatus {
  kConverged,     // every contact strictly inside its cone
  kNotConverged,  // iteration bound reached, or the weights stalled at their bounds
  // Every contact inside its cone, but only with some weight at kSigmaCap: forces orders
  // of magnitude beyond the grasp's need, which no hand should be asked for.
  kWeightsAtBound,
  kDegenerateGrasp,  // W has no full row rank (e.g. collinear contacts)
  kInvalidInput,     // a number or a parameter is out of its domain; see message
};

const char* to_string(SolveStatus status);

// True when every setting is in its domain (above); otherwise writes why into `message`
// (`size` bytes, NUL-terminated) and returns false. Every solve checks this first.
bool check_params(const SigmaParams& params, char* message, std::size_t size);

// Weights are kept within [kSigmaFloor, kSigmaCap] times their initial value M g/(mu m):
// a contact that cannot be brought into its cone makes sigma grow geometrically, and this
// keeps it (and so every force) finite. At the cap, forces exceed the object's weight by
// nine orders of magnitude, far beyond any physical grasp.
inline constexpr double kSigmaCap = 1e9;
inline constexpr double kSigmaFloor = 1e-9;

template <int MaxContacts>
class SigmaSolverT {
 public:
  static constexpr int kMaxVars = MaxContacts == Eigen::Dynamic ? Eigen::Dynamic : 4 * MaxContacts;
  using VarVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxVars, 1>;
  using ContactVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxContacts, 1>;

  struct Result {
    SolveStatus status = SolveStatus::kInvalidInput;
    int iterations = 0;               // evaluations of F(sigma), the first one included
    VarVector forces;                 // stacked per contact: (fx, fy, fz) or (fx, fy, fz, m), world
    ContactVector sigma;              // final weights (the warm start for the next solve)
    ContactVector ratios;             // friction ratio per contact (kRatioNotPushing if f_n <= 0)
    double norm = 0;                  // sqrt(F^T F)
    std::array<char, 160> message{};  // why, when status is not converged; "" otherwise

    int num_contacts() const { return static_cast<int>(sigma.size()); }
    // Force of contact i: 3 or 4 values (see ContactModel).
    auto force(int i) const {
      const int d = static_cast<int>(forces.size()) / num_contacts();
      return forces.segment(d * i, d);
    }
    bool converged() const { return status == SolveStatus::kConverged; }
  };

  // Cold start: initial weights sigma_i = M g / (mu_i m).
  const Result& solve(const GraspProblem& problem, const SigmaParams& params);

  // Warm start from `sigma0` (one positive, finite weight per contact), e.g. the previous
  // control period's weights of the same fingers.
  const Result& solve(const GraspProblem& problem, const SigmaParams& params,
                      std::span<const double> sigma0);

  // Warm start from the last result when it has the same number of contacts, else cold.
  const Result& solve_warm(const GraspProblem& problem, const SigmaParams& params);

  const Result& last() const { return result_; }

 private:
  using MatrixXC = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxVars, MaxContacts>;
  using Matrix6C1 = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6,
                                  MaxContacts == Eigen::Dynamic ? Eigen::Dynamic : MaxContacts + 1>;
  // Inline storage when MaxContacts is fixed, a reused vector otherwise.
  template <class T>
  using PerContact =
      std::conditional_t<MaxContacts == Eigen::Dynamic, std::vector<T>,
                         std::array<T, static_cast<size_t>(MaxContacts < 0 ? 0 : MaxContacts)>>;

  // Contact frame: the cone test needs f_n and the tangential (and torsional) parts.
  struct Frame {
    Eigen::Vector3d t1, t2;  // tangent directions, (n, t1, t2) right-handed
    double torsion_scale;    // mu / mut: SFCE moment in the units of tangential force
  };

  const Result& run(const GraspProblem& problem, const SigmaParams& params, const double* sigma0);
  bool validate(const GraspProblem& problem, const SigmaParams& params, const double* sigma0);
  bool size_and_build(const GraspProblem& problem, const SigmaParams& params,
                      const double* sigma0);                           // false: degenerate
  bool build(const GraspProblem& problem, const SigmaParams& params);  // false: degenerate
  void clear_result();  // no forces, weights or ratios
  void iterate(const GraspProblem& problem, const SigmaParams& params);
  template <int D, int M>
  void iterate_from(int m, const SigmaParams& params);  // the sized loop for m >= M contacts
  template <int D, int M>
  void iterate_sized(const SigmaParams& params);  // D vars per contact, M contacts
  template <int D, int M, class MatP, class VecF0, class VecF, class ArrS, class ArrC>
  void sigma_loop(const MatP& Pc, const VecF0& Fc0, VecF& Fc, ArrS& S, const ArrC& mu2,
                  const ArrC& band2, const ArrC& lo, const ArrC& hi, const SigmaParams& params);
  void finish(ContactModel model);  // world forces, ratios, norm from the final Fc_
  void fail(SolveStatus status, const char* format, ...);

  // Workspace, sized on each solve (no allocation when the size is unchanged).
  PerContact<Contact> contacts_;  // the problem's contacts, unit normals
  PerContact<Frame> frames_;
  int num_contacts_ = 0;
  ContactVector sigma_init_;           // M g / (mu_i m)
  ContactVector sigma_start_;          // copy of the warm start
  ContactVector mu2_, band2_;          // mu^2 and (b mu)^2 per contact
  ContactVector sigma_lo_, sigma_hi_;  // bounds of sigma per contact
  Matrix6C1 rhs_;                      // [Q, W N] (scaled), then A^-1 [Q, W N]
  VarVector Fc0_;                      // W+ Q
  // Contact-frame quantities, rows grouped by component: f_n of every contact, then t1,
  // then t2 (then the SFCE moment scaled by mu/mut).
  MatrixXC Pc_;   // 1/2 (I - W+ W) N
  VarVector Fc_;  // F(sigma)
  Result result_;
};

// The hand's controller path (fixed capacity, inline storage) and the general path.
using HandSigmaSolver = SigmaSolverT<kHandMaxContacts>;
using SigmaSolver = SigmaSolverT<Eigen::Dynamic>;

}  // namespace handsim::gfo
