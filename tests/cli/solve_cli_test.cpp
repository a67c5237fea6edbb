// End-to-end: the handsim executable on the shipped grasp files and on bad input.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include "cli_runner.h"

namespace {

using handsim::testing::CliRun;
using handsim::testing::handsim;
using handsim::testing::slurp;

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + std::to_string(getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(SolveCli, Example1JsonReproducesThePaper) {
  const CliRun r = handsim("solve scenes/grasps/paper_example1.yaml --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "converged");
  EXPECT_EQ(j["iterations"], 32);
  EXPECT_NEAR(j["norm"].get<double>(), 19.57, 0.005);
  const double published[4][3] = {{-0.0189, -0.9005, 1.5392},
                                  {0.7673, 3.4715, 1.2974},
                                  {-12.0835, 3.9651, 5.5229},
                                  {11.3351, -6.5361, 1.4505}};
  ASSERT_EQ(j["forces"].size(), 4u);
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(j["forces"][i][k].get<double>(), published[i][k], 1e-3);
  EXPECT_EQ(j["ratios"].size(), 4u);
  EXPECT_EQ(j["sigma"].size(), 4u);
  EXPECT_LT(j["equilibrium_error"].get<double>(), 1e-12);
  EXPECT_FALSE(j.contains("time_us"));
}

TEST(SolveCli, TableAndTimings) {
  const CliRun r = handsim("solve scenes/grasps/paper_example1.yaml --repeat 50");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("sqrt(F^T F) = 19.57"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("iterations = 32, status = converged"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("-12.0835"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("over 50 solves"), std::string::npos) << r.out;
  const CliRun j = handsim("solve scenes/grasps/paper_example1.yaml --repeat 50 --json");
  const auto json = nlohmann::json::parse(j.out);
  EXPECT_EQ(json["time_us"]["repeat"], 50);
  EXPECT_GT(json["time_us"]["median"].get<double>(), 0);
  EXPECT_LE(json["time_us"]["min"].get<double>(), json["time_us"]["median"].get<double>());
}

TEST(SolveCli, ExactAndBothGiveTheOptimumAndTheSubOptimality) {
  const CliRun e = handsim("solve scenes/grasps/paper_example1.yaml --method exact --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["method"], "exact");
  EXPECT_EQ(j["status"], "optimal");
  EXPECT_NEAR(j["norm"].get<double>(), 14.6539, 5e-5);  // CVXOPT's optimum
  EXPECT_LE(j["gap"].get<double>(), 1e-9);
  EXPECT_LT(j["equilibrium_error"].get<double>(), 1e-9);

  const CliRun b = handsim("solve scenes/grasps/paper_example1.yaml --method both --json");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto jb = nlohmann::json::parse(b.out);
  EXPECT_EQ(jb["sigma"]["iterations"], 32);
  EXPECT_NEAR(jb["suboptimality"].get<double>(), 19.5716 / 14.6539, 1e-4);
  const CliRun t = handsim("solve scenes/grasps/paper_example1.yaml --method both");
  EXPECT_NE(t.out.find("sub-optimality: sqrt(F^T F) sigma / exact = 19.5716 / 14.6539 = 1.3356"),
            std::string::npos)
      << t.out;
}

TEST(SolveCli, ExactInfeasibleExitsThreeWithACertificate) {
  const CliRun r =
      handsim("solve scenes/grasps/paper_example1.yaml --method exact --friction 0.3 --json");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "infeasible");
  EXPECT_EQ(j["certificate"].size(), 6u);
  EXPECT_TRUE(j["forces"].empty());
  const CliRun bad = handsim("solve scenes/grasps/paper_example1.yaml --method fastest");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--method must be sigma, exact or both"), std::string::npos) << bad.err;
}

TEST(SolveCli, NormalForceBoundFromTheFile) {
  const std::string path = write_temp("bounded.yaml", R"(model: point
mass: 1.0
wrench: [0, 0, 9.81, 0, 2, 0]
friction: 0.6
max_normal_force: 8.5
contacts:
  - {position: [-0.5, -0.5, -1], normal: [0, 0, 1]}
  - {position: [0, -1, -0.5], normal: [0, 1, 0]}
  - {position: [1, -0.5, 0], normal: [-1, 0, 0]}
  - {position: [-1, 0.5, 0.5], normal: [1, 0, 0], max_normal_force: 20}
)");
  const CliRun r = handsim("solve " + path + " --method exact --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(-j["forces"][2][0].get<double>(), 8.5, 1e-6);  // contact 3 at its bound
  EXPECT_GT(j["norm"].get<double>(), 14.6539);
}

TEST(MarginCli, PaperExample1Margins) {
  const CliRun r = handsim("margin scenes/grasps/paper_example1.yaml --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const double exact = j["mu_min_exact"].get<double>();
  const double sigma = j["mu_min_sigma"].get<double>();
  EXPECT_GT(exact, 0.3);  // infeasible at 0.3 (test above), feasible at 0.6
  EXPECT_LT(exact, 0.6);
  EXPECT_GE(sigma, exact);  // the method needs strictly feasible forces
  EXPECT_LE(sigma, 0.6);    // it converges at the file's mu
  // Just above each margin the problem is solved, just below it is not.
  auto solve = [](const char* method, double mu) {
    char cmd[200];
    std::snprintf(cmd, sizeof cmd,
                  "solve scenes/grasps/paper_example1.yaml --method %s --friction %.6f", method,
                  mu);
    return handsim(cmd).exit_code;
  };
  EXPECT_EQ(solve("exact", exact + 1e-4), 0);
  EXPECT_EQ(solve("exact", exact - 1e-4), 3);
  EXPECT_EQ(solve("sigma", sigma + 1e-4), 0);
  EXPECT_EQ(solve("sigma", sigma - 1e-4), 3);
}

TEST(MarginCli, RepeatTimesTheSameSearchAgain) {
  const CliRun r = handsim("margin scenes/grasps/paper_example1.yaml --json --repeat 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["exact_search_repeat"], 3);
  EXPECT_GT(j["exact_search_median_us"].get<double>(), 0);
  EXPECT_LE(j["exact_search_min_us"].get<double>(), j["exact_search_median_us"].get<double>());
  EXPECT_GE(j["exact_iterations"].get<int>(), j["exact_solves"].get<int>());
  EXPECT_EQ(handsim("margin scenes/grasps/paper_example1.yaml --repeat 0").exit_code, 2);
}

TEST(SolveCli, Example2SoftConverges) {
  const CliRun r = handsim("solve scenes/grasps/paper_example2.yaml --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["model"], "soft");
  EXPECT_EQ(j["forces"][0].size(), 4u);  // force and torsional moment
  EXPECT_LT(j["equilibrium_error"].get<double>(), 1e-12);
}

// A grasp on which the sigma method gets every force inside its cone only with a weight at
// its cap, at 1.05e8 N against the exact optimum's 1.55 N (found by a random search of
// 4-contact grasps on the task's box at mu 0.8): its own status and exit code, 4.
TEST(SolveCli, ForcesInsideTheConesOnlyAtTheWeightCapAreNotConverged) {
  const std::string file = write_temp("at_bound.yaml", R"(model: point
mass: 0.1
wrench: [0.6681, -0.8358, -0.1551, 0.0432, 0.0105, 0.0073]
friction: 0.8
contacts:
  - {position: [0.015, 0.0115, -0.025], normal: [-1, 0, 0]}
  - {position: [-0.015, 0, 0.0052], normal: [1, 0, 0]}
  - {position: [0.0046, 0.015, 0.0241], normal: [0, -1, 0]}
  - {position: [0.0043, -0.015, 0.0047], normal: [0, 1, 0]}
)");
  const CliRun r = handsim("solve '" + file + "' --json");
  EXPECT_EQ(r.exit_code, 4) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "weights_at_bound");
  EXPECT_GT(j["norm"].get<double>(), 1e6);
  EXPECT_NE(j["message"].get<std::string>().find("bound"), std::string::npos);
  const CliRun both = handsim("solve '" + file + "' --method both --json");
  EXPECT_EQ(both.exit_code, 4);
  const auto jb = nlohmann::json::parse(both.out);
  EXPECT_EQ(jb["exact"]["status"], "optimal");
  EXPECT_LT(jb["exact"]["norm"].get<double>(), 2.0);
}

TEST(SolveCli, OptionsOverrideTheFile) {
  // b = 1 is the literal rule of the paper's text: it never converges on Example 1.
  const CliRun r =
      handsim("solve scenes/grasps/paper_example1.yaml --dead-band 1 --max-iterations 300 --json");
  EXPECT_EQ(r.exit_code, 3);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "not_converged");
  EXPECT_EQ(j["iterations"], 300);
  const CliRun a =
      handsim("solve scenes/grasps/paper_example1.yaml --alpha 0.95 --friction 0.8 --json");
  ASSERT_EQ(a.exit_code, 0);
  const auto ja = nlohmann::json::parse(a.out);
  EXPECT_EQ(ja["solver"]["alpha"], 0.95);
  EXPECT_EQ(ja["friction"][2], 0.8);
}

TEST(SolveCli, DegenerateGraspExitsThree) {
  const std::string f = write_temp("collinear.yaml", R"(model: point
mass: 0.1
wrench: [0, 0, 1, 0, 0, 0]
friction: 1
contacts:
  - {position: [-0.01, 0, 0], normal: [1, 0, 0]}
  - {position: [0, 0, 0], normal: [0, 1, 0]}
  - {position: [0.01, 0, 0], normal: [-1, 0, 0]}
)");
  const CliRun r = handsim("solve '" + f + "' --json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(nlohmann::json::parse(r.out)["status"], "degenerate_grasp");
}

TEST(SolveCli, BadInputExitsTwoWithAPosition) {
  const std::string f = write_temp("bad.yaml", "model: point\nmass: 1\nwrench: [1, 2]\n");
  CliRun r = handsim("solve '" + f + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.yaml:3:9: key 'wrench': expected a list of 6 numbers"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(r.out.empty());
  r = handsim("solve scenes/grasps/paper_example1.yaml --alpha 1.5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("alpha must be in (0, 1)"), std::string::npos) << r.err;
  r = handsim("solve scenes/grasps/paper_example1.yaml --alpha fast");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--alpha: expected a finite number"), std::string::npos) << r.err;
  r = handsim("solve scenes/grasps/paper_example1.yaml --frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown option --frobnicate"), std::string::npos) << r.err;
  r = handsim("solve");
  EXPECT_EQ(r.exit_code, 2);
  r = handsim("solve /nonexistent.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent.yaml: cannot open file"), std::string::npos) << r.err;
  r = handsim("transmogrify");
  EXPECT_EQ(r.exit_code, 2);
}

TEST(SolveCli, HelpDescribesTheCommands) {
  CliRun r = handsim("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("solve FILE"), std::string::npos);
  r = handsim("solve --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--repeat N"), std::string::npos);
}

}  // namespace
