// report.html: what the page of a run shows, that it needs nothing from a network, that
// the criteria are judged against their limits, and that it is written only into a run.
#include "handsim/scenario/report.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "handsim/scenario/run_dir.h"
#include "handsim/scenario/runner.h"
#include "scene_fixture.h"

namespace handsim::scenario {
namespace {
namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (auto i = s.find(what); i != std::string::npos; i = s.find(what, i + 1)) ++n;
  return n;
}

fs::path headless_run(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / (std::to_string(getpid()) + "_" + name);
  fs::remove_all(dir);
  RunOptions options{dir.string(), false, false, false};
  run_scenario(testing::load_scene("screwing.yaml"), options);
  return dir;
}

TEST(Report, EveryRunHasAPageThatNeedsNoNetwork) {
  const fs::path dir = headless_run("report_page");
  const std::string html = slurp(dir / "report.html");
  EXPECT_NE(html.find("<title>screwing: completed</title>"), std::string::npos);
  // A chart per finger, the evaluations, the position error and the yaw.
  EXPECT_EQ(count(html, "<svg "), 4 + 3);
  for (const char* f : {"log.csv", "summary.json", "scenario.yaml"})
    EXPECT_NE(html.find(std::string("<a href='") + f + "'>"), std::string::npos) << f;
  EXPECT_EQ(html.find("report.html'"), std::string::npos);  // not a link to itself
  // Everything inline: no script, style sheet or image from elsewhere. Two scripts, the
  // replay's data and the replay (three.js with its viewer), both in the page.
  for (const char* remote :
       {"src='http", "src=\"http", "href='http", "href=\"http", "<link", "import(", "url(http"})
    EXPECT_EQ(html.find(remote), std::string::npos) << remote;
  EXPECT_EQ(count(html, "<script"), 2);
  EXPECT_EQ(count(html, "<script>"), 1);
  EXPECT_EQ(count(html, "<script type='application/json' id='handsim-replay-data'>"), 1);
  EXPECT_NE(html.find("Three.js Authors"), std::string::npos);  // its licence travels with it
  // The run's own criteria, judged on the page.
  EXPECT_NE(html.find("every one met"), std::string::npos);
  EXPECT_NE(html.find("<td>max_residual_force_N</td>"), std::string::npos)
      << html.substr(html.find("<h2>Criteria"), 3000);
  // Written again from log.csv (handsim report), the page is the same.
  write_report(dir);
  EXPECT_EQ(slurp(dir / "report.html"), html);
}

TEST(Report, CriteriaAreJudgedAgainstTheirLimitsAndTextIsEscaped) {
  const fs::path dir = headless_run("report_criteria");
  std::ofstream(dir / "summary.json") << R"({"scenario": "screwing", "status": "grasp_lost",
    "message": "a < b & c", "finger_colors": {"f1": "'/><script>x</script>", "f2": "#123456"},
    "criteria": {"ok": false,
    "tracking": {"max_position_error_mm": 4.0, "hold_s": 0.7, "end_orientation_error_rad": 0.02,
                 "limits": {"max_position_error_mm": ["<", 3], "hold_s": [">=", 0.5],
                            "end_orientation_error_rad": ["<", 0.01]}, "ok": false},
    "force_tracking": {"f1": {"fraction": 0.05}, "f2": {"fraction": 0.2},
                       "limits": {"fraction": ["<", 0.1]}, "ok": false}}})";
  write_report(dir);
  const std::string html = slurp(dir / "report.html");
  EXPECT_NE(html.find("not all met"), std::string::npos);
  EXPECT_NE(html.find("<td>max_position_error_mm</td><td>4</td><td>&lt; 3</td><td "
                      "class='fail'>fail</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>hold_s</td><td>0.7</td><td>&gt;= 0.5</td><td class='pass'>pass</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>end_orientation_error_rad</td><td>0.02</td><td>&lt; 0.01</td><td "
                      "class='fail'>fail</td>"),
            std::string::npos);
  // A group's limits apply to its members' entries.
  EXPECT_NE(html.find("<td>f1.fraction</td><td>0.05</td><td>&lt; 0.1</td><td class='pass'>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>f2.fraction</td><td>0.2</td><td>&lt; 0.1</td><td class='fail'>"),
            std::string::npos);
  EXPECT_NE(html.find("grasp_lost: a &lt; b &amp; c"), std::string::npos);
  EXPECT_EQ(html.find("a < b"), std::string::npos);
  EXPECT_EQ(html.find("'/><script>x"), std::string::npos);  // a colour that is not one is left out
  EXPECT_NE(html.find("stroke='#123456'"), std::string::npos);
}

