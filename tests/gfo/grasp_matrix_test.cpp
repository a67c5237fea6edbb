#include "handsim/gfo/grasp_matrix.h"

#include <gtest/gtest.h>

#include "paper_examples.h"

namespace handsim::gfo {
namespace {

// W F must be the net force and the net moment sum r_i x f_i (+ m_i n_i) about the CoM.
TEST(GraspMatrix, AppliesForcesAndMomentsAboutTheCentreOfMass) {
  for (ContactModel model : {ContactModel::kPoint, ContactModel::kSoft}) {
    const auto contacts = testing::example2_contacts();
    const int d = vars_per_contact(model);
    const Eigen::MatrixXd W = grasp_matrix(model, contacts);
    ASSERT_EQ(W.rows(), 6);
    ASSERT_EQ(W.cols(), 4 * d);
    Eigen::VectorXd F = Eigen::VectorXd::LinSpaced(4 * d, -1.3, 2.1);
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d f = F.segment<3>(d * i);
      force += f;
      moment += contacts[i].p_OC_W.cross(f);
      if (d == 4) moment += F(d * i + 3) * contacts[i].n_W;
    }
    const Vector6d Q = W * F;
    EXPECT_LT((Q.head<3>() - force).norm(), 1e-12);
    EXPECT_LT((Q.tail<3>() - moment).norm(), 1e-12);
    EXPECT_LT(equilibrium_error(model, contacts, F, Q), 1e-15);
  }
}

TEST(GraspMatrix, FrictionRatioAndCone) {
  const Contact c{{0, 0, 0}, {0, 0, 1}, 0.5, 0.25};
  Eigen::Vector3d f(0.3, 0.4, 2.0);  // ||F_t|| = 0.5
  EXPECT_DOUBLE_EQ(friction_ratio(ContactModel::kPoint, c, f), 0.25);
  EXPECT_TRUE(inside_cone(ContactModel::kPoint, c, f));
  f.z() = 1.0;  // ratio 0.5 = mu: on the boundary counts as outside (strict cone)
  EXPECT_FALSE(inside_cone(ContactModel::kPoint, c, f));
  f.z() = -1.0;
  EXPECT_EQ(friction_ratio(ContactModel::kPoint, c, f), kRatioNotPushing);
  EXPECT_FALSE(inside_cone(ContactModel::kPoint, c, f));
  // SFCE: sqrt(0.5^2 + (0.5/0.25)^2 0.1^2) / 2 = sqrt(0.29) / 2.
  Eigen::Vector4d g(0.3, 0.4, 2.0, 0.1);
  EXPECT_DOUBLE_EQ(friction_ratio(ContactModel::kSoft, c, g), std::sqrt(0.29) / 2.0);
}

TEST(GraspMatrix, AnalysisFindsRankAndIsUnitFree) {
  const auto contacts = testing::example1_contacts();
  const GraspAnalysis a = analyze_grasp(ContactModel::kPoint, contacts);
  EXPECT_EQ(a.rank, 6);
  EXPECT_GT(a.condition_number, 1);
  EXPECT_LT(a.condition_number, 10);
  auto mm = contacts;
  for (auto& c : mm) c.p_OC_W *= 1000;
  EXPECT_NEAR(analyze_grasp(ContactModel::kPoint, mm).condition_number, a.condition_number,
              1e-9 * a.condition_number);
  // Two point contacts cannot resist a moment about the line joining them.
  const std::vector<Contact> two(contacts.begin(), contacts.begin() + 2);
  EXPECT_EQ(analyze_grasp(ContactModel::kPoint, two).rank, 5);
  EXPECT_EQ(analyze_grasp(ContactModel::kSoft, two).rank, 6);
}

}  // namespace
}  // namespace handsim::gfo
