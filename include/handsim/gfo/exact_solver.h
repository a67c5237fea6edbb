// The exact grasp-force problem, to measure the sigma method against and for users who
// need the optimum:
//
//   minimise F^T F  subject to  W F = Q,  every contact in its cone,  f_n <= f_max
//
// (PCWF: ||F_t|| <= mu f_n; SFCE: sqrt(||F_t||^2/mu^2 + m^2/mut^2) <= f_n), a second-order
// cone program with a quadratic objective. ExactSolverT solves it with a primal-dual
// interior-point method on the homogeneous self-dual embedding (Nesterov-Todd scaling,
// Mehrotra predictor-corrector), so an infeasible grasp ends with a certificate rather
// than a numerical failure. Each iteration solves the KKT system by elimination: one
// D x D Cholesky per contact, in the eigenbasis of its cone's scaling, and one 6 x 6 for
// the wrench. The per-contact work is done for kLanes contacts at once, one per SIMD
// lane. ExactParams::warm_start starts from a blend of the last optimal point and the
// cold start: a quarter to a half fewer iterations on problems that change little
// between solves (a margin bisection, a control loop).
//
// Like SigmaSolverT, the solver keeps its workspace: with a fixed MaxContacts a solve
// never allocates; with Eigen::Dynamic, only when the size grows.
#pragma once

#include <array>
#include <cstddef>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "handsim/gfo/contact.h"
#include "handsim/gfo/detail/exact_pack.h"

namespace handsim::gfo {

struct ExactParams {
  double gap_tolerance = 1e-10;          // relative duality gap of F^T F, in (0, 1)
  double feasibility_tolerance = 1e-10;  // relative residuals of W F = Q and of the cones
  int max_iterations = 60;               // interior-point iterations, >= 1
  // Weight in [0, 1) of the previous optimal point in the starting point (Skajaa, Andersen
  // and Ye's warm start of the homogeneous embedding): lambda x_prev + (1 - lambda) x_cold.
  // Used only when the solver's previous solve was optimal with the same model and
  // number of contacts; 0 starts cold.
  double warm_start = 0;
};

enum class ExactStatus {
  kOptimal,          // gap and residuals within the tolerances
  kInfeasible,       // no admissible forces apply Q; `certificate` proves it
  kNotConverged,     // iteration bound or numerical trouble; the last point is returned
  kDegenerateGrasp,  // W has no full row rank (the same test as the sigma method's)
  kInvalidInput,     // see message
};

const char* to_string(ExactStatus status);

// True when every setting is in its domain (above); otherwise writes why into `message`
// (`size` bytes, NUL-terminated) and returns false. Every solve checks this first.
bool check_params(const ExactParams& params, char* message, std::size_t size);

namespace detail {
struct Embedding;  // the stages' state, private to gfo (src/gfo/exact_stages.h)
struct Residuals;
}  // namespace detail

template <int MaxContacts>
class ExactSolverT {
 public:
  static constexpr int kMaxVars = MaxContacts == Eigen::Dynamic ? Eigen::Dynamic : 4 * MaxContacts;
  using VarVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxVars, 1>;
  using ContactVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxContacts, 1>;

  struct Result {
    ExactStatus status = ExactStatus::kInvalidInput;
    int iterations = 0;          // interior-point iterations
    VarVector forces;            // stacked per contact, world axes, as SigmaSolverT's
    ContactVector ratios;        // friction ratio per contact
    double norm = 0;             // sqrt(F^T F)
    double gap = 0;              // relative duality gap of F^T F at the returned point
    double primal_residual = 0;  // relative, of W F = Q and the cones
    double dual_residual = 0;
    // kInfeasible: a unit vector y (force part, then moment part) with y . Q < -bound
    // while y . (W F) >= -bound for every admissible F: no admissible forces apply Q.
    // `certificate_bound` (N) is 0 without normal-force bounds.
    Vector6d certificate = Vector6d::Zero();
    double certificate_bound = 0;
    std::array<char, 160> message{};

    int num_contacts() const { return static_cast<int>(ratios.size()); }
    auto force(int i) const {
      const int d = static_cast<int>(forces.size()) / num_contacts();
      return forces.segment(d * i, d);
    }
    bool optimal() const { return status == ExactStatus::kOptimal; }
  };

  const Result& solve(const GraspProblem& problem, const ExactParams& params = {});
  const Result& last() const { return result_; }

 private:
  template <class T>
  using PerContact =
      std::conditional_t<MaxContacts == Eigen::Dynamic, std::vector<T>,
                         std::array<T, static_cast<size_t>(MaxContacts < 0 ? 0 : MaxContacts)>>;

  static constexpr int kMaxPacks =
      MaxContacts == Eigen::Dynamic ? 0 : detail::num_packs(MaxContacts);
  template <class T>
  using PerPack = std::conditional_t<MaxContacts == Eigen::Dynamic, std::vector<T>,
                                     std::array<T, static_cast<size_t>(kMaxPacks)>>;

  template <int D>
  void run(const GraspProblem& problem, const ExactParams& params, double inv_l,
           PerPack<detail::ExactPack<D>>& storage);
  bool converged(const detail::Residuals& res, const detail::Embedding& e,
                 const ExactParams& params);
  template <int D>
  void remember_optimum(detail::Packs<D> packs, const detail::Embedding& e, ContactModel model);
  template <int D>
  bool certify_infeasible(detail::Packs<D> packs, const detail::Embedding& e, double btz,
                          const Vector6d& wrench_W, double inv_l, const ExactParams& params);
  template <int D>
  void write_forces(detail::Packs<D> packs, const detail::Embedding& e, ContactModel model);
  void fail(ExactStatus status, const char* format, ...);

  PerContact<Contact> contacts_;  // the problem's contacts, unit normals
  // The last optimal point's y / tau, for a warm start; valid for warm_m_ contacts of
  // warm_model_ (warm_m_ = 0: none).
  Vector6d warm_y_ = Vector6d::Zero();
  int warm_m_ = 0;
  ContactModel warm_model_ = ContactModel::kPoint;
  PerPack<detail::ExactPack<3>> point_;
  PerPack<detail::ExactPack<4>> soft_;
  Result result_;
};

using HandExactSolver = ExactSolverT<kHandMaxContacts>;
using ExactSolver = ExactSolverT<Eigen::Dynamic>;

}  // namespace handsim::gfo
