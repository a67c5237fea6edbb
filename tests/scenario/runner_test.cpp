#include "handsim/scenario/runner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "handsim/gfo/sigma_solver.h"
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

// The screwing task, whose solver times every solve: two runs agree in every cell but
// solve_us, and solve_us is measured (not 0), so the comparison does leave a column out.
TEST(Runner, TwoRunsGiveIdenticalLogsApartFromTiming) {
  const fs::path a = fresh_dir("det_a"), b = fresh_dir("det_b");
  const RunOptions headless{"", false, false, false};
  RunOptions to_a = headless, to_b = headless;
  to_a.out_dir = a.string();
  to_b.out_dir = b.string();
  ASSERT_EQ(run_scenario(testing::load_scene("screwing.yaml"), to_a).status, RunStatus::kCompleted);
  ASSERT_EQ(run_scenario(testing::load_scene("screwing.yaml"), to_b).status, RunStatus::kCompleted);
  const Log la = read_log(a / "log.csv"), lb = read_log(b / "log.csv");
  ASSERT_EQ(la.columns, lb.columns);
  ASSERT_EQ(la.rows.size(), lb.rows.size());
  ASSERT_GT(la.rows.size(), 100u);
  const int timing = la.column("solve_us");
  ASSERT_GE(timing, 0);
  int timed = 0;
  for (std::size_t r = 0; r < la.rows.size(); ++r) {
    for (int c = 0; c < static_cast<int>(la.columns.size()); ++c)
      if (c != timing) ASSERT_EQ(la.rows[r][c], lb.rows[r][c]) << la.columns[c] << " row " << r;
    timed += !la.rows[r][timing].empty() && std::stod(la.rows[r][timing]) > 0;
  }
  EXPECT_GT(timed, 0) << "no solve was timed: the run did not exercise the timing column";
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

// The documented columns (docs/scenario-format.md), exactly: names, order and count, in
// log_columns() and in the header a run writes; the time column steps by the period.
TEST(Runner, LogHasTheDocumentedColumns) {
  std::vector<std::string> expected = {"t",
                                       "phase",
                                       "obj_x",
                                       "obj_y",
                                       "obj_z",
                                       "obj_qw",
                                       "obj_qx",
                                       "obj_qy",
                                       "obj_qz",
                                       "des_x",
                                       "des_y",
                                       "des_z",
                                       "des_qw",
                                       "des_qx",
                                       "des_qy",
                                       "des_qz",
                                       "iterations",
                                       "exact_iterations",
                                       "solver",
                                       "solve_us",
                                       "solve_status",
                                       "residual_force",
                                       "residual_moment",
                                       "cone_excess",
                                       "torque_limited",
                                       "support_fz",
                                       "link_contacts",
                                       "palm_on_object",
                                       "finger_support_contacts",
                                       "finger_finger_contacts"};
  for (const char* f : {"f1_", "f2_", "f3_", "f4_"})
    for (const char* c :
         {"contact", "des_x",   "des_y",      "des_z", "meas_x", "meas_y", "meas_z", "sigma",
          "n_x",     "n_y",     "n_z",        "p_x",   "p_y",    "p_z",    "slip",   "links",
          "touches", "on_palm", "on_support", "q1",    "q2",     "q3"})
      expected.push_back(std::string(f) + c);
  ASSERT_EQ(expected.size(), 30u + 4 * 22u);
  const std::vector<model::FingerModel> fingers =
      testing::load_scene("box_on_table.yaml").world.fingers;
  EXPECT_EQ(log_columns(fingers), expected);
  // A finger's joint angles: one column per joint.
  std::vector<model::FingerModel> two(fingers.begin(), fingers.begin() + 2);
  two[1].joints.resize(5);
  EXPECT_EQ(log_columns(two).size(), 30u + 22u + 24u);
  EXPECT_EQ(log_columns(two).back(), "f2_q5");

  const fs::path dir = fresh_dir("columns");
  ASSERT_EQ(run("box_on_table.yaml", dir).status, RunStatus::kCompleted);
  const Log log = read_log(dir / "log.csv");
  EXPECT_EQ(log.columns, expected);
  const double period = testing::load_scene("box_on_table.yaml").control.period;
  for (std::size_t r = 0; r < log.rows.size(); ++r)
    EXPECT_NEAR(log.at(r, "t"), (r + 1) * period, 1e-9) << "row " << r;
}

// Each contact point, logged in the object frame, lies on the box's surface (to the
// contact's penetration); the summary's contact travel is the largest distance from
// where each contact was made, as the log shows it.
TEST(Runner, ContactPointsLieOnTheObjectAndTheirTravelIsSummarised) {
  const fs::path dir = fresh_dir("contact_points");
  const Scenario sc = testing::load_scene("screwing.yaml");
  const RunSummary summary = run_scenario(sc, {dir.string(), false, false, false});
  ASSERT_EQ(summary.status, RunStatus::kCompleted);
  const Log log = read_log(dir / "log.csv");
  const Eigen::Vector3d half = 0.5 * sc.world.object.size;
  constexpr double kPenetration = 1e-3;  // m: far above the contacts' (~0.2 mm)
  ASSERT_EQ(summary.contact_travel_m.size(), 4u);
  for (int f = 1; f <= 4; ++f) {
    const std::string k = "f" + std::to_string(f) + "_";
    int touching = 0;
    double travel = 0, slip = 0, largest_slip = 0;
    bool was_touching = false;
    Eigen::Vector3d start = Eigen::Vector3d::Zero();
    for (std::size_t r = 0; r < log.rows.size(); ++r) {
      if (log.at(r, k + "contact") == 0) {
        was_touching = false;
        continue;
      }
      ++touching;
      const Eigen::Vector3d p(log.at(r, k + "p_x"), log.at(r, k + "p_y"), log.at(r, k + "p_z"));
      // Inside the box grown by the penetration, and on one of its faces.
      EXPECT_LE((p.cwiseAbs() - half).maxCoeff(), kPenetration) << k << " row " << r;
      EXPECT_GE((p.cwiseAbs() - half).maxCoeff(), -kPenetration) << k << " row " << r;
      if (!was_touching) start = p, slip = 0;
      was_touching = true;
      travel = std::max(travel, (p - start).norm());
      slip += log.at(r, k + "slip");
      largest_slip = std::max(largest_slip, slip);
    }
    EXPECT_GT(touching, 50) << k;
    // The log has 10 significant digits.
    EXPECT_NEAR(summary.contact_travel_m[f - 1], travel, 1e-8) << k;
    EXPECT_NEAR(summary.slip_m[f - 1], largest_slip, 1e-8) << k;
    // The fingertips roll millimetres along the faces as the box turns, but hardly slide.
    EXPECT_LT(summary.slip_m[f - 1], 0.5e-3) << k;
  }
  EXPECT_NE(slurp(dir / "summary.json").find("\"contact_travel_mm\": {"), std::string::npos);
  EXPECT_NE(slurp(dir / "summary.json").find("\"slip_mm\": {"), std::string::npos);
}

// With too little friction for the sigma method after the break (mu 0.45, the paper's
// solver alone), finger 3 slides over the box by millimetres before the box leaves the
// grasp (the run then ends as diverged: a finger swings free): the slip measure sees what
// the friction ratio does not.
TEST(Runner, SlipIsMeasuredWhereFrictionIsShort) {
  const fs::path dir = fresh_dir("slip");
  const RunSummary summary =
      run("screwing.yaml", dir, {"object.friction=0.45", "control.grasp.solver=sigma"});
  ASSERT_EQ(summary.slip_m.size(), 4u);
  EXPECT_GT(*std::max_element(summary.slip_m.begin(), summary.slip_m.end()), 1e-3);
}

// A force method of the caller's: the sigma method with its own warm start, recording
// what it was asked.
class RecordingMethod final : public control::ForceMethod {
 public:
  bool forces(const control::ForceQuery& q, std::span<Eigen::Vector3d> out) override {
    ++calls;
    const std::size_t m = q.problem.contacts.size();
    for (std::size_t i = 0; i < m; ++i) {
      const int f = q.fingers[i];
      // previous: this method's force for the finger in the period before, else NaN.
      const bool had = last_call[f] == calls - 1;
      if (had ? q.previous[i] != last[f] : !q.previous[i].array().isNaN().all())
        previous_wrong = true;
    }
    const auto& r = solver.solve(q.problem, {0.95, 0.7, 2000, 9.81});
    if (!r.converged()) return false;
    for (std::size_t i = 0; i < m; ++i) {
      out[i] = r.force(static_cast<int>(i));
      last[q.fingers[i]] = out[i];
      last_call[q.fingers[i]] = calls;
    }
    return true;
  }
  long calls = 0;
  bool previous_wrong = false;
  std::array<Eigen::Vector3d, 8> last{};
  std::array<long, 8> last_call{-5, -5, -5, -5, -5, -5, -5, -5};
  gfo::HandSigmaSolver solver;
};

TEST(Runner, InMemoryRunsWriteNothingAndKeepTheLogsCells) {
  const fs::path dir = fresh_dir("in_memory");
  const fs::path files = fresh_dir("in_memory_files");
  const Scenario sc = testing::load_scene("screwing.yaml");
  RunOptions options{dir.string(), false, false, false};
  options.write_files = false;
  LogTable table;
  options.table = &table;
  RecordingMethod method;
  options.force_method = &method;
  const RunSummary s = run_scenario(sc, options);
  ASSERT_EQ(s.status, RunStatus::kCompleted) << s.message;
  EXPECT_FALSE(fs::exists(dir));
  ASSERT_EQ(table.rows, s.control_periods);
  EXPECT_EQ(table.columns, log_columns(sc.world.fingers));
  ASSERT_EQ(table.cells.size(), table.columns.size() * static_cast<std::size_t>(table.rows));
  EXPECT_GT(method.calls, 200);
  EXPECT_FALSE(method.previous_wrong);
  EXPECT_EQ(s.forces_from[static_cast<int>(control::ForcesFrom::kUser)], method.calls);

  // The same run written to files: every numeric cell is the CSV's to its 10 digits, a
  // blank cell NaN, a text cell the CSV's word.
  RecordingMethod again;
  RunOptions to_files{files.string(), false, false, false};
  to_files.force_method = &again;
  run_scenario(sc, to_files);
  const Log log = read_log(files / "log.csv");
  ASSERT_EQ(log.rows.size(), static_cast<std::size_t>(table.rows));
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(table.columns.begin(), table.columns.end(), name) -
                                    table.columns.begin());
  };
  for (const std::string& name : {"phase", "solver", "solve_status"})
    EXPECT_TRUE(table.text[column(name)]);
  for (std::size_t r = 0; r < log.rows.size(); ++r)
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      if (table.columns[c] == "solve_us") continue;
      const std::string& cell = log.rows[r][c];
      const double v = table.at(static_cast<long>(r), c);
      if (table.text[c]) {
        EXPECT_EQ(table.words[static_cast<std::size_t>(v)], cell) << table.columns[c] << " " << r;
      } else if (cell.empty()) {
        EXPECT_TRUE(std::isnan(v)) << table.columns[c] << " " << r;
      } else {
        char printed[32];
        std::snprintf(printed, sizeof printed, "%.10g", v);
        EXPECT_EQ(cell, printed) << table.columns[c] << " " << r;
      }
    }
  EXPECT_EQ(log.rows[300 - 1][column("solver")], "user");
}

}  // namespace
// Sweep point 0040 (mu 0.7, 0.05 kg): with ODE's own friction finger 3 slides 3.5 mm
// after the break while no pair of bodies ever carries more than 0.91 of its cone. ODE's
// Dantzig solver bounds each friction row by the normal force as it stood when the row
// was reached, not as it ends; the cone's steps solved again with consistent bounds
// (World's friction_consistent()) hold it.
TEST(Runner, AFingertipInsideItsConeDoesNotSlideWithConsistentFrictionBounds) {
  const std::vector<std::string> point0040 = {"object.friction=0.7", "object.mass=0.05"};
  RunOptions in_memory;
  in_memory.write_files = false;
  auto with = [&](const char* friction) {
    std::vector<std::string> o = point0040;
    o.push_back(std::string("physics.friction=") + friction);
    return run_scenario(testing::load_scene("screwing.yaml", o), in_memory);
  };
  const RunSummary pyramid = with("pyramid"), cone = with("cone");
  ASSERT_EQ(pyramid.status, RunStatus::kCompleted);
  ASSERT_EQ(cone.status, RunStatus::kCompleted);
  EXPECT_GT(pyramid.slip_m[2], 2e-3);
  EXPECT_LT(pyramid.counters.max_friction_ratio, 0.95);  // inside the cone at every step
  EXPECT_EQ(pyramid.counters.resolved_steps, 0);
  EXPECT_LT(*std::max_element(cone.slip_m.begin(), cone.slip_m.end()), 1e-5);
  EXPECT_GT(cone.counters.resolved_steps, 0);
  EXPECT_EQ(cone.counters.unresolved_steps, 0);
  EXPECT_TRUE(cone.criteria_met) << cone.criteria_json;
  EXPECT_FALSE(pyramid.criteria_met);
}

