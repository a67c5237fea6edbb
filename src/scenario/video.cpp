#include "video.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <vector>

extern char** environ;

namespace handsim::scenario {
namespace fs = std::filesystem;
namespace {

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

VideoStream::VideoStream(int width, int height, double fps, const fs::path& out_dir)
    : width_(width), height_(height) {
  std::error_code ec;
  // Absolute paths: none can start with '-' (an option) or read as a protocol ("x:").
  dir_ = fs::absolute(out_dir, ec);
  const fs::path tmp = dir_ / "run.tmp.mp4", diag = dir_ / "ffmpeg.log";
  char rate[32];
  const auto r = std::to_chars(rate, rate + sizeof rate - 1, fps);
  *r.ptr = '\0';
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  // Raw RGB frames of the first camera on standard input; H.264 at the ultrafast preset
  // (it shares two cores with the drawing and the PNG encoding: ultrafast takes about
  // half of veryfast's CPU, and at the same quality setting gives a closer picture in a
  // larger file), padded to even sides.
  std::vector<std::string> args = {"ffmpeg", "-nostdin", "-y", "-loglevel", "error"};
  for (const char* a : {"-f", "rawvideo", "-pix_fmt", "rgb24", "-video_size"}) args.push_back(a);
  args.insert(args.end(), {size, "-framerate", rate, "-i", "pipe:0"});
  for (const char* a :
       {"-preset", "ultrafast", "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"})
    args.push_back(a);
  args.push_back(tmp.string());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) {
    start_failure_.message = std::string("cannot make a pipe for ffmpeg: ") + std::strerror(errno);
    return;
  }
  // A whole frame fits in the pipe (64 KiB by default; 1 MiB is what an unprivileged
  // process may ask for), so that writing one takes one call, not a context switch to
  // ffmpeg every 64 KiB. Best effort: the default size works too, only slower.
  fcntl(pipe_fds[1], F_SETPIPE_SZ, 1 << 20);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[0], 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, diag.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int spawned = posix_spawnp(&pid_, "ffmpeg", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[0]);
  if (spawned != 0) {
    ::close(pipe_fds[1]);
    pid_ = -1;
    fs::remove(diag, ec);
    start_failure_.status =
        spawned == ENOENT ? VideoResult::Status::kNotInstalled : VideoResult::Status::kFailed;
    start_failure_.message = spawned == ENOENT
                                 ? "ffmpeg is not on PATH"
                                 : std::string("cannot start ffmpeg: ") + std::strerror(spawned);
    return;
  }
  fd_ = pipe_fds[1];
}

VideoStream::~VideoStream() { close_and_wait(); }

bool VideoStream::write(const render::Image& frame) {
  if (fd_ < 0 || frame.width != width_ || frame.height != height_) return false;
  const unsigned char* p = frame.rgb.data();
  std::size_t left = frame.rgb.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {  // EPIPE: ffmpeg has exited; finish() reports its status
      ::close(fd_);
      fd_ = -1;
      return false;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return true;
}

void VideoStream::close_and_wait() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (pid_ > 0 && !reaped_) {
    while (waitpid(pid_, &status_, 0) < 0 && errno == EINTR) {
    }
    reaped_ = true;
  }
}

VideoResult VideoStream::finish() {
  if (pid_ < 0) return start_failure_;
  close_and_wait();
  VideoResult result;
  std::error_code ec;
  const fs::path tmp = dir_ / "run.tmp.mp4", diag = dir_ / "ffmpeg.log";
  const std::string said = last_line(diag);
  fs::remove(diag, ec);
  const int status = status_;
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::is_regular_file(tmp, ec)) {
    fs::rename(tmp, dir_ / "run.mp4", ec);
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
