// The library example of README.md, compiled and run so that it stays true: the code
// between the markers must be the README's C++ block, character for character.
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

// --- README example begins ---
#include <handsim/gfo/sigma_solver.h>

using namespace handsim::gfo;

double grip_three_fingers() {
  // Three fingertips on a 3 x 3 x 6 cm box, positions relative to its centre of mass.
  const Contact contacts[] = {
      {{0.015, 0.0, 0.0}, {-1, 0, 0}, /*mu=*/1.0},
      {{-0.015, 0.005, 0.0}, {1, 0, 0}, 1.0},
      {{-0.015, -0.005, 0.0}, {1, 0, 0}, 1.0},
  };
  Vector6d Q;  // what the fingers must apply: hold 0.1 kg against gravity
  Q << 0, 0, 0.981, 0, 0, 0;
  HandSigmaSolver solver;  // keep it across control periods: no allocation per solve
  const GraspProblem problem{ContactModel::kPoint, contacts, Q, /*mass=*/0.1};
  const SigmaParams params{.alpha = 0.95};
  const auto& r = solver.solve(problem, params);          // cold: sigma_i = M g / (mu m)
  if (!r.converged()) return 0;                           // r.message says why
  const auto& next = solver.solve_warm(problem, params);  // next period: warm start
  return next.force(0).x();  // N, world frame, applied by finger 1 to the box
}
// --- README example ends ---

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The text between `begin` and `end` (exclusive), "" if either is missing.
std::string between(const std::string& s, const std::string& begin, const std::string& end) {
  const auto a = s.find(begin);
  if (a == std::string::npos) return "";
  const auto b = s.find(end, a + begin.size());
  return b == std::string::npos ? "" : s.substr(a + begin.size(), b - a - begin.size());
}

}  // namespace

TEST(ReadmeExample, IsTheReadmesCode) {
  const std::string readme = between(slurp(HANDSIM_SOURCE_DIR "/README.md"), "```cpp\n", "```");
  const std::string here = between(slurp(__FILE__), "// --- README example begins ---\n",
                                   "// --- README example ends ---");
  ASSERT_FALSE(readme.empty());
  EXPECT_EQ(readme, here);
}

TEST(ReadmeExample, ConvergesAndSqueezes) {
  const double fx = grip_three_fingers();  // 0 when a solve does not converge
  ASSERT_TRUE(std::isfinite(fx));
  // Finger 1 pushes along its inward normal -x, and balances fingers 2 and 3 together.
  EXPECT_LT(fx, -1e-3);
}