// Contacts no controller plans are named by where they are: a fingertip sunk inside its
// last link's capsule (5 mm against the link's 6 mm, at the capsule's end) touches the
// box with that link, link 3 of each finger, never with the tip; the log, the summary and
// the criteria say so. Finger 1 breaks at 1.5 s, so it touches for fewer periods. (Placed
// automatically, such a grasp is refused: the contacts are the default ones chosen by
// hand.)
TEST(Runner, AContactNoControllerPlansIsNamedByFingerAndLink) {
  const fs::path dir = fresh_dir("unplanned");
  const RunSummary s =
      run("screwing.yaml", dir,
          {"hand.finger.tip.radius=0.005", "hand.finger.tip.position=[0.092, 0, 0]",
           "control.grasp.contacts=[{finger: 1, point: [0.015, 0, 0]}, {finger: 2, point: [0, "
           "0.015, 0]}, {finger: 3, point: [-0.015, 0, 0]}, {finger: 4, point: [0, -0.015, 0]}]"});
  const auto places = s.unplanned_places.named();
  ASSERT_EQ(places.size(), 4u);
  for (int f = 0; f < 4; ++f) {
    EXPECT_EQ(places[f].first, "f" + std::to_string(f + 1) + ".link3");
    EXPECT_GT(places[f].second, 0);
    EXPECT_LE(places[f].second, s.link_on_object_periods);
  }
  EXPECT_LT(places[0].second, places[1].second) << "finger 1 lets go";
  const auto j = nlohmann::json::parse(slurp(dir / "summary.json"));
  EXPECT_EQ(j["unplanned_contact_periods"]["by_place"]["f2.link3"], places[1].second);
  // No fingertip ever grasps: the criteria say what touched instead.
  const auto c = nlohmann::json::parse(s.criteria_json);
  EXPECT_EQ(c["no_slip"]["ok"], false);
  EXPECT_EQ(c["no_slip"]["why"],
            "the solver never ran (no grasp); contacts no controller plans: f1.link3 in " +
                std::to_string(places[0].second) +
                " periods, f2.link3 in 241 periods, f3.link3 in "
                "241 periods, f4.link3 in 241 periods");
  // The log: finger 2's links column reads 3 where it touches with link 3.
  const Log log = read_log(dir / "log.csv");
  const int links = log.column("f2_links");
  long periods = 0;
  for (const auto& row : log.rows) periods += row[links] == "3";
  EXPECT_EQ(periods, places[1].second);
}

