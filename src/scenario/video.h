// run.mp4 encoded while the run renders: ffmpeg, started directly (no shell sees a path),
// reads the first camera's frames as raw RGB on its standard input and encodes them on
// the other core.
#pragma once

#include <sys/types.h>
#include <filesystem>
#include <string>

#include "handsim/render/scene.h"

namespace handsim::scenario {

struct VideoResult {
  enum class Status { kWritten, kNotInstalled, kFailed };
  Status status = Status::kFailed;
  std::string message;  // why it failed; empty when written
};

const char* to_string(VideoResult::Status status);

class VideoStream {
 public:
  // Starts ffmpeg for width x height frames at `fps` into `out_dir`/run.tmp.mp4, with its
  // diagnostics in `out_dir`/ffmpeg.log (removed at the end; its last line is the message
  // of a failure). If it cannot start, every write is refused and finish() says why.
  VideoStream(int width, int height, double fps, const std::filesystem::path& out_dir);
  // A stream not finished is closed and its process reaped; its files are left for the
  // staging directory to take away.
  ~VideoStream();
  VideoStream(const VideoStream&) = delete;
  VideoStream& operator=(const VideoStream&) = delete;

  // One frame of the stream's size. False once ffmpeg has stopped reading (it failed);
  // finish() then reports how. Call from one thread at a time; SIGPIPE must be blocked
  // in that thread.
  bool write(const render::Image& frame);
  // Closes the input, waits for ffmpeg, and renames run.tmp.mp4 to run.mp4.
  VideoResult finish();

 private:
  void close_and_wait();
  std::filesystem::path dir_;
  int width_, height_;
  pid_t pid_ = -1;
  int fd_ = -1;     // ffmpeg's standard input
  int status_ = 0;  // ffmpeg's wait status
  bool reaped_ = false;
  VideoResult start_failure_;  // set when ffmpeg did not start
};

}  // namespace handsim::scenario
