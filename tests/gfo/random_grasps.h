// Random grasps for the solver tests: 3-5 contacts on the faces of the task's box,
// feasible by construction (Q = W F for a random F strictly inside every cone).
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "handsim/gfo/contact.h"
#include "handsim/gfo/grasp_matrix.h"

namespace handsim::gfo::testing {

// Random grasps on a box: 3-5 contacts (or min_m to max_m) on its faces, random
// wrenches, both models.
struct RandomGrasp {
  ContactModel model;
  std::vector<Contact> contacts;
  Vector6d Q;
};

inline RandomGrasp random_grasp(std::mt19937_64& rng, ContactModel model, int min_m = 3,
                                int max_m = 5) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> count(min_m, max_m);
  std::uniform_real_distribution<double> mu(0.4, 1.2);
  const Eigen::Vector3d half(0.015, 0.015, 0.03);  // the task's 3 x 3 x 6 cm box
  RandomGrasp g{model, {}, Vector6d::Zero()};
  const int m = count(rng);
  for (int i = 0; i < m; ++i) {
    // Faces in turn (+x, -x, +y, -y, ...) so that the contacts oppose each other.
    const int axis = (i / 2) % 2;
    const double side = i % 2 == 0 ? 1.0 : -1.0;
    Eigen::Vector3d p(u(rng) * half.x(), u(rng) * half.y(), u(rng) * half.z());
    p(axis) = side * half(axis);
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    n(axis) = -side;
    const double f = mu(rng);
    g.contacts.push_back({p, n, f, 0.5 * f * 0.01});
  }
  // Feasible by construction: Q = W F for a random F strictly inside every cone.
  std::uniform_real_distribution<double> fn(0.1, 2.0), frac(0.0, 0.9), angle(0.0, 2 * M_PI);
  Eigen::VectorXd F(vars_per_contact(model) * m);
  for (int i = 0; i < m; ++i) {
    const Contact& c = g.contacts[i];
    const Eigen::Vector3d t1 = c.n_W.unitOrthogonal(), t2 = c.n_W.cross(t1);
    const double f_n = fn(rng), k = frac(rng), a = angle(rng);
    const double tangential = k * c.mu * f_n;
    if (model == ContactModel::kPoint) {
      F.segment<3>(3 * i) = f_n * c.n_W + tangential * (std::cos(a) * t1 + std::sin(a) * t2);
    } else {
      // Split the elliptic budget between sliding and torsion.
      const double b = angle(rng);
      F.segment<3>(4 * i) =
          f_n * c.n_W + k * c.mu * f_n * std::cos(b) * (std::cos(a) * t1 + std::sin(a) * t2);
      F(4 * i + 3) = k * c.mu_torsion * f_n * std::sin(b);
    }
  }
  g.Q = grasp_matrix(model, g.contacts) * F;
  return g;
}

}  // namespace handsim::gfo::testing
