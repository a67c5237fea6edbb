#include "handsim/gfo/grasp_matrix.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

namespace handsim::gfo {

Eigen::MatrixXd grasp_matrix(ContactModel model, std::span<const Contact> contacts) {
  Eigen::MatrixXd W(6, vars_per_contact(model) * static_cast<int>(contacts.size()));
  fill_grasp_matrix(model, contacts, 1.0, W);
  return W;
}

double grasp_length_scale(std::span<const Contact> contacts) {
  double l = 0;
  for (const Contact& c : contacts) l = std::max(l, c.p_OC_W.norm());
  return l > 0 ? l : 1.0;
}

double friction_ratio(ContactModel model, const Contact& contact,
                      const Eigen::Ref<const Eigen::VectorXd>& f) {
  const Eigen::Vector3d force = f.head<3>();
  const double fn = force.dot(contact.n_W);
  if (!(fn > 0)) return kRatioNotPushing;
  double t2 = (force - fn * contact.n_W).squaredNorm();
  if (model == ContactModel::kSoft) {
    const double m = f(3) * contact.mu / contact.mu_torsion;
    t2 += m * m;
  }
  return std::sqrt(t2) / fn;
}

double equilibrium_error(ContactModel model, std::span<const Contact> contacts,
                         const Eigen::Ref<const Eigen::VectorXd>& F, const Vector6d& Q) {
  const double l = grasp_length_scale(contacts);
  const int d = vars_per_contact(model);
  Eigen::MatrixXd W(6, d * static_cast<int>(contacts.size()));
  fill_grasp_matrix(model, contacts, l, W);
  Vector6d Q_s = Q;
  Q_s.tail<3>() /= l;
  const Eigen::VectorXd residual = W * F - Q_s;
  // Moment components of F (SFCE) are compared in N as well: m / l.
  Eigen::VectorXd F_s = F;
  if (d == 4)
    for (int i = 0; i < static_cast<int>(contacts.size()); ++i) F_s(d * i + 3) /= l;
  const double scale = std::max({Q_s.norm(), F_s.norm(), std::numeric_limits<double>::min()});
  return residual.norm() / scale;
}

GraspAnalysis analyze_grasp(ContactModel model, std::span<const Contact> contacts) {
  GraspAnalysis a;
  a.length_scale = grasp_length_scale(contacts);
  const int d = vars_per_contact(model);
  const int n = d * static_cast<int>(contacts.size());
  if (n == 0) {
    a.condition_number = std::numeric_limits<double>::infinity();
    return a;
  }
  Eigen::MatrixXd W(6, n);
  fill_grasp_matrix(model, contacts, a.length_scale, W);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(W);
  const Eigen::VectorXd s = svd.singularValues();
  for (int i = 0; i < s.size(); ++i) a.singular_values(i) = s(i);
  const double smax = s.size() > 0 ? s(0) : 0;
  for (int i = 0; i < s.size(); ++i)
    if (s(i) > kRankTolerance * smax) ++a.rank;
  a.condition_number = a.rank == 6 ? smax / s(5) : std::numeric_limits<double>::infinity();
  return a;
}

}  // namespace handsim::gfo
