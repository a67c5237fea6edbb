// One iteration of the exact solver: the embedding's residuals, the cones' scaling, and
// the Mehrotra predictor-corrector step.
#include <cmath>

#include "exact_stages.h"

namespace handsim::gfo::detail {

template <int D>
Residuals residuals(Packs<D> packs, const Embedding& e) {
  Residuals r;
  Lane ryl[6];
  for (int a = 0; a < 6; ++a) ryl[a].setZero();
  r.btz = e.b.dot(e.y);
  r.z_max = max_abs(e.y, 0.0);
  for (ExactPack<D>& pack : packs) {
    const ConeData<D>& data = pack.data;
    const ConePoint<D>& point = pack.point;
    ConeWork<D>& work = pack.work;
    const int n = data.count;
    Lane px[D];
    for (int row = 0; row < D; ++row) px[row] = data.p[row] * point.x[row];
    r.xPx += lane_sum(soc_dot<D>(point.x, px), n);
    pack_add_e_x<D>(data, point.x, ryl);
    Lane ety[D];
    pack_et_y<D>(data, e.y, ety);
    for (int row = 0; row < D; ++row) {
      work.rx[row] = px[row] + ety[row] - point.z[row];
      work.rc[row] = point.s[row] - point.x[row];
    }
    r.sz += lane_sum(soc_dot<D>(point.s, point.z), n);
    if (data.any_bounded) {
      work.rx[0] += data.bounded * point.zb;
      work.rb = data.bounded * (point.x[0] + point.sb - data.ub * e.tau);
      r.btz += lane_sum(data.ub * point.zb, n);
      r.sz += lane_sum(data.bounded * point.sb * point.zb, n);
      r.ry_max = pack_max_abs(work.rb, data.active, r.ry_max);
      for (int l = 0; l < n; ++l)
        if (data.bounded(l) > 0) {
          r.s_max = std::max(r.s_max, std::abs(point.sb(l)));
          r.z_max = std::max(r.z_max, std::abs(point.zb(l)));
        }
    } else {
      work.rb.setZero();
    }
    r.ry_max = pack_max_abs(work.rc, data.active, r.ry_max);
    r.rx_max = pack_max_abs(work.rx, data.active, r.rx_max);
    r.x_max = pack_max_abs(point.x, data.active, r.x_max);
    r.s_max = pack_max_abs(point.s, data.active, r.s_max);
    r.z_max = pack_max_abs(point.z, data.active, r.z_max);
    r.px_max = pack_max_abs(px, data.active, r.px_max);
  }
  for (int a = 0; a < 6; ++a) r.ry(a) = ryl[a].sum() - e.tau * e.b(a);
  r.ry_max = max_abs(r.ry, r.ry_max);
  r.rtau = r.btz + e.kappa + r.xPx / e.tau;
  return r;
}

template <int D>
bool scale_cones(Packs<D> packs) {
  bool ok = true;
  for (std::size_t q = 0; q < packs.size() && ok; ++q) {
    const ConeData<D>& data = packs[q].data;
    const ConePoint<D>& point = packs[q].point;
    ConeWork<D>& work = packs[q].work;
    ok = work.nt.compute(point.s, point.z);
    work.nt.apply(point.z, work.lambda);
    work.inv_lambda0 = 1.0 / work.lambda[0];
    work.nt.eigen(work.v_mat, work.w_eig_inv);
    for (int j = 0; j < D; ++j) work.w_eig_inv2[j] = work.w_eig_inv[j].square();
    if (data.any_bounded) {  // 1 and 1 where unbounded (sb = zb = 1 there)
      work.h_b = point.sb / point.zb;
      work.lambda_b = (point.sb * point.zb).sqrt();
    }
  }
  return ok;
}

namespace {

// Steps beyond kStepCap cannot change alpha (at most 1, and 0.99 of the step), so each
// cone's is computed against that cap rather than the running minimum: the square roots
// and divisions of the cones then do not wait on each other.
constexpr double kStepCap = 1.02;

// The right-hand side of a predictor (affine) or corrector pass, from the residuals, and
// v = lambda \ r_s with r_s = -lambda o lambda (- ds~ o dz~ + sigma mu e).
template <int D>
void set_rhs(Packs<D> packs, bool affine, double eta, double target) {
  for (ExactPack<D>& pack : packs) {
    const ConeData<D>& data = pack.data;
    ConeWork<D>& work = pack.work;
    Lane v[D];
    if (affine) {
      for (int j = 0; j < D; ++j) v[j] = -work.lambda[j];
    } else {
      Lane ll[D], dd[D], rs[D];
      jordan_product<D>(work.lambda, work.lambda, ll);
      jordan_product<D>(work.ds_scaled, work.dz_scaled, dd);
      for (int j = 0; j < D; ++j) rs[j] = -ll[j] - dd[j];
      rs[0] += target;
      jordan_divide<D>(work.lambda, work.nt.inv_lambda_det, work.inv_lambda0, rs, v);
    }
    Lane wv[D];
    work.nt.apply(v, wv);
    for (int j = 0; j < D; ++j) {
      work.rhs_x[j] = -eta * work.rx[j];
      work.rhs_c[j] = -eta * work.rc[j] - wv[j];
      work.kkt_v_saved[j] = v[j];
    }
    if (data.any_bounded) {
      Lane rsb = -work.lambda_b * work.lambda_b;
      if (!affine) rsb += target - work.dsb_scaled * work.dzb_scaled;
      const Lane vb = data.bounded * (rsb / work.lambda_b);
      work.rhs_b = -eta * work.rb - work.h_b.sqrt() * vb;
      work.vb_saved = vb;
    } else {
      work.rhs_b.setZero();
    }
  }
}

// The direction from the two KKT solutions (dz~, ds~ in the scaled space; dx, dz, ds and
// the bound's for the corrector), and the largest step along it, at most `max_step`,
// that keeps every cone and bound in its interior.
template <int D>
double direction_and_max_step(Packs<D> packs, bool affine, double dtau, double max_step) {
  for (ExactPack<D>& pack : packs) {
    const ConeData<D>& data = pack.data;
    ConeWork<D>& work = pack.work;
    const KktSolution<D>& for_b = work.for_b;
    const KktSolution<D>& sol = work.for_residual;
    for (int j = 0; j < D; ++j) {
      work.dz_scaled[j] = sol.z[j] + dtau * for_b.z[j];
      // In the scaled space (s = W lambda, z = W^-1 lambda): ds~ = v - W dz, and the
      // step to the boundary from the well-centred lambda, not from s and z, one of
      // which is close to the boundary near the optimum.
      work.ds_scaled[j] = work.kkt_v_saved[j] - work.dz_scaled[j];
    }
    if (!affine) {  // the predictor's direction is used only in the scaled space
      for (int j = 0; j < D; ++j) work.dx[j] = sol.x[j] + dtau * for_b.x[j];
      work.nt.apply_inverse(work.dz_scaled, work.dzc);
      work.nt.apply(work.ds_scaled, work.dsc);
    }
    const Lane st =
        soc_max_step<D>(work.lambda, work.ds_scaled, kStepCap, work.nt.lambda_det)
            .min(soc_max_step<D>(work.lambda, work.dz_scaled, kStepCap, work.nt.lambda_det));
    max_step = lane_min(st, data.count, max_step);
    if (data.any_bounded) {
      const Lane wb = work.h_b.sqrt();
      work.dzb = sol.zb + dtau * for_b.zb;  // 0 where unbounded
      work.dzb_scaled = wb * work.dzb;
      work.dsb_scaled = work.vb_saved - work.dzb_scaled;
      work.dsb = wb * work.dsb_scaled;
      for (int l = 0; l < data.count; ++l) {
        if (!(data.bounded(l) > 0)) continue;
        if (work.dsb_scaled(l) < 0)
          max_step = std::min(max_step, -work.lambda_b(l) / work.dsb_scaled(l));
        if (work.dzb_scaled(l) < 0)
          max_step = std::min(max_step, -work.lambda_b(l) / work.dzb_scaled(l));
      }
    }
  }
  return max_step;
}

}  // namespace

template <int D>
bool step(Packs<D> packs, Embedding& e, Schur& schur, const Residuals& r) {
  const double tau = e.tau, kappa = e.kappa;
  const double mu = (r.sz + tau * kappa) / (e.degree + 1.0);
  Vector6d y1, y2;
  solve_kkt_for_b<D>(packs, schur, e, y1);
  const double inv_tau = 1.0 / tau;
  double denom = -kappa * inv_tau;
  for (ExactPack<D>& pack : packs) {
    const ConeData<D>& data = pack.data;
    const ConeWork<D>& work = pack.work;
    const KktSolution<D>& for_b = work.for_b;
    Lane t = for_b.z[0] * for_b.z[0];
    for (int j = 1; j < D; ++j) t += for_b.z[j] * for_b.z[j];
    for (int j = 0; j < D; ++j) {
      const Lane diff = for_b.x[j] - pack.point.x[j] * inv_tau;
      t += diff * data.p[j] * diff;
    }
    if (data.any_bounded) t += work.h_b * for_b.zb * for_b.zb;
    denom -= lane_sum(t, data.count);
  }

  // Predictor (affine scaling), then corrector with centring sigma = (1 - a_aff)^3.
  double dtau = 0, dkappa = 0, alpha = 0, sigma = 0;
  Vector6d dy;
  for (int pass = 0; pass < 2; ++pass) {
    const bool affine = pass == 0;
    const double eta = affine ? 1.0 : 1.0 - sigma;
    const double target = affine ? 0.0 : sigma * mu;
    const double rtk = -tau * kappa + (affine ? 0.0 : target - dtau * dkappa);
    set_rhs<D>(packs, affine, eta, target);
    schur.rhs_y = -eta * r.ry;
    solve_kkt<D>(packs, schur, e.num_bounds, &ConeWork<D>::for_residual, y2);
    double num = -eta * r.rtau - rtk * inv_tau - e.b.dot(y2);
    for (const ExactPack<D>& pack : packs) {
      const ConeData<D>& data = pack.data;
      const KktSolution<D>& sol = pack.work.for_residual;
      Lane t = data.p[0] * pack.point.x[0] * sol.x[0];
      for (int j = 1; j < D; ++j) t += data.p[j] * pack.point.x[j] * sol.x[j];
      t *= 2.0 * inv_tau;
      if (data.any_bounded) t += data.ub * sol.zb;
      num -= lane_sum(t, data.count);
    }
    dtau = num / denom;
    dkappa = (rtk - kappa * dtau) * inv_tau;
    dy = y2 + dtau * y1;
    double max_step = kStepCap;
    if (dtau < 0) max_step = std::min(max_step, -tau / dtau);
    if (dkappa < 0) max_step = std::min(max_step, -kappa / dkappa);
    max_step = direction_and_max_step<D>(packs, affine, dtau, max_step);
    if (affine) {
      alpha = std::min(1.0, max_step);
      sigma = (1.0 - alpha) * (1.0 - alpha) * (1.0 - alpha);
    } else {
      // 0.99 of the way to the boundary, as ECOS and Clarabel do.
      alpha = std::min(1.0, 0.99 * max_step);
    }
  }
  if (!(alpha > 0) || !std::isfinite(dtau)) return false;
  e.y += alpha * dy;
  for (ExactPack<D>& pack : packs) {
    ConePoint<D>& point = pack.point;
    const ConeWork<D>& work = pack.work;
    for (int j = 0; j < D; ++j) {
      point.x[j] += alpha * work.dx[j];
      point.s[j] += alpha * work.dsc[j];
      point.z[j] += alpha * work.dzc[j];
    }
    if (pack.data.any_bounded) {  // dsb = dzb = 0 where unbounded
      point.sb += alpha * work.dsb;
      point.zb += alpha * work.dzb;
    }
    reset_padding<D>(pack.data.count, point);
  }
  e.tau += alpha * dtau;
  e.kappa += alpha * dkappa;
  return true;
}

template Residuals residuals<3>(Packs<3>, const Embedding&);
template Residuals residuals<4>(Packs<4>, const Embedding&);
template bool scale_cones<3>(Packs<3>);
template bool scale_cones<4>(Packs<4>);
template bool step<3>(Packs<3>, Embedding&, Schur&, const Residuals&);
template bool step<4>(Packs<4>, Embedding&, Schur&, const Residuals&);

}  // namespace handsim::gfo::detail
