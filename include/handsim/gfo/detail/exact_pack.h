// The exact solver's per-contact state, kLanes contacts at once (one per SIMD lane; lanes
// past `count` are padding), in each contact's cone coordinates u (PCWF: (mu f_n, f_t1,
// f_t2); SFCE: (f_n, f_t1/mu, f_t2/mu, m/mut)), where the friction cone is the standard
// second-order cone. Split as MuJoCo splits mjModel and mjData: what the problem is
// (ConeData, set once per solve), where the method is (ConePoint), and what an iteration
// computes on the way (ConeWork). Internal: public only so that the solver object holds
// it inline and a solve never allocates.
#pragma once

#include <span>

#include "handsim/gfo/detail/lanes.h"
#include "handsim/gfo/detail/small_cholesky.h"
#include "handsim/gfo/detail/soc.h"

namespace handsim::gfo::detail {

template <int D>
using LaneVector = Lane[D];  // a D-vector per lane

// The problem of a pack's contacts: min 1/2 u^T P u with E u = b, u in K, u0 <= ub.
template <int D>
struct ConeData {
  int count = 0;  // contacts in this pack
  bool any_bounded = false;
  Lane E[6][D];         // E[a][j]: row a of the scaled wrench of coordinate j
  Lane R[3][3];         // world <- contact frame (n, t1, t2)
  LaneVector<D> scale;  // physical component = scale * u
  LaneVector<D> p;      // diagonal of P (objective 1/2 u^T P u = F^T F)
  Lane bounded, ub;     // 1 where u0 has a bound ub (scaled units), else 0 and 0
  Lane active;          // 1 for a contact, 0 for padding
};

// A point of the embedding: u (primal), s (slack of u in K), z (dual of the cone); sb, zb
// the slack and dual of the bound.
template <int D>
struct ConePoint {
  LaneVector<D> x, s, z;
  Lane sb, zb;
};

// A solution of one KKT system: du, W dz (or dz, for the starting point), dzb.
template <int D>
struct KktSolution {
  LaneVector<D> x, z;
  Lane zb;
};

// What an iteration computes: the cone's scaling, the factors of the KKT system, its
// right-hand sides and solutions, and the search direction.
template <int D>
struct ConeWork {
  // Nesterov-Todd scaling W, lambda = W z, and the bound's sqrt(sb zb) and sb / zb.
  NtScaling<D> nt;
  LaneVector<D> lambda;
  Lane inv_lambda0;
  Lane lambda_b, h_b;
  // The KKT systems are solved in W's eigenbasis V (W = V diag(1 / w_eig_inv) V^T), where
  // W^-2 is diagonal: see factor_kkt().
  Lane v_mat[D][D];
  LaneVector<D> w_eig_inv, w_eig_inv2;  // inverse eigenvalues of W, and their squares
  Cholesky<D, Lane> chol;               // M = V^T P V + diag(w_eig_inv2) (+ v0 v0^T / h_b)
  Lane g[6][D];                         // E V L^-T
  // Residuals of the embedding at the current point.
  LaneVector<D> rx, rc;
  Lane rb;
  // A KKT right-hand side, L^-1 of its reduced x part, and V^T rhs_c.
  LaneVector<D> rhs_x, rhs_c, kkt_v, rc_eig;
  Lane rhs_b;
  // Iterative refinement: the original right-hand side, and a correction.
  LaneVector<D> orig_x, orig_c;
  Lane orig_b;
  KktSolution<D> fix;
  // The solutions for (0, b) and for the residuals; the combined direction.
  KktSolution<D> for_b, for_residual;
  LaneVector<D> dx, dzc, dsc, ds_scaled, dz_scaled;  // scaled: in lambda's space
  LaneVector<D> kkt_v_saved;                         // lambda \ r_s of the current pass
  Lane vb_saved;
  Lane dzb, dsb, dsb_scaled, dzb_scaled;
};

template <int D>
struct ExactPack {
  ConeData<D> data;
  ConePoint<D> point;
  ConePoint<D> warm;  // the last optimal point divided by tau: a warm start
  ConeWork<D> work;
};

// The packs of one solve.
template <int D>
using Packs = std::span<ExactPack<D>>;

}  // namespace handsim::gfo::detail