// A grasp run judges itself: its summary holds the criteria, every group met on the
// shipped task; the commanded forces balance the planned wrench to rounding.
TEST(Runner, AGraspRunWritesItsCriteriaIntoItsSummary) {
  const fs::path dir = fresh_dir("criteria");
  const RunSummary s = run("screwing.yaml", dir);
  ASSERT_EQ(s.status, RunStatus::kCompleted) << s.message;
  EXPECT_TRUE(s.criteria_met) << s.criteria_json;
  const auto j = nlohmann::json::parse(slurp(dir / "summary.json"));
  ASSERT_TRUE(j.contains("criteria"));
  const auto& c = j["criteria"];
  for (const char* g : {"run", "tracking", "no_slip", "force_tracking", "solver", "forces"})
    EXPECT_EQ(c[g]["ok"], true) << g;
  EXPECT_EQ(c["ok"], true);
  EXPECT_LT(c["forces"]["max_residual_force_N"].get<double>(), 1e-12);
  EXPECT_EQ(c["forces"]["max_cone_excess_N"].get<double>(), 0);
  EXPECT_GT(c["forces"]["periods_checked"].get<long>(), 200);
  // The limits are the scenario's: a tighter one fails, and says so.
  const fs::path tight = fresh_dir("criteria_tight");
  const RunSummary t = run("screwing.yaml", tight, {"criteria.max_position_error_mm=0.1"});
  EXPECT_FALSE(t.criteria_met);
  const auto jt = nlohmann::json::parse(t.criteria_json);
  EXPECT_EQ(jt["tracking"]["ok"], false);
  EXPECT_EQ(jt["tracking"]["limits"]["max_position_error_mm"][1], 0.1);
  EXPECT_EQ(jt["no_slip"]["ok"], true);
  // A run of another controller has none.
  const fs::path box = fresh_dir("criteria_box");
  EXPECT_TRUE(run("box_on_table.yaml", box).criteria_json.empty());
  EXPECT_FALSE(nlohmann::json::parse(slurp(box / "summary.json")).contains("criteria"));
}

