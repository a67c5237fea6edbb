// replay.json, what report.html's 3D replay shows: every logged period, with the object's
// pose and each finger's forces as the log has them, the shapes the frames draw, and text
// that cannot end the page's script element.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "handsim/scenario/report.h"
#include "handsim/scenario/runner.h"
#include "scene_fixture.h"

namespace handsim::scenario {
namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// RFC 4648 base64 with padding, as JavaScript's atob() reads it.
std::string unbase64(const std::string& s) {
  std::string out;
  unsigned v = 0;
  int bits = 0;
  for (char c : s) {
    int d;
    if (c >= 'A' && c <= 'Z')
      d = c - 'A';
    else if (c >= 'a' && c <= 'z')
      d = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      d = c - '0' + 52;
    else if (c == '+')
      d = 62;
    else if (c == '/')
      d = 63;
    else
      break;  // '=': padding
    v = v << 6 | static_cast<unsigned>(d);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((v >> bits) & 0xff);
    }
  }
  return out;
}

template <typename T>
std::vector<T> decoded(const Json& j) {
  const std::string bytes = unbase64(j.get<std::string>());
  EXPECT_EQ(bytes.size() % sizeof(T), 0u);
  std::vector<T> v(bytes.size() / sizeof(T));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

struct ReplayRun {
  fs::path dir;
  LogTable log;
  Json replay;
};

ReplayRun headless_run(const std::string& name) {
  ReplayRun r;
  r.dir = fs::path(::testing::TempDir()) / (std::to_string(getpid()) + "_" + name);
  fs::remove_all(r.dir);
  RunOptions options{r.dir.string(), false, false, false};
  options.table = &r.log;
  run_scenario(testing::load_scene("screwing.yaml"), options);
  r.replay = Json::parse(slurp(r.dir / "replay.json"));
  return r;
}

std::size_t column(const LogTable& log, const std::string& name) {
  for (std::size_t c = 0; c < log.columns.size(); ++c)
    if (log.columns[c] == name) return c;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

TEST(Replay, EveryPeriodIsThereAsLogged) {
  const ReplayRun r = headless_run("replay_periods");
  const Json& j = r.replay;
  ASSERT_EQ(j["format"], "handsim-replay 1");
  const long periods = j["periods"].get<long>();
  ASSERT_EQ(periods, r.log.rows);
  ASSERT_GT(periods, 100);
  const std::vector<double> t = decoded<double>(j["t"]);
  const std::vector<std::uint8_t> phase = decoded<std::uint8_t>(j["phase"]);
  const std::vector<float> poses = decoded<float>(j["poses"]);
  const std::vector<float> forces = decoded<float>(j["forces"]);
  const std::size_t shapes = j["shapes"].size(), fingers = j["fingers"].size();
  ASSERT_EQ(fingers, 4u);
  // Support, object, palm, then per finger its links and its tip (18 for the paper's hand).
  ASSERT_EQ(shapes, 18u);
  EXPECT_EQ(j["shapes"][1]["kind"], "box");
  ASSERT_EQ(t.size(), static_cast<std::size_t>(periods));
  ASSERT_EQ(phase.size(), t.size());
  ASSERT_EQ(poses.size(), t.size() * shapes * 7);
  ASSERT_EQ(forces.size(), t.size() * fingers * 13);
  const std::size_t object = j["object"].get<std::size_t>();
  const char* pose_columns[] = {"obj_x", "obj_y", "obj_z", "obj_qx", "obj_qy", "obj_qz"};
  const std::size_t ct = column(r.log, "t"), cphase = column(r.log, "phase");
  const std::size_t cqw = column(r.log, "obj_qw");
  int contact_changes = 0;
  for (long p = 0; p < periods; ++p) {
    const auto row = static_cast<std::size_t>(p);
    ASSERT_EQ(t[row], r.log.at(p, ct)) << p;
    EXPECT_EQ(j["phases"][phase[row]], r.log.words[static_cast<std::size_t>(r.log.at(p, cphase))])
        << p;
    const float* pose = &poses[(row * shapes + object) * 7];
    // The quaternion's sign is free: compare with the log's w made positive.
    const double sign = r.log.at(p, cqw) * pose[6] < 0 ? -1 : 1;
    for (int k = 0; k < 6; ++k)
      ASSERT_NEAR(pose[k], (k < 3 ? 1 : sign) * r.log.at(p, column(r.log, pose_columns[k])), 2e-7)
          << pose_columns[k] << " at " << t[row];
    ASSERT_NEAR(pose[6], sign * r.log.at(p, cqw), 2e-7);
    for (std::size_t f = 0; f < fingers; ++f) {
      const std::string n = "f" + std::to_string(f + 1) + "_";
      const float* force = &forces[(row * fingers + f) * 13];
      const bool contact = r.log.at(p, column(r.log, n + "contact")) > 0.5;
      ASSERT_EQ(force[9] > 0.5f, contact) << n << " at " << t[row];
      if (p > 0) contact_changes += contact != (forces[((row - 1) * fingers + f) * 13 + 9] > 0.5f);
      for (int k = 0; k < 3; ++k) {
        const char axis[] = {static_cast<char>('x' + k), 0};
        const double desired = r.log.at(p, column(r.log, n + "des_" + axis));
        if (std::isnan(desired))
          ASSERT_TRUE(std::isnan(force[3 + k])) << n << " at " << t[row];
        else
          ASSERT_NEAR(force[3 + k], desired, 1e-6 * (1 + std::abs(desired)));
        const double measured = r.log.at(p, column(r.log, n + "meas_" + axis));
        ASSERT_NEAR(force[6 + k], measured, 1e-6 * (1 + std::abs(measured)));
        ASSERT_NEAR(force[10 + k], r.log.at(p, column(r.log, n + "n_" + axis)), 1e-6);
      }
    }
  }
  EXPECT_GE(contact_changes, 5);  // four contacts made, one broken
  // The frames' arrow scale where frames were drawn; here none: the largest force 3 cm.
  EXPECT_GT(j["arrow_scale"].get<double>(), 0);
  EXPECT_EQ(j["cameras"][0]["name"], "main");
  EXPECT_EQ(j["friction"].get<double>(), 1.0);  // the paper's box
}

TEST(Replay, ThePageInlinesItSoThatNoTextEndsItsScript) {
  const ReplayRun r = headless_run("replay_page");
  std::string html = slurp(r.dir / "report.html");
  EXPECT_NE(html.find("<div id='replay' class='replay'></div>"), std::string::npos);
  EXPECT_NE(html.find("<script type='application/json' id='handsim-replay-data'>{"),
            std::string::npos);
  // A scenario name that would end the script element and start another.
  Json j = r.replay;
  j["scenario"] = "</script><script>alert(1)</script>";
  std::ofstream(r.dir / "replay.json") << j.dump();
  write_report(r.dir);
  html = slurp(r.dir / "report.html");
  EXPECT_EQ(html.find("alert(1)</script>"), std::string::npos);
  EXPECT_NE(html.find("\\u003c/script>\\u003cscript>alert(1)\\u003c/script>"), std::string::npos);
  // replay.json that is not JSON: the page says so and carries no replay.
  std::ofstream(r.dir / "replay.json") << "{ not json";
  write_report(r.dir);
  html = slurp(r.dir / "report.html");
  EXPECT_NE(html.find("replay.json is not JSON"), std::string::npos);
  EXPECT_EQ(html.find("handsim-replay-data"), std::string::npos);
}

TEST(Replay, ARunCanLeaveItOut) {
  const fs::path dir = fs::path(::testing::TempDir()) / (std::to_string(getpid()) + "_no_replay");
  fs::remove_all(dir);
  RunOptions options{dir.string(), false, false, false};
  options.replay = false;
  run_scenario(testing::load_scene("screwing.yaml"), options);
  EXPECT_FALSE(fs::exists(dir / "replay.json"));
  // The replay's place says that it was not recorded; no viewer is inlined.
  const std::string html = slurp(dir / "report.html");
  EXPECT_NE(html.find("Not recorded for this run"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
}

}  // namespace
}  // namespace handsim::scenario
