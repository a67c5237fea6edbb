// run.mp4 from a run's frames, with ffmpeg started directly (no shell sees a path).
#pragma once

#include <filesystem>
#include <string>

namespace handsim::scenario {

struct VideoResult {
  enum class Status { kWritten, kNotInstalled, kFailed };
  Status status = Status::kFailed;
  std::string message;  // why it failed; empty when written
};

const char* to_string(VideoResult::Status status);

// Encodes `frames_dir`/frame_NNNNN.png at `fps` into `out_dir`/run.mp4, through
// run.tmp.mp4 and a rename. ffmpeg's diagnostics go to `out_dir`/ffmpeg.log, which is
// removed again; its last line is the message of a failure.
VideoResult encode_video(const std::filesystem::path& frames_dir, double fps,
                         const std::filesystem::path& out_dir);

}  // namespace handsim::scenario