// A run that ends before the grasp is established, or before the solver ever ran, has
// criteria all the same: the groups it did not reach say so, and fail.
TEST(Runner, CriteriaOfARunThatEndsEarlySayNotReached) {
  for (const auto& [duration, why] :
       {std::pair{"0.6", "the solver never ran"}, std::pair{"0.66", "ended before the grasp"}}) {
    SCOPED_TRACE(duration);
    const RunSummary s =
        run_scenario(testing::load_scene("screwing.yaml", {std::string("duration=") + duration,
                                                           "timeline=[{time: 0.5, event: grasp}]",
                                                           "render.snapshots=[0.1]"}),
                     [] {
                       RunOptions o;
                       o.write_files = false;
                       return o;
                     }());
    ASSERT_EQ(s.status, RunStatus::kCompleted);
    EXPECT_FALSE(s.criteria_met);
    const auto c = nlohmann::json::parse(s.criteria_json);
    EXPECT_EQ(c["run"]["ok"], true);
    EXPECT_EQ(c["tracking"]["reached"], false);
    EXPECT_NE(c["tracking"]["why"].get<std::string>().find(why), std::string::npos)
        << c["tracking"]["why"];
    EXPECT_EQ(c["ok"], false);
  }
}

TEST(Runner, ARunOverItsTimeLimitStopsAndLeavesNothing) {
  const fs::path parent = fresh_dir("time_limit");
  fs::create_directories(parent);
  RunOptions options{(parent / "run").string(), false, false, false};
  options.wall_limit_s = 1e-9;  // over before the second period
  try {
    run_scenario(testing::load_scene("screwing.yaml"), options);
    FAIL() << "no TimeLimitExceeded";
  } catch (const TimeLimitExceeded& e) {
    EXPECT_NE(std::string(e.what()).find("over the time limit of 1e-09 s"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::is_empty(parent));  // neither the run nor its staging directory

  // A limit the run stays under changes nothing.
  options.wall_limit_s = 600;
  options.out_dir = (parent / "unlimited").string();
  EXPECT_EQ(run_scenario(testing::load_scene("box_on_table.yaml"), options).status,
            RunStatus::kCompleted);
  EXPECT_TRUE(fs::exists(parent / "unlimited" / "log.csv"));
}

}  // namespace handsim::scenario