// Numbers a log may hold but no run gives: huge, flat at a huge value, infinite. The
// page is written, in bounded time, with no NaN in its coordinates.
TEST(Report, AnyLogGivesAPage) {
  const fs::path dir = headless_run("report_odd_log");
  // iterations: 16 apart at 1e17, where a tick step of 5 adds nothing.
  std::ofstream(dir / "log.csv") << "t,phase,iterations,f1_contact,f1_des_x\n"
                                    "0,grasp,1e17,1,1e308\n"
                                    "0.01,lift,1.0000000000000002e17,0,-inf\n"
                                    "0.02,lift,,1,\n";
  write_report(dir);
  const std::string html = slurp(dir / "report.html");
  EXPECT_NE(html.find("Sigma method: evaluations"), std::string::npos);
  EXPECT_EQ(html.find("f1: contact force"), std::string::npos);  // nothing finite to draw
  // No NaN in any chart (the replay's script further down has the word in its code).
  for (auto i = html.find("<svg "); i != std::string::npos; i = html.find("<svg ", i + 1))
    EXPECT_EQ(html.substr(i, html.find("</svg>", i) - i).find("nan"), std::string::npos);
}

TEST(Report, OnlyARunsDirectoryGetsOne) {
  const fs::path dir = fs::path(::testing::TempDir()) / (std::to_string(getpid()) + "_not_a_run");
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "summary.json") << "{}";
  std::ofstream(dir / "log.csv") << "t\n0\n";
  EXPECT_THROW(write_report(dir), OutputError);
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  // A run whose summary.json is not JSON: its name in the message, the page as it was.
  const fs::path run = headless_run("report_bad_summary");
  const std::string before = slurp(run / "report.html");
  std::ofstream(run / "summary.json") << "{ not json";
  try {
    write_report(run);
    FAIL() << "no OutputError";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(run / "report.html"), before);
}

// A page is written by one process at a time, and not while a run writes the directory:
// two writers would share report.html.tmp, and one could rename the other's half page.
TEST(Report, ItWaitsForNoOneAndWritesNothingWhileTheDirectoryIsLocked) {
  const fs::path run = headless_run("report_locked");
  const std::string before = slurp(run / "report.html");
  std::ofstream(run / "summary.json", std::ios::app) << " ";  // any change to write again
  {
    const RunLock held(resolve_run_path(run), run);
    try {
      write_report(run);
      FAIL() << "no OutputError";
    } catch (const OutputError& e) {
      EXPECT_NE(
          std::string(e.what()).find("(pid " + std::to_string(getpid()) + ") is writing here"),
          std::string::npos)
          << e.what();
      // handsim report has no --out to suggest.
      EXPECT_EQ(std::string(e.what()).find("--out"), std::string::npos) << e.what();
    }
    EXPECT_EQ(slurp(run / "report.html"), before);
    EXPECT_FALSE(fs::exists(run / "report.html.tmp"));
  }
  write_report(run);  // the lock let go: written, and its file gone
  const fs::path lock = run.parent_path() / ("." + run.filename().string() + ".handsim-lock");
  EXPECT_FALSE(fs::exists(lock));
}

}  // namespace
}  // namespace handsim::scenario
