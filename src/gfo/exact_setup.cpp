// The exact solver's problem in cone coordinates, and its starting point.
#include <cmath>
#include <limits>

#include "exact_stages.h"

namespace handsim::gfo::detail {

template <int D>
bool load_problem(std::span<const Contact> contacts, const Vector6d& wrench_W, double inv_l,
                  Packs<D> packs, Embedding& e) {
  const int m = static_cast<int>(contacts.size());
  e.b = wrench_W;
  e.b.tail<3>() *= inv_l;
  e.q_norm = e.b.norm();
  if (e.q_norm == 0) return false;
  e.b /= e.q_norm;

  e.num_bounds = 0;
  for (std::size_t q = 0; q < packs.size(); ++q) {
    ConeData<D>& data = packs[q].data;
    data.count = std::min(kLanes, m - static_cast<int>(q) * kLanes);
    for (int a = 0; a < 6; ++a)
      for (int j = 0; j < D; ++j) data.E[a][j].setZero();
    for (int a = 0; a < 3; ++a)
      for (int j = 0; j < 3; ++j) data.R[a][j].setConstant(a == j ? 1.0 : 0.0);
    for (int j = 0; j < D; ++j) {
      data.scale[j].setOnes();
      data.p[j].setConstant(2.0);
    }
    data.bounded.setZero();
    data.ub.setZero();
    data.active.setZero();
    for (int l = 0; l < data.count; ++l) {
      const Contact& c = contacts[q * kLanes + l];
      Eigen::Matrix3d R;
      R.col(0) = c.n_W;
      R.col(1) = c.n_W.unitOrthogonal();
      R.col(2) = c.n_W.cross(Eigen::Vector3d(R.col(1)));
      Eigen::Matrix<double, D, 1> scale;
      if constexpr (D == 3)
        scale << 1.0 / c.mu, 1.0, 1.0;
      else
        scale << 1.0, c.mu, c.mu, c.mu_torsion;
      const Eigen::Vector3d s = c.p_OC_W * inv_l;
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector3d axis = R.col(j);
        const Eigen::Vector3d moment = scale(j) * s.cross(axis);
        for (int a = 0; a < 3; ++a) {
          data.E[a][j](l) = scale(j) * axis(a);
          data.E[a + 3][j](l) = moment(a);
          data.R[a][j](l) = R(a, j);
        }
      }
      if constexpr (D == 4)
        for (int a = 0; a < 3; ++a) data.E[a + 3][3](l) = (scale(3) * inv_l) * c.n_W(a);
      for (int j = 0; j < D; ++j) {
        data.scale[j](l) = scale(j);
        data.p[j](l) = 2.0 * scale(j) * scale(j);
      }
      const bool bounded = std::isfinite(c.max_normal_force);
      data.bounded(l) = bounded ? 1.0 : 0.0;
      data.ub(l) = bounded ? c.max_normal_force / (scale(0) * e.q_norm) : 0.0;
      data.active(l) = 1.0;
      e.num_bounds += bounded;
    }
    data.any_bounded = (data.bounded > 0).any();
  }
  e.degree = m + e.num_bounds;
  return true;
}

// The KKT solution with W = I (the least-squares point of E u = b), s = -z, then both
// shifted into the interior by a multiple of the cone's identity.
template <int D>
bool start(Packs<D> packs, Embedding& e, Schur& schur, double warm_weight, const Vector6d& warm_y) {
  for (ExactPack<D>& pack : packs) {
    ConeWork<D>& work = pack.work;
    for (int a = 0; a < D; ++a)
      for (int c = 0; c < D; ++c) work.v_mat[a][c].setConstant(a == c ? 1.0 : 0.0);
    for (int j = 0; j < D; ++j) work.w_eig_inv[j].setOnes(), work.w_eig_inv2[j].setOnes();
    work.nt.set_identity();
    work.h_b.setOnes();
  }
  if (!factor_kkt<D>(packs, schur)) return false;
  solve_kkt_for_b<D>(packs, schur, e, e.y);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double shift_s = -kInf;
  double shift_z = shift_s;
  for (ExactPack<D>& pack : packs) {
    const ConeData<D>& data = pack.data;
    ConePoint<D>& point = pack.point;
    const KktSolution<D>& sol = pack.work.for_b;
    for (int j = 0; j < D; ++j) {
      point.x[j] = sol.x[j];
      point.z[j] = sol.z[j];
      point.s[j] = -sol.z[j];
    }
    point.zb = sol.zb;
    point.sb = -point.zb;
    shift_s = std::max(shift_s, -lane_min(soc_min_eig<D>(point.s), data.count, kInf));
    shift_z = std::max(shift_z, -lane_min(soc_min_eig<D>(point.z), data.count, kInf));
    for (int l = 0; l < data.count; ++l)
      if (data.bounded(l) > 0) {
        shift_s = std::max(shift_s, -point.sb(l));
        shift_z = std::max(shift_z, -point.zb(l));
      }
  }
  for (ExactPack<D>& pack : packs) {
    const ConeData<D>& data = pack.data;
    ConePoint<D>& point = pack.point;
    if (shift_s >= 0) point.s[0] += 1.0 + shift_s;
    if (shift_z >= 0) point.z[0] += 1.0 + shift_z;
    for (int l = 0; l < kLanes; ++l) {
      if (!(data.bounded(l) > 0)) {
        point.sb(l) = point.zb(l) = 1;  // unused: kept finite
      } else {
        if (shift_s >= 0) point.sb(l) += 1.0 + shift_s;
        if (shift_z >= 0) point.zb(l) += 1.0 + shift_z;
      }
    }
  }
  e.tau = 1;
  e.kappa = 1;
  // Skajaa, Andersen and Ye's warm start of the embedding: a blend with the last optimal
  // point (divided by its tau), kappa shrunk by the same weight.
  const double lw = warm_weight;
  if (lw > 0) {
    e.y = lw * warm_y + (1 - lw) * e.y;
    for (ExactPack<D>& pack : packs) {
      ConePoint<D>& point = pack.point;
      const ConePoint<D>& warm = pack.warm;
      for (int j = 0; j < D; ++j) {
        point.x[j] = lw * warm.x[j] + (1 - lw) * point.x[j];
        point.s[j] = lw * warm.s[j] + (1 - lw) * point.s[j];
        point.z[j] = lw * warm.z[j] + (1 - lw) * point.z[j];
      }
      for (int l = 0; l < pack.data.count; ++l)
        if (pack.data.bounded(l) > 0) {
          point.sb(l) = lw * warm.sb(l) + (1 - lw) * point.sb(l);
          point.zb(l) = lw * warm.zb(l) + (1 - lw) * point.zb(l);
        }
    }
    e.kappa = 1 - lw;
  }
  for (ExactPack<D>& pack : packs) reset_padding<D>(pack.data.count, pack.point);
  return true;
}

template bool load_problem<3>(std::span<const Contact>, const Vector6d&, double, Packs<3>,
                              Embedding&);
template bool load_problem<4>(std::span<const Contact>, const Vector6d&, double, Packs<4>,
                              Embedding&);
template bool start<3>(Packs<3>, Embedding&, Schur&, double, const Vector6d&);
template bool start<4>(Packs<4>, Embedding&, Schur&, double, const Vector6d&);

}  // namespace handsim::gfo::detail
