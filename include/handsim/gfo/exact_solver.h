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
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "handsim/gfo/contact.h"
#include "handsim/gfo/detail/lanes.h"
#include "handsim/gfo/detail/small_cholesky.h"
#include "handsim/gfo/detail/soc.h"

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

namespace detail {

// State of the interior-point method for kLanes contacts at once (one per lane; lanes
// past `count` are padding), in each contact's cone coordinates u (PCWF: (mu f_n, f_t1,
// f_t2); SFCE: (f_n, f_t1/mu, f_t2/mu, m/mut)), where the cone is the standard
// second-order cone. Internal: public only so that the solver object holds it inline.
template <int D>
struct ExactPack {
  using Vec = Lane[D];  // a D-vector per lane
  int count = 0;        // contacts in this pack
  bool any_bounded = false;
  Lane E[6][D];      // E[a][j]: row a of the scaled wrench of coordinate j
  Lane R[3][3];      // world <- contact frame (n, t1, t2)
  Vec scale;         // physical component = scale * u
  Vec p;             // diagonal of P (objective 1/2 u^T P u = F^T F)
  Lane bounded, ub;  // 1 where u0 has a bound ub (scaled units), else 0 and 0
  Lane active;       // 1 for a contact, 0 for padding
  // Iterate: u (primal), s = u (slack), z (dual of the cone); sb, zb for the bound.
  Vec x, s, z;
  Lane sb, zb;
  // Scaling, KKT factors, directions.
  NtScaling<D> nt;  // W, and its eigenbasis below
  Vec lambda;       // W z
  Lane inv_lambda0;
  Lane lambda_b, h_b;  // bound: sqrt(sb zb), sb / zb
  // The KKT systems are solved in W's eigenbasis V (W = V diag(1 / w_eig_inv) V^T),
  // where W^-2 is diagonal: see ExactSolverT::run.
  Lane v_mat[D][D];
  Vec w_eig_inv, w_eig_inv2;  // inverse eigenvalues of W, and their squares
  Cholesky<D, Lane> chol;     // M = V^T P V + diag(w_eig_inv2) (+ v0 v0^T / h_b) = L L^T
  Lane g[6][D];               // E V L^-T
  Vec rx, rc;                 // residuals
  Lane rb;
  Vec rhs_x, rhs_c, kkt_v;  // a KKT right-hand side, and L^-1 of its reduced x part
  Vec rc_eig;               // V^T rhs_c
  Lane rhs_b;
  Vec orig_x, orig_c, fix_x, fix_zs;  // iterative refinement: the right-hand side, a correction
  Lane orig_b, fix_zb;
  Vec x1, zs1, x2, zs2,  // zs: scaled duals W z
      dx, dzc, dsc, ds_scaled, dz_scaled;
  Vec kkt_v_saved;  // lambda \ r_s of the current pass
  Lane vb_saved;
  Lane zb1, zb2, dzb, dsb, dsb_scaled, dzb_scaled;
  Vec wx, ws, wz;  // the last optimal point, divided by tau: a warm start
  Lane wsb, wzb;
};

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
           PerPack<detail::ExactPack<D>>& cs);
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
