// The exact solver's KKT systems [P A^T; A -H] (H = W^2 per cone, 0 for the zero cone),
// solved by elimination of the cone duals and then of u: M = P + W^-2 (+ e0 e0^T / h_b)
// per contact, and the 6 x 6 Schur complement S = sum E M^-1 E^T. Near the optimum W^-2
// has eigenvalues from 1e-10 to 1e10 along directions oblique to the axes, and rounding
// in the product W^-2 r and in M^-1 spreads the error of the large ones over all the
// components. Each cone's block is therefore solved in W's eigenbasis V (known in closed
// form), where W^-2 is diagonal: M' = V^T P V + diag(w_eig^-2) has its large entries on
// the diagonal, where Cholesky resolves them without spreading. Both are positive
// definite, so Cholesky needs no pivoting.
#include <algorithm>

#include "exact_stages.h"

namespace handsim::gfo::detail {

template <int D>
bool factor_kkt(Packs<D> packs, Schur& schur) {
  Lane S[6][6];
  for (int a = 0; a < 6; ++a)
    for (int c = 0; c <= a; ++c) S[a][c].setZero();
  for (ExactPack<D>& pack : packs) {
    const ConeData<D>& data = pack.data;
    ConeWork<D>& work = pack.work;
    Lane M[D][D];
    const Lane bound_weight = data.bounded / work.h_b;
    for (int a = 0; a < D; ++a)
      for (int c = 0; c <= a; ++c) {
        Lane v = work.v_mat[0][a] * data.p[0] * work.v_mat[0][c];
        if (data.any_bounded) v += bound_weight * work.v_mat[0][a] * work.v_mat[0][c];
        for (int row = 1; row < D; ++row)
          v += work.v_mat[row][a] * data.p[row] * work.v_mat[row][c];
        M[a][c] = v;
      }
    for (int a = 0; a < D; ++a) M[a][a] += work.w_eig_inv2[a];
    if (!work.chol.factor(M)) return false;
    // M = L L^T: E V M^-1 (E V)^T = G G^T with G = E V L^-T, by forward substitution.
    for (int j = 0; j < D; ++j)
      for (int a = 0; a < 6; ++a) {
        Lane v = data.E[a][0] * work.v_mat[0][j];
        for (int row = 1; row < D; ++row) v += data.E[a][row] * work.v_mat[row][j];
        for (int l = 0; l < j; ++l) v -= work.chol.lower(j, l) * work.g[a][l];
        work.g[a][j] = v * work.chol.inv_diag(j);
      }
    for (int a = 0; a < 6; ++a)
      for (int c = 0; c <= a; ++c)
        for (int j = 0; j < D; ++j) S[a][c] += work.g[a][j] * work.g[c][j];
  }
  double schur_sum[6][6];
  for (int a = 0; a < 6; ++a)
    for (int c = 0; c <= a; ++c) schur_sum[a][c] = S[a][c].sum();
  if (schur.chol.factor(schur_sum)) return true;
  // Close to a certificate of infeasibility most contacts' M^-1 vanish and S can lose
  // rank. Then 1e-12 of its largest diagonal entry is added to the diagonal: the
  // direction is slightly inexact, which the next iteration's residuals (computed
  // afresh) and, with bounds, the refinement against the full system absorb. Only where
  // the plain factorisation fails, which would otherwise end the solve.
  constexpr double kSchurRegularisation = 1e-12;
  double big = 0;
  for (int a = 0; a < 6; ++a) big = std::max(big, schur_sum[a][a]);
  for (int a = 0; a < 6; ++a) schur_sum[a][a] += kSchurRegularisation * big;
  return schur.chol.factor(schur_sum);
}

namespace {

// One solve with the factors, without refinement.
template <int D>
void solve_once(Packs<D> packs, const Schur& schur, KktSolution<D> ConeWork<D>::*out,
                Vector6d& out_y, bool xc_zero) {
  Lane tl[6];
  for (int a = 0; a < 6; ++a) tl[a].setZero();
  for (ExactPack<D>& pack : packs) {
    const ConeData<D>& data = pack.data;
    ConeWork<D>& work = pack.work;
    if (xc_zero && !data.any_bounded) {
      for (int j = 0; j < D; ++j) work.rc_eig[j].setZero(), work.kkt_v[j].setZero();
      continue;
    }
    Lane rt[D];
    if (xc_zero) {
      for (int j = 0; j < D; ++j) work.rc_eig[j].setZero(), rt[j].setZero();
    } else {
      for (int j = 0; j < D; ++j) {
        Lane c = work.v_mat[0][j] * work.rhs_c[0], x = work.v_mat[0][j] * work.rhs_x[0];
        for (int row = 1; row < D; ++row) {
          c += work.v_mat[row][j] * work.rhs_c[row];
          x += work.v_mat[row][j] * work.rhs_x[row];
        }
        work.rc_eig[j] = c;
        rt[j] = x - work.w_eig_inv2[j] * c;
      }
    }
    if (data.any_bounded) {
      const Lane f = work.rhs_b / work.h_b;  // rhs_b is 0 where unbounded
      for (int j = 0; j < D; ++j) rt[j] += f * work.v_mat[0][j];
    }
    work.chol.solve_lower(rt);
    for (int j = 0; j < D; ++j) work.kkt_v[j] = rt[j];
    for (int a = 0; a < 6; ++a)
      for (int j = 0; j < D; ++j) tl[a] += work.g[a][j] * rt[j];
  }
  double t[6];
  for (int a = 0; a < 6; ++a) t[a] = tl[a].sum() - schur.rhs_y(a);
  schur.chol.solve_in_place(t);
  for (int a = 0; a < 6; ++a) out_y(a) = t[a];
  for (ExactPack<D>& pack : packs) {
    const ConeData<D>& data = pack.data;
    ConeWork<D>& work = pack.work;
    Lane xe[D], ze[D];  // du and W dz in the eigenbasis
    for (int j = 0; j < D; ++j) {
      Lane v = work.kkt_v[j];
      for (int a = 0; a < 6; ++a) v -= work.g[a][j] * t[a];
      xe[j] = v;
    }
    work.chol.solve_upper(xe);
    // W dz = -W^-1 (du + rhs_c): diagonal here, so W^-2 is never applied.
    for (int j = 0; j < D; ++j) ze[j] = -work.w_eig_inv[j] * (xe[j] + work.rc_eig[j]);
    KktSolution<D>& sol = work.*out;
    for (int row = 0; row < D; ++row) {
      Lane vx = work.v_mat[row][0] * xe[0], vz = work.v_mat[row][0] * ze[0];
      for (int j = 1; j < D; ++j) {
        vx += work.v_mat[row][j] * xe[j];
        vz += work.v_mat[row][j] * ze[j];
      }
      sol.x[row] = vx;
      sol.z[row] = vz;
    }
    if (data.any_bounded)
      sol.zb = data.bounded * ((sol.x[0] - work.rhs_b) / work.h_b);
    else
      sol.zb.setZero();
  }
}

}  // namespace

// A normal-force bound adds e0 e0^T / h_b to M, with 1/h_b large when it is active: a
// second large term, oblique to the eigenbasis. With bounds each solve is therefore
// refined against the residual of the full system; without, the eigenbasis solve is
// accurate to rounding (residuals ~1e-15 relative on the paper's examples) and the
// refinement would only cost.
template <int D>
void solve_kkt(Packs<D> packs, Schur& schur, int num_bounds, KktSolution<D> ConeWork<D>::*out,
               Vector6d& out_y, bool xc_zero) {
  if (num_bounds == 0) {
    solve_once<D>(packs, schur, out, out_y, xc_zero);
    return;
  }
  constexpr int kRefinements = 3;
  constexpr double kRefineTolerance = 1e-14;
  const Vector6d orig_y = schur.rhs_y;
  double rhs_norm = max_abs(orig_y, 1.0);
  for (ExactPack<D>& pack : packs) {
    ConeWork<D>& work = pack.work;
    for (int j = 0; j < D; ++j) {
      work.orig_x[j] = work.rhs_x[j];
      work.orig_c[j] = work.rhs_c[j];
    }
    work.orig_b = work.rhs_b;
    rhs_norm = pack_max_abs(work.orig_x, pack.data.active, rhs_norm);
    rhs_norm = pack_max_abs(work.orig_c, pack.data.active, rhs_norm);
    rhs_norm = pack_max_abs(work.orig_b, pack.data.active, rhs_norm);
  }
  solve_once<D>(packs, schur, out, out_y, xc_zero);
  for (int pass = 0; pass < kRefinements; ++pass) {
    Lane ryl[6];
    for (int a = 0; a < 6; ++a) ryl[a].setZero();
    double residual = 0;
    for (ExactPack<D>& pack : packs) {
      const ConeData<D>& data = pack.data;
      ConeWork<D>& work = pack.work;
      const KktSolution<D>& sol = work.*out;
      // Residuals in the scaled variable: W^2 (condition 1/mu^2 near the optimum) never
      // appears, only W and W^-1.
      Lane wz[D], winv_z[D], ety[D];
      work.nt.apply(sol.z, wz);
      work.nt.apply_inverse(sol.z, winv_z);
      pack_et_y<D>(data, out_y, ety);
      for (int row = 0; row < D; ++row) {
        work.rhs_x[row] = work.orig_x[row] - (data.p[row] * sol.x[row] + ety[row] - winv_z[row]);
        work.rhs_c[row] = work.orig_c[row] + sol.x[row] + wz[row];
      }
      if (data.any_bounded) {
        work.rhs_x[0] -= sol.zb;
        work.rhs_b = data.bounded * (work.orig_b - (sol.x[0] - work.h_b * sol.zb));
      }
      pack_add_e_x<D>(data, sol.x, ryl);
      residual = pack_max_abs(work.rhs_x, data.active, residual);
      residual = pack_max_abs(work.rhs_c, data.active, residual);
      residual = pack_max_abs(work.rhs_b, data.active, residual);
    }
    for (int a = 0; a < 6; ++a) schur.rhs_y(a) = orig_y(a) - ryl[a].sum();
    residual = max_abs(schur.rhs_y, residual);
    // Early iterations are accurate to rounding already.
    if (residual <= kRefineTolerance * rhs_norm) break;
    Vector6d fix_y;
    solve_once<D>(packs, schur, &ConeWork<D>::fix, fix_y, false);
    out_y += fix_y;
    for (ExactPack<D>& pack : packs) {
      ConeWork<D>& work = pack.work;
      KktSolution<D>& sol = work.*out;
      for (int j = 0; j < D; ++j) {
        sol.x[j] += work.fix.x[j];
        sol.z[j] += work.fix.z[j];
      }
      sol.zb += work.fix.zb;
    }
  }
}

template <int D>
void solve_kkt_for_b(Packs<D> packs, Schur& schur, const Embedding& e, Vector6d& out_y) {
  for (ExactPack<D>& pack : packs) {
    ConeWork<D>& work = pack.work;
    for (int j = 0; j < D; ++j) work.rhs_x[j].setZero(), work.rhs_c[j].setZero();
    work.rhs_b = pack.data.ub;
  }
  schur.rhs_y = e.b;
  solve_kkt<D>(packs, schur, e.num_bounds, &ConeWork<D>::for_b, out_y, true);
}

template bool factor_kkt<3>(Packs<3>, Schur&);
template bool factor_kkt<4>(Packs<4>, Schur&);
template void solve_kkt<3>(Packs<3>, Schur&, int, KktSolution<3> ConeWork<3>::*, Vector6d&, bool);
template void solve_kkt<4>(Packs<4>, Schur&, int, KktSolution<4> ConeWork<4>::*, Vector6d&, bool);
template void solve_kkt_for_b<3>(Packs<3>, Schur&, const Embedding&, Vector6d&);
template void solve_kkt_for_b<4>(Packs<4>, Schur&, const Embedding&, Vector6d&);

}  // namespace handsim::gfo::detail
