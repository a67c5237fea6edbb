// What a run may write, replace and delete, end to end through the executable: a run is
// staged beside its directory and moved into place when it ends, never deletes a file it
// did not write, holds a lock while it writes, and reaches no shell. Also `compare` on
// logs that must not pass (NaN), and the commands' limits and last-resort errors.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace {
namespace fs = std::filesystem;

using handsim::testing::CliRun;
using handsim::testing::fresh_path;
using handsim::testing::handsim;
using handsim::testing::shell_quoted;
using handsim::testing::slurp;

const char* kQuickRun = "run scenes/box_on_table.yaml --quiet --no-render";

fs::path staging_of(const fs::path& dir) {
  return dir.parent_path() / ("." + dir.filename().string() + ".handsim-staging");
}

nlohmann::json summary_of(const fs::path& dir) {
  return nlohmann::json::parse(slurp((dir / "summary.json").string()));
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// Quotes, spaces, $( ), backquotes and '%' in the output directory: the video is still
// made, and nothing the path says is run.
TEST(SafeOutputs, PathsWithShellCharactersReachNoShell) {
  const fs::path base = fresh_path("shell");
  const fs::path canary = base / "PWNED";
  const fs::path dir =
      base / ("bob's run $(touch " + canary.string() + ") `touch " + canary.string() + "` 100%d");
  const CliRun r = handsim("run scenes/box_on_table.yaml --quiet --set render.fps=10 --out " +
                           shell_quoted(dir.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(canary));
  EXPECT_TRUE(fs::exists(dir / "run.mp4")) << r.err;
  EXPECT_EQ(summary_of(dir)["video"], "written");
  EXPECT_GT(fs::file_size(dir / "run.mp4"), 1000u);
}

// A failing or missing ffmpeg is said on stderr and in summary.json; the run completes.
TEST(SafeOutputs, AFailedVideoIsReported) {
  const fs::path bin = fresh_path("fake_ffmpeg_bin");
  write(bin / "ffmpeg", "#!/bin/sh\necho 'encoder exploded' >&2\nexit 3\n");
  fs::permissions(bin / "ffmpeg", fs::perms::owner_all);
  const fs::path dir = fresh_path("video_failed");
  CliRun r = handsim(
      "run scenes/box_on_table.yaml --quiet --set render.fps=5 --out " + shell_quoted(dir.string()),
      "PATH=" + shell_quoted(bin.string() + ":/usr/bin:/bin"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("no run.mp4: ffmpeg exited with status 3: encoder exploded"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(summary_of(dir)["video"], "failed");
  EXPECT_NE(summary_of(dir)["video_message"].get<std::string>().find("encoder exploded"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "run.mp4"));
  EXPECT_FALSE(fs::exists(dir / "run.tmp.mp4"));

  const fs::path none = fresh_path("video_none");
  r = handsim("run scenes/box_on_table.yaml --quiet --set render.fps=5 --out " +
                  shell_quoted(none.string()),
              "PATH=" + shell_quoted(fresh_path("empty_bin").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("ffmpeg is not on PATH"), std::string::npos) << r.err;
  EXPECT_EQ(summary_of(none)["video"], "ffmpeg not installed");
}

// Names that would escape their directory, or carry a shell's quote, do not load.
TEST(SafeOutputs, ScenarioAndCameraNamesAreSafe) {
  for (const char* set :
       {"name=..", "name=.", "name=a/b", "name=\"bob's\"", "name=-rf", "name=\"a b\"",
        "render.cameras=[{name: \"x'y\"}]", "render.cameras=[{name: ..}]"}) {
    SCOPED_TRACE(set);
    const fs::path dir = fresh_path("bad_name");
    const CliRun r = handsim(std::string(kQuickRun) + " --set " + shell_quoted(set) + " --out " +
                             shell_quoted(dir.string()));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("must be a plain name"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir));
  }
  // A 3,000-character name is refused in a short message (summary.json never sees it).
  const CliRun r = handsim(std::string(kQuickRun) + " --set name=" + std::string(3000, 'n'));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("must be a plain name of 1 to 64"), std::string::npos) << r.err;
  EXPECT_LT(r.err.size(), 400u);
}

// Files that handsim did not write are never deleted or overwritten, with or without
// --force: a directory that holds any is refused.
TEST(SafeOutputs, FilesHandsimDidNotWriteAreNeverTouched) {
  struct Case {
    const char* name;
    const char* file;
  };
  for (const Case& c :
       {Case{"notes", "notes.txt"}, Case{"own_log", "log.csv"},
        Case{"own_frames", "frames/main/x.png"}, Case{"own_scenario", "scenario.yaml"}}) {
    for (const char* force : {"", " --force"}) {
      SCOPED_TRACE(std::string(c.name) + force);
      const fs::path dir = fresh_path(std::string("foreign_") + c.name);
      write(dir / c.file, "mine\n");
      const CliRun r =
          handsim(std::string(kQuickRun) + force + " --out " + shell_quoted(dir.string()));
      EXPECT_EQ(r.exit_code, 2) << r.err;
      const std::string top = fs::path(c.file).begin()->string();  // the directory has no marker
      EXPECT_NE(r.err.find("holds files that handsim did not write (" + top + ")"),
                std::string::npos)
          << r.err;
      EXPECT_EQ(slurp((dir / c.file).string()), "mine\n");
      EXPECT_FALSE(fs::exists(staging_of(dir)));
    }
  }
  // The plots of tools/plot_run.py are the run's: --force replaces them with it.
  const fs::path plotted = fresh_path("plotted");
  ASSERT_EQ(handsim(std::string(kQuickRun) + " --out " + shell_quoted(plotted.string())).exit_code,
            0);
  write(plotted / "plots" / "pose.png", "png\n");
  write(plotted / "plots" / "forces_finger3.png", "png\n");
  EXPECT_EQ(handsim(std::string(kQuickRun) + " --force --out " + shell_quoted(plotted.string()))
                .exit_code,
            0);
  EXPECT_FALSE(fs::exists(plotted / "plots"));
  write(plotted / "plots" / "my_plot.png", "mine\n");
  EXPECT_EQ(handsim(std::string(kQuickRun) + " --force --out " + shell_quoted(plotted.string()))
                .exit_code,
            2);
  EXPECT_EQ(slurp((plotted / "plots" / "my_plot.png").string()), "mine\n");

  // A file added to a run's directory makes it someone's: --force no longer replaces it.
  const fs::path dir = fresh_path("run_plus_notes");
  ASSERT_EQ(handsim(std::string(kQuickRun) + " --out " + shell_quoted(dir.string())).exit_code, 0);
  write(dir / "frames" / "notes.txt", "mine\n");
  const CliRun r = handsim(std::string(kQuickRun) + " --force --out " + shell_quoted(dir.string()));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(slurp((dir / "frames" / "notes.txt").string()), "mine\n");
  EXPECT_TRUE(fs::exists(dir / "log.csv"));
}

// --force replaces the previous run only when the new one has ended: a rerun that fails
// midway leaves the previous run as it was, and one that ends replaces all of it.
TEST(SafeOutputs, ForceReplacesThePreviousRunOnlyWhenTheNewOneEnds) {
  const fs::path dir = fresh_path("forced");
  ASSERT_EQ(handsim("run scenes/box_on_table.yaml --quiet --set render.fps=5 --out " +
                    shell_quoted(dir.string()))
                .exit_code,
            0);
  const std::string log = slurp((dir / "log.csv").string());
  ASSERT_TRUE(fs::exists(dir / "frames" / "main" / "frame_00000.png"));
  // No finger reaches a pre-grasp point 0.5 m off the box: the controller stops the run at
  // the grasp, 0.5 s in.
  CliRun r = handsim(
      "run scenes/screwing.yaml --quiet --no-render --force --set control.grasp.clearance=0.5 "
      "--out " +
      shell_quoted(dir.string()));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("cannot reach its pre-grasp point"), std::string::npos) << r.err;
  EXPECT_EQ(slurp((dir / "log.csv").string()), log);
  EXPECT_EQ(summary_of(dir)["scenario"], "box_on_table");
  EXPECT_TRUE(fs::exists(dir / "frames" / "main" / "frame_00000.png"));
  EXPECT_FALSE(fs::exists(staging_of(dir)));

  r = handsim("run scenes/finger_press.yaml --quiet --no-render --force --out " +
              shell_quoted(dir.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(summary_of(dir)["scenario"], "finger_press");
  EXPECT_FALSE(fs::exists(dir / "frames")) << "the previous run's frames are gone with it";
  EXPECT_FALSE(fs::exists(dir / "snapshots.png"));
  EXPECT_FALSE(fs::exists(staging_of(dir)));
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".forced.handsim"), std::string::npos) << e.path();
}

// A directory to put first on PATH, holding an `ffmpeg` that waits while `gate` exists
// and then runs `then` (a shell command line, "$@" the video's arguments). A rendered run
// cannot finish while its ffmpeg does not read: the test decides when it may, whatever
// the machine's speed.
fs::path gated_ffmpeg(const std::string& name, const fs::path& gate, const std::string& then) {
  const fs::path bin = fresh_path(name);
  write(gate, "");
  write(bin / "ffmpeg", "#!/bin/sh\ni=0\nwhile [ -e " + shell_quoted(gate.string()) +
                            " ] && [ \"$i\" -lt 6000 ]; do sleep 0.05; i=$((i + 1)); done\n" +
                            then + "\n");
  fs::permissions(bin / "ffmpeg", fs::perms::owner_all);
  return bin;
}

// A run killed midway leaves its directory as it was (here: a previous run) and no file
// that looks complete; the next run clears what it left.
TEST(SafeOutputs, AKilledRunLeavesTheDirectoryAsItWas) {
  const fs::path dir = fresh_path("killed");
  ASSERT_EQ(handsim(std::string(kQuickRun) + " --out " + shell_quoted(dir.string())).exit_code, 0);
  const std::string log = slurp((dir / "log.csv").string());
  // The rendered run's ffmpeg waits at the gate, and exits without writing once it opens:
  // the run cannot end, so its staging directory stays, and it is killed once that holds
  // its scenario.yaml. Its log may be growing or done by then (the simulation does not
  // wait for the frames); its summary.json, written last, cannot exist.
  const fs::path gate = fresh_path("killed_gate");
  const fs::path bin = gated_ffmpeg("killed_bin", gate, "exit 1");
  const std::string started = (staging_of(dir) / "scenario.yaml").string();
  const std::string cmd =
      std::string("cd '") + HANDSIM_SOURCE_DIR +
      "' && ( PATH=" + shell_quoted(bin.string() + ":/usr/bin:/bin") + " '" + HANDSIM_EXE +
      "' run scenes/screwing.yaml --quiet --force --out " + shell_quoted(dir.string()) +
      " >/dev/null 2>&1 & pid=$!; for i in $(seq 6000); do [ -e " + shell_quoted(started) +
      " ] && break; sleep 0.05; done; kill -9 $pid; wait $pid ) 2>/dev/null";
  std::system(cmd.c_str());
  fs::remove(gate);
  ASSERT_TRUE(fs::exists(started)) << "the run never started?";
  EXPECT_EQ(slurp((dir / "log.csv").string()), log);
  EXPECT_EQ(summary_of(dir)["scenario"], "box_on_table");
  // No half file under a whole file's name: a log that is not done is log.csv.partial.
  if (fs::exists(staging_of(dir) / "log.csv")) {
    const std::string staged = slurp((staging_of(dir) / "log.csv").string());
    EXPECT_EQ(std::count(staged.begin(), staged.end(), '\n'), 301) << "not the whole log";
  }
  EXPECT_FALSE(fs::exists(staging_of(dir) / "summary.json"));
  // The next run holds the lock, so the staging directory is a dead run's: it goes.
  const CliRun r = handsim("run scenes/finger_press.yaml --quiet --no-render --force --out " +
                           shell_quoted(dir.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(staging_of(dir)));
  EXPECT_EQ(summary_of(dir)["scenario"], "finger_press");
}

// A second run into a directory that a live run writes fails at once, and the first
// run's outputs are its own.
TEST(SafeOutputs, ASecondRunIntoALiveRunsDirectoryFailsAtOnce) {
  const fs::path dir = fresh_path("locked");
  const fs::path done = fresh_path("locked_done");
  // The first run cannot end before the gate opens, after the second run has tried.
  const fs::path gate = fresh_path("locked_gate");
  const fs::path bin = gated_ffmpeg("locked_bin", gate, "exec /usr/bin/ffmpeg \"$@\"");
  const fs::path started = staging_of(dir) / "scenario.yaml";
  const std::string first = std::string("cd '") + HANDSIM_SOURCE_DIR +
                            "' && ( PATH=" + shell_quoted(bin.string() + ":/usr/bin:/bin") + " '" +
                            HANDSIM_EXE + "' run scenes/screwing.yaml --quiet --out " +
                            shell_quoted(dir.string()) + " >/dev/null 2>&1; touch " +
                            shell_quoted(done.string()) + " ) &";
  std::system(first.c_str());
  for (int i = 0; i < 6000 && !fs::exists(started); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(started));
  const CliRun r = handsim(std::string(kQuickRun) + " --force --out " + shell_quoted(dir.string()));
  fs::remove(gate);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("another handsim process (pid "), std::string::npos) << r.err;
  for (int i = 0; i < 6000 && !fs::exists(done); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(done));
  EXPECT_EQ(summary_of(dir)["scenario"], "screwing");
  EXPECT_EQ(summary_of(dir)["video"], "written");
  EXPECT_NE(slurp((dir / "log.csv").string()).find("f4_q3"), std::string::npos);
  EXPECT_NE(slurp((dir / "scenario.yaml").string()).find("name: screwing"), std::string::npos);
}

TEST(SafeOutputs, OutputPathsThatCannotHoldARunSaySo) {
  const fs::path link = fresh_path("dangling");
  fs::create_symlink("/nonexistent/target", link);
  CliRun r = handsim(std::string(kQuickRun) + " --out " + shell_quoted(link.string()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(link.string() + ": is a dangling symbolic link (to /nonexistent/target)"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));

  // A link to a directory is followed: the run replaces the directory it points to.
  const fs::path real = fresh_path("link_target"), to_real = fresh_path("link_to_dir");
  fs::create_directories(real);
  fs::create_directory_symlink(real, to_real);
  r = handsim(std::string(kQuickRun) + " --out " + shell_quoted(to_real.string()));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(real / "log.csv"));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(to_real)));

  // No permission: the system's reason is given.
  r = handsim(std::string(kQuickRun) + " --out /proc/handsim_run");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/proc"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("cannot write\n"), std::string::npos) << "no reason: " << r.err;
}

// A small file system of its own (tmpfs; needs root and mount): a full disk is exit 5 with
// the system's reason and leaves nothing behind, a read-only one says so.
class SmallFileSystem {
 public:
  SmallFileSystem(const std::string& name, const std::string& options) : dir_(fresh_path(name)) {
    fs::create_directories(dir_);
    mounted_ = geteuid() == 0 && std::system(("mount -t tmpfs -o " + options + " tmpfs " +
                                              shell_quoted(dir_.string()) + " 2>/dev/null")
                                                 .c_str()) == 0;
  }
  ~SmallFileSystem() {
    if (mounted_) std::system(("umount " + shell_quoted(dir_.string())).c_str());
  }
  bool mounted() const { return mounted_; }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
  bool mounted_ = false;
};

TEST(SafeOutputs, AFullOrReadOnlyFileSystemSaysWhy) {
  const SmallFileSystem full("full_fs", "size=16k");
  if (!full.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here";
  CliRun r =
      handsim(std::string(kQuickRun) + " --out " + shell_quoted((full.dir() / "run").string()));
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_NE(r.err.find("cannot write: No space left on device"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(full.dir())) << "the staged run and the lock are gone";

  const SmallFileSystem ro("ro_fs", "ro,size=16k");
  ASSERT_TRUE(ro.mounted());
  r = handsim(std::string(kQuickRun) + " --out " + shell_quoted((ro.dir() / "run").string()));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("Read-only file system"), std::string::npos) << r.err;
}

// --- compare ---------------------------------------------------------------------------

std::string golden_log() {
  return slurp(std::string(HANDSIM_SOURCE_DIR) + "/tests/golden/screwing_log.csv");
}

// Every number but t replaced by `with`; blanks and text stay, so that only the numbers
// can make a mismatch.
std::string every_value(const std::string& log, const std::string& with) {
  std::string out;
  std::size_t pos = 0;
  bool header = true;
  while (pos < log.size()) {
    const std::size_t end = log.find('\n', pos);
    const std::string line = log.substr(pos, end - pos);
    pos = end + 1;
    if (header) {
      out += line + "\n";
      header = false;
      continue;
    }
    std::size_t at = line.find(',');
    out += line.substr(0, at);
    while (at != std::string::npos) {
      const std::size_t next = line.find(',', at + 1);
      const std::string cell =
          line.substr(at + 1, next == std::string::npos ? next : next - at - 1);
      const bool number =
          !cell.empty() && (std::isdigit(static_cast<unsigned char>(cell[0])) || cell[0] == '-');
      out += "," + (number ? with : cell);
      at = next;
    }
    out += "\n";
  }
  return out;
}

CliRun compare(const std::string& run, const std::string& golden, const std::string& options = "") {
  const fs::path a = fresh_path("cmp_run.csv"), b = fresh_path("cmp_golden.csv");
  write(a, run);
  write(b, golden);
  return handsim("compare " + a.string() + " " + b.string() + " " + options);
}

TEST(Compare, NanAgainstANumberIsAMismatchBothWays) {
  const std::string golden = golden_log(), nan = every_value(golden, "nan");
  CliRun r = compare(nan, golden);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("OUTSIDE"), std::string::npos);
  r = compare(golden, nan);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  r = compare(every_value(golden, "inf"), golden, "--atol 1e300");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  // The golden gate's own columns and tolerance.
  r = compare(nan, golden,
              "--columns '^(obj_[xyz]|f[0-9]_(des|meas)_[xyz])$' --atol 1e-4 --rtol 0");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_EQ(compare(golden, golden).exit_code, 0);
}

TEST(Compare, NanInTimeIsAnotherTimeBase) {
  std::string golden = golden_log(), run = golden;
  run.replace(run.find("\n0.01,") + 1, 4, "nan");
  const CliRun r = compare(run, golden);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("different time bases at row 1: t = nan vs 0.01"), std::string::npos)
      << r.err;
}

