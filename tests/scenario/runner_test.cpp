#include "handsim/scenario/runner.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "handsim/scenario/csv.h"
#include "scene_fixture.h"

namespace handsim::scenario {
namespace {
namespace fs = std::filesystem;

struct Log : CsvTable {
  double at(std::size_t row, const std::string& name) const {
    const int c = column(name);
    EXPECT_GE(c, 0) << name;
    return std::stod(rows[row][c]);
  }
};

Log read_log(const fs::path& path) { return {read_csv(path.string())}; }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / (std::to_string(getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

RunSummary run(const std::string& scene, const fs::path& dir,
               const std::vector<std::string>& overrides = {}) {
  return run_scenario(testing::load_scene(scene, overrides), {dir.string(), false, false, false});
}

TEST(Runner, BoxOnTableCarriesItsWeightAndDoesNotDrift) {
  const fs::path dir = fresh_dir("box");
  const RunSummary s = run("box_on_table.yaml", dir);
  ASSERT_EQ(s.status, RunStatus::kCompleted) << s.message;
  EXPECT_EQ(s.physics_steps, 1000);
  EXPECT_EQ(s.control_periods, 100);
  const Log log = read_log(dir / "log.csv");
  ASSERT_EQ(log.rows.size(), 100u);
  const double weight = 0.1 * 9.81;
  // After settling (0.2 s), every period: support force = weight to 1%, box still.
  const std::size_t settled = 20;
  for (std::size_t r = settled; r < log.rows.size(); ++r) {
    EXPECT_NEAR(log.at(r, "support_fz"), weight, 0.01 * weight) << r;
    for (const char* c : {"obj_x", "obj_y", "obj_z"})
      EXPECT_NEAR(log.at(r, c), log.at(settled, c), 1e-6) << c << " row " << r;  // m
  }
  EXPECT_TRUE(fs::exists(dir / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "scenario.yaml"));
  EXPECT_FALSE(fs::exists(dir / "log.csv.partial"));
}

TEST(Runner, FingerPressAppliesTheCommandedForceWithoutSlidingTheBox) {
  const fs::path dir = fresh_dir("press");
  ASSERT_EQ(run("finger_press.yaml", dir).status, RunStatus::kCompleted);
  const Log log = read_log(dir / "log.csv");
  // Steady state: from 0.5 s (press at 0.2 s, ramp 0.1 s).
  std::size_t first = 0;
  while (log.at(first, "t") < 0.5) ++first;
  const Eigen::Vector3d x0(log.at(first, "obj_x"), log.at(first, "obj_y"), log.at(first, "obj_z"));
  for (std::size_t r = first; r < log.rows.size(); ++r) {
    const Eigen::Vector3d des(log.at(r, "f1_des_x"), log.at(r, "f1_des_y"), log.at(r, "f1_des_z"));
    const Eigen::Vector3d meas(log.at(r, "f1_meas_x"), log.at(r, "f1_meas_y"),
                               log.at(r, "f1_meas_z"));
    EXPECT_LT((meas - des).norm(), 0.05 * des.norm()) << "t = " << log.at(r, "t");
    EXPECT_EQ(log.at(r, "f1_contact"), 1);
    const Eigen::Vector3d x(log.at(r, "obj_x"), log.at(r, "obj_y"), log.at(r, "obj_z"));
    EXPECT_LT((x - x0).norm(), 1e-6) << "the box slides at t = " << log.at(r, "t");  // m
  }
  // The push only loads the support's contact compliance: well under a millimetre.
  EXPECT_LT(std::hypot(log.at(log.rows.size() - 1, "obj_x"), log.at(log.rows.size() - 1, "obj_y")),
            5e-4);
}

TEST(Runner, TwoRunsGiveIdenticalLogs) {
  const fs::path a = fresh_dir("det_a"), b = fresh_dir("det_b");
  run("finger_press.yaml", a);
  run("finger_press.yaml", b);
  // solve_us is the only timing column; these controllers leave it 0.
  EXPECT_EQ(slurp(a / "log.csv"), slurp(b / "log.csv"));
}

// QuickStep draws random numbers: the same in every run, whatever ran before.
TEST(Runner, QuickStepRunsAreIdenticalToo) {
  const fs::path a = fresh_dir("qs_a"), b = fresh_dir("qs_b");
  run("finger_press.yaml", a, {"physics.stepper=quickstep"});
  run("finger_press.yaml", b, {"physics.stepper=quickstep"});
  EXPECT_EQ(slurp(a / "log.csv"), slurp(b / "log.csv"));
}

TEST(Runner, DivergenceStopsWithACompleteLogAndItsStatus) {
  const fs::path dir = fresh_dir("diverge");
  // An absurdly low speed limit: the first motion of the fingers counts as divergence.
  const RunSummary s = run("finger_press.yaml", dir, {"physics.max_speed=0.001"});
  EXPECT_EQ(s.status, RunStatus::kDiverged);
  EXPECT_NE(s.message.find("diverged at t ="), std::string::npos) << s.message;
  EXPECT_LT(s.physics_steps, 1500);
  const Log log = read_log(dir / "log.csv");
  for (const auto& row : log.rows) EXPECT_EQ(row.size(), log.columns.size());
  EXPECT_EQ(static_cast<long>(log.rows.size()), s.control_periods);
  EXPECT_NE(slurp(dir / "summary.json").find("\"status\": \"diverged\""), std::string::npos);
}

TEST(Runner, RefusesToMixTwoRunsWithoutForce) {
  const fs::path dir = fresh_dir("twice");
  run("box_on_table.yaml", dir);
  EXPECT_THROW(run("box_on_table.yaml", dir), std::runtime_error);
  EXPECT_EQ(
      run_scenario(testing::load_scene("box_on_table.yaml"), {dir.string(), true, false, false})
          .status,
      RunStatus::kCompleted);
}

TEST(Runner, LogHasTheDocumentedColumns) {
  const auto c = log_columns(4);
  for (const char* name :
       {"t", "phase", "obj_x", "obj_qz", "des_x", "des_qz", "iterations", "solve_us", "f1_contact",
        "f1_des_x", "f1_meas_z", "f1_sigma", "f4_sigma"})
    EXPECT_NE(std::find(c.begin(), c.end(), name), c.end()) << name;
}

}  // namespace
}  // namespace handsim::scenario
