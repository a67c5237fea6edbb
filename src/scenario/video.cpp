#include "video.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <vector>

extern char** environ;

namespace handsim::scenario {
namespace fs = std::filesystem;
namespace {

// ffmpeg's image-sequence input reads '%' as the start of a pattern: double it.
std::string escape_percent(const std::string& s) {
  std::string out;
  for (char c : s) {
    out += c;
    if (c == '%') out += '%';
  }
  return out;
}

std::string last_line(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  constexpr std::size_t kMaxMessage = 200;
  if (last.size() > kMaxMessage) last = last.substr(0, kMaxMessage) + "...";
  return last;
}

}  // namespace

const char* to_string(VideoResult::Status status) {
  switch (status) {
    case VideoResult::Status::kWritten:
      return "written";
    case VideoResult::Status::kNotInstalled:
      return "ffmpeg not installed";
    case VideoResult::Status::kFailed:
      return "failed";
  }
  return "failed";
}

VideoResult encode_video(const fs::path& frames_dir, double fps, const fs::path& out_dir) {
  VideoResult result;
  std::error_code ec;
  // Absolute paths: none can start with '-' (an option) or read as a protocol ("x:").
  const fs::path frames = fs::absolute(frames_dir, ec), dir = fs::absolute(out_dir, ec);
  const fs::path tmp = dir / "run.tmp.mp4", diag = dir / "ffmpeg.log";
  char rate[32];
  const auto r = std::to_chars(rate, rate + sizeof rate - 1, fps);
  *r.ptr = '\0';
  const std::string input = escape_percent(frames.string()) + "/frame_%05d.png";
  std::vector<std::string> args = {"ffmpeg",
                                   "-nostdin",
                                   "-y",
                                   "-loglevel",
                                   "error",
                                   "-framerate",
                                   rate,
                                   "-i",
                                   input,
                                   "-pix_fmt",
                                   "yuv420p",
                                   "-vf",
                                   "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                   tmp.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, diag.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int spawned = posix_spawnp(&pid, "ffmpeg", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    fs::remove(diag, ec);
    result.status =
        spawned == ENOENT ? VideoResult::Status::kNotInstalled : VideoResult::Status::kFailed;
    result.message = spawned == ENOENT
                         ? "ffmpeg is not on PATH"
                         : std::string("cannot start ffmpeg: ") + std::strerror(spawned);
    return result;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const std::string said = last_line(diag);
  fs::remove(diag, ec);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::is_regular_file(tmp, ec)) {
    fs::rename(tmp, dir / "run.mp4", ec);
    if (!ec) {
      result.status = VideoResult::Status::kWritten;
      return result;
    }
    result.message = "cannot rename run.tmp.mp4: " + ec.message();
  } else if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    result.message = "ffmpeg could not be run";
  } else if (WIFEXITED(status)) {
    result.message = "ffmpeg exited with status " + std::to_string(WEXITSTATUS(status)) +
                     (said.empty() ? "" : ": " + said);
  } else {
    result.message = "ffmpeg was killed by signal " + std::to_string(WTERMSIG(status));
  }
  fs::remove(tmp, ec);
  result.status = VideoResult::Status::kFailed;
  return result;
}

}  // namespace handsim::scenario