TEST(Compare, CrlfLogsAreAccepted) {
  std::string golden = golden_log(), crlf;
  for (char c : golden) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_EQ(compare(crlf, golden).exit_code, 0);
  EXPECT_EQ(compare(golden, crlf).exit_code, 0);
}

// Patterns and names that overflow std::regex's recursion or take it exponential time.
TEST(Compare, ColumnPatternsCannotCrashOrHang) {
  const std::string golden = golden_log();
  CliRun r = compare(golden, golden, "--columns '(x+x+)+y'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no column of the golden log matches"), std::string::npos) << r.err;
  const std::string long_name = std::string(50000, 'x');
  const std::string log = "t," + long_name + "\n0.01,1\n0.02,2\n";
  r = compare(log, log, "--columns '(x+x+)+y'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = compare(log, log, "--columns '(x|xx)+'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = compare(golden, golden, "--columns " + std::string(5000, 'a'));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("at most 4096 bytes"), std::string::npos) << r.err;
  r = compare(golden, golden, "--columns '(unclosed'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a regular expression (RE2)"), std::string::npos) << r.err;
}

// --- limits and last-resort errors -------------------------------------------------------

TEST(Limits, InvalidUtf8InAPathStillGivesValidJson) {
  const fs::path dir = fresh_path("utf8");
  const fs::path file = dir / "grasp\xff\xfe.yaml";
  fs::create_directories(dir);
  fs::copy_file(std::string(HANDSIM_SOURCE_DIR) + "/scenes/grasps/paper_example1.yaml", file);
  for (const char* cmd : {"solve", "margin"}) {
    SCOPED_TRACE(cmd);
    const CliRun r = handsim(std::string(cmd) + " " + shell_quoted(file.string()) + " --json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NO_THROW(EXPECT_TRUE(nlohmann::json::parse(r.out).is_object())) << r.out;
  }
}

TEST(Limits, WorkIsBoundedBeforeItStarts) {
  CliRun r = handsim("solve scenes/grasps/paper_example1.yaml --repeat 100000000000000");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--repeat times the contacts must be at most 2000000"), std::string::npos)
      << r.err;
  r = handsim("margin scenes/grasps/paper_example1.yaml --repeat 100000");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--repeat times the contacts must be at most 20000"), std::string::npos)
      << r.err;
  r = handsim("solve scenes/grasps/paper_example1.yaml --max-iterations 1000000");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--max-iterations must be at most 10000"), std::string::npos) << r.err;

  std::string contacts;
  for (int i = 0; i < 65; ++i)
    contacts += "  - {position: [" + std::to_string(i * 0.01) + ", 0, -1], normal: [0, 0, 1]}\n";
  const fs::path many = fresh_path("many.yaml");
  write(many, "model: point\nmass: 1\nwrench: [0, 0, 9.81, 0, 0, 0]\nfriction: 0.5\ncontacts:\n" +
                  contacts);
  r = handsim("solve " + many.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("key 'contacts': 65 contacts; at most 64"), std::string::npos) << r.err;

  const fs::path big = fresh_path("big.yaml");
  write(big, "model: point\n# " + std::string(2 << 20, 'x') + "\n");
  r = handsim("solve " + big.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bytes; at most 1048576 are read"), std::string::npos) << r.err;
}

// Running out of memory is its own exit code and one line, never an abort or "bad input".
TEST(Limits, OutOfMemoryIsExitFive) {
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
  GTEST_SKIP() << "AddressSanitizer reserves more address space than the limit";
#endif
#endif
  const fs::path dir = fresh_path("oom");
  // 8 cameras of 4096 x 4096 need about 1 GB of images; the address space is held to 700 MB.
  std::string cameras = "render.cameras=[";
  for (int c = 0; c < 8; ++c)
    cameras += std::string(c ? ", " : "") + "{name: c" + std::to_string(c) +
               ", width: 4096, height: 4096}";
  cameras += "]";
  const CliRun r = handsim("run scenes/box_on_table.yaml --quiet --set " + shell_quoted(cameras) +
                               " --out " + shell_quoted(dir.string()),
                           "ulimit -v 700000;");
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_NE(r.err.find("out of memory"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
