// End-to-end: handsim run and handsim compare through the executable.
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include "cli_runner.h"

namespace {
namespace fs = std::filesystem;

using handsim::testing::CliRun;
using handsim::testing::fresh_path;
using handsim::testing::handsim;
using handsim::testing::slurp;

TEST(RunCli, RunWritesItsOutputsAndRefusesToOverwrite) {
  const fs::path dir = fresh_path("cli_run");
  CliRun r = handsim("run scenes/box_on_table.yaml --quiet --out '" + dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"log.csv", "summary.json", "scenario.yaml"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  // 1 s at 30 frames per simulated second.
  int frames = 0;
  for (const auto& e : fs::directory_iterator(dir / "frames" / "main"))
    frames += e.path().extension() == ".png";
  EXPECT_GE(frames, 29);
  EXPECT_LE(frames, 31);
  EXPECT_NE(slurp(dir / "summary.json").find("\"status\": \"completed\""), std::string::npos);
  r = handsim("run scenes/box_on_table.yaml --quiet --out '" + dir.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("holds a previous run (use --force"), std::string::npos) << r.err;
  r = handsim(
      "run scenes/box_on_table.yaml --quiet --force --no-render --set object.mass=0.2 --out '" +
      dir.string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "frames"));  // the previous run's frames are gone too
  EXPECT_NE(slurp(dir / "scenario.yaml").find("mass: 0.2"), std::string::npos);
  // Replaying the resolved scenario reproduces the log.
  const fs::path again = fresh_path("cli_replay");
  r = handsim("run '" + (dir / "scenario.yaml").string() + "' --quiet --out '" + again.string() +
              "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = handsim("compare '" + (again / "log.csv").string() + "' '" + (dir / "log.csv").string() +
              "' --atol 1e-12 --rtol 1e-9");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  // Logs that agree in every value: the count, and no empty table of worst values.
  r = handsim("compare '" + (dir / "log.csv").string() + "' '" + (dir / "log.csv").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find(": 0 outside tolerance\n"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("worst per column"), std::string::npos) << r.out;
}

// --check: exit 0 when every criterion holds, 7 when one fails (the failed values on
// stderr), the status's own code for a lost grasp, and a usage error for a scenario whose
// controller has no criteria.
TEST(RunCli, CheckExitsOnTheCriteria) {
  const std::string out = " --quiet --no-render --no-replay --out '";
  CliRun r =
      handsim("run scenes/screwing.yaml --check" + out + fresh_path("check_ok").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = handsim("run scenes/screwing.yaml --check --set criteria.max_slip_mm=1e-6" + out +
              fresh_path("check_slip").string() + "'");
  EXPECT_EQ(r.exit_code, 7) << r.err;
  EXPECT_NE(r.err.find("criteria not met:\n  no_slip.max_slip_mm = "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(limit < 1e-06)"), std::string::npos) << r.err;
  // Without --check, the same run exits as before: it completed.
  r = handsim("run scenes/screwing.yaml --set criteria.max_slip_mm=1e-6" + out +
              fresh_path("nocheck_slip").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // Two fingers broken: the two left cannot hold the box.
  r = handsim(
      "run scenes/screwing.yaml --check --set 'timeline=[{time: 0.5, event: grasp}, "
      "{time: 0.8, event: lift}, {time: 1.5, event: break, finger: 1}, "
      "{time: 1.8, event: break, finger: 3}]'" +
      out + fresh_path("check_lost").string() + "'");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  const fs::path box = fresh_path("check_box");
  r = handsim("run scenes/box_on_table.yaml --check" + out + box.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("a run of the hold controller has no task criteria"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(box));
}

// The run's line: the real-time factor to three significant digits (a factor of 1.43 is
// not "1x").
TEST(RunCli, TheRunsLineGivesTheRealTimeFactorToThreeDigits) {
  const fs::path dir = fresh_path("cli_rtf");
  const CliRun r = handsim("run scenes/box_on_table.yaml --no-render --out '" + dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::size_t open = r.out.find(" wall ("), x = r.out.find("x real time)");
  ASSERT_NE(open, std::string::npos) << r.out;
  ASSERT_NE(x, std::string::npos) << r.out;
  const std::string factor = r.out.substr(open + 7, x - open - 7);
  std::size_t digits = 0;
  for (char c : factor) digits += std::isdigit(static_cast<unsigned char>(c)) != 0;
  EXPECT_TRUE(digits >= 3 && (factor.find('.') != std::string::npos || factor.size() >= 3) &&
              factor.find('e') == std::string::npos)
      << factor;
}

// The number of frames in a video, by ffprobe.
int video_frames(const fs::path& video) {
  const CliRun r = handsim::testing::run_command(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames "
      "-of csv=p=0 '" +
      video.string() + "'");
  return r.exit_code == 0 ? std::stoi(r.out) : -1;
}

TEST(RunCli, ReportWritesThePageOfARunAndRefusesAnythingElse) {
  const fs::path dir = fresh_path("cli_report");
  ASSERT_EQ(handsim("run scenes/box_on_table.yaml --quiet --no-render --out '" + dir.string() + "'")
                .exit_code,
            0);
  fs::remove(dir / "report.html");
  CliRun r = handsim("report '" + dir.string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(slurp(dir / "report.html").find("<title>box_on_table: completed</title>"),
            std::string::npos);
  const fs::path other = fresh_path("cli_report_other");
  fs::create_directories(other);
  r = handsim("report '" + other.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a handsim run"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(other));
  EXPECT_EQ(handsim("report").exit_code, 2);
}

// A run's summary.json or replay.json edited by hand: a wrong type, nesting, or a size
// beyond its bound is exit 2 naming the file and the key, or a page without the replay
// that says why; never an internal error.
TEST(RunCli, ReportOfAnEditedRunSaysWhatIsWrong) {
  const fs::path dir = fresh_path("cli_report_edited");
  ASSERT_EQ(handsim("run scenes/box_on_table.yaml --quiet --no-render --out '" + dir.string() + "'")
                .exit_code,
            0);
  const std::string summary = slurp(dir / "summary.json");
  const auto with_summary = [&](const std::string& text) {
    std::ofstream(dir / "summary.json", std::ios::binary) << text;
    return handsim("report '" + dir.string() + "'");
  };
  const std::string file = (dir / "summary.json").string();
  struct Case {
    std::string text, message;
  };
  std::string deep = std::string(2000, '[') + std::string(2000, ']');
  const std::vector<Case> cases = {
      {"{\"scenario\": 5}", file + ": key 'scenario': expected a string, got number"},
      {"{\"criteria\": [1]}", file + ": key 'criteria': expected an object, got array"},
      {"{\"a\": " + deep + "}", file + ": nested 2000 deep; a run's summary is at most 16"},
      {"[1, 2]", file + ": expected a JSON object"},
      {"{\"message\": \"" + std::string(2u << 20, 'x') + "\"}",
       file + ": 2097167 bytes; at most 1048576 are read"},
  };
  for (const Case& c : cases) {
    const CliRun r = with_summary(c.text);
    EXPECT_EQ(r.exit_code, 2) << c.message << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
  }
  // Criteria of unexpected types inside: shown as they are, never met.
  CliRun shown = with_summary(
      "{\"criteria\": {\"ok\": \"yes\", \"tracking\": {\"ok\": 1, \"limits\": [2], "
      "\"max_pos_error_m\": {\"a\": [1]}}}}");
  EXPECT_EQ(shown.exit_code, 0) << shown.err;
  const std::string page = slurp(dir / "report.html");
  EXPECT_NE(page.find("Criteria: <span class='fail'>not all met</span>"), std::string::npos);
  std::ofstream(dir / "summary.json", std::ios::binary) << summary;
  // A replay.json past its bound: the page, without the replay, says so.
  {
    std::ofstream replay(dir / "replay.json", std::ios::binary);
    replay << "[" << std::string(65u << 20, ' ') << "]";
  }
  const CliRun r = handsim("report '" + dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(slurp(dir / "report.html").find("bytes; at most 67108864 are read: no replay."),
            std::string::npos);
  EXPECT_LT(fs::file_size(dir / "report.html"), 1u << 20);
}

// --no-replay: no replay.json, and a page whose replay section says why it has none, as
// handsim report's page of that run does too.
TEST(RunCli, NoReplayLeavesTheReplayOutAndSaysSo) {
  const fs::path with = fresh_path("cli_with_replay"), without = fresh_path("cli_no_replay");
  ASSERT_EQ(
      handsim("run scenes/box_on_table.yaml --quiet --no-render --out '" + with.string() + "'")
          .exit_code,
      0);
  CliRun r = handsim("run scenes/box_on_table.yaml --quiet --no-render --no-replay --out '" +
                     without.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(with / "replay.json"));
  EXPECT_FALSE(fs::exists(without / "replay.json"));
  const std::string note = "Not recorded for this run";
  EXPECT_EQ(slurp(with / "report.html").find(note), std::string::npos);
  for (int pass = 0; pass < 2; ++pass) {  // as the run wrote it, then by handsim report
    const std::string page = slurp(without / "report.html");
    EXPECT_NE(page.find(note), std::string::npos) << pass;
    EXPECT_EQ(page.find("id='replay'"), std::string::npos) << pass;
    EXPECT_LT(page.size(), fs::file_size(with / "report.html")) << pass;
    fs::remove(without / "report.html");
    r = handsim("report '" + without.string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  // The log does not depend on the replay.
  r = handsim("compare '" + (with / "log.csv").string() + "' '" + (without / "log.csv").string() +
              "' --atol 0 --rtol 0");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
}

// The video is encoded while the run goes, one frame per frame time, with or without the
// frames kept as PNG; --frames takes none or png, and not with --no-render.
TEST(RunCli, FramesNoneKeepsTheVideoAndTheSnapshotsOnly) {
  const fs::path png = fresh_path("frames_png"), none = fresh_path("frames_none");
  CliRun r = handsim("run scenes/box_on_table.yaml --quiet --out '" + png.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = handsim("run scenes/box_on_table.yaml --quiet --frames none --out '" + none.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(png / "frames" / "main" / "frame_00000.png"));
  EXPECT_FALSE(fs::exists(none / "frames"));
  EXPECT_TRUE(fs::exists(none / "snapshots.png"));
  const std::string summary = slurp(none / "summary.json");
  EXPECT_NE(summary.find("\"video\": \"written\""), std::string::npos) << summary;
  const auto at = summary.find("\"frames\": ");
  ASSERT_NE(at, std::string::npos);
  const int frames = std::stoi(summary.substr(at + 10));
  EXPECT_GE(frames, 29);
  if (handsim::testing::run_command("command -v ffprobe").exit_code == 0) {
    EXPECT_EQ(video_frames(none / "run.mp4"), frames);
    EXPECT_EQ(video_frames(png / "run.mp4"), frames);
  }
  r = handsim("run scenes/box_on_table.yaml --quiet --frames jpeg --out '" +
              fresh_path("frames_bad").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--frames: expected none or png, got 'jpeg'"), std::string::npos) << r.err;
  r = handsim("run scenes/box_on_table.yaml --quiet --frames none --no-render --out '" +
              fresh_path("frames_bad").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("exclude each other"), std::string::npos) << r.err;
}

// A run whose contacts left the spring model says so on stderr and in summary.json.
TEST(RunCli, CappedContactsAreAWarning) {
  const fs::path dir = fresh_path("cli_capped");
  CliRun r = handsim(
      "run scenes/box_on_table.yaml --quiet --no-render --set object.mass=2 "
      "--set physics.max_correcting_velocity=0.1 --out '" +
      dir.string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("correcting-velocity cap cut a contact's spring force"), std::string::npos)
      << r.err;
  EXPECT_EQ(slurp(dir / "summary.json").find("\"capped_contacts\": 0,"), std::string::npos);
  r = handsim(
      "run scenes/box_on_table.yaml --quiet --no-render --force --set object.mass=2 --out '" +
      dir.string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(slurp(dir / "summary.json").find("\"capped_contacts\": 0,"), std::string::npos);
}

TEST(CompareCli, WithinAndOutsideToleranceAndBadInput) {
  const fs::path a = fresh_path("cmp_a"), b = fresh_path("cmp_b");
  ASSERT_EQ(handsim("run scenes/finger_press.yaml --quiet --no-render --out '" + a.string() + "'")
                .exit_code,
            0);
  ASSERT_EQ(
      handsim("run scenes/finger_press.yaml --quiet --no-render --set object.mass=0.12 --out '" +
              b.string() + "'")
          .exit_code,
      0);
  const std::string la = (a / "log.csv").string(), lb = (b / "log.csv").string();
  CliRun r = handsim("compare '" + la + "' '" + la + "'");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("0 outside tolerance"), std::string::npos) << r.out;
  // A heavier box weighs more on the support: outside, and named.
  r = handsim("compare '" + lb + "' '" + la + "' --columns 'support_fz' --atol 1e-3");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("support_fz"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("OUTSIDE"), std::string::npos) << r.out;
  // The same columns within a loose enough tolerance.
  r = handsim("compare '" + lb + "' '" + la + "' --columns 'support_fz' --atol 0.5");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  // Bad input: a missing column, another time base.
  const fs::path cut = fresh_path("cmp_cut.csv");
  {
    std::ifstream in(la);
    std::ofstream out(cut);
    std::string line;
    for (int i = 0; i < 50 && std::getline(in, line); ++i) out << line << "\n";
  }
  r = handsim("compare '" + cut.string() + "' '" + la + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("different time bases"), std::string::npos) << r.err;
  r = handsim("compare '" + la + "' '" + la + "' --columns 'nothing_like_this'");
  EXPECT_EQ(r.exit_code, 2);
  r = handsim("compare '" + la + "' /nonexistent.csv");
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
