// A run's frames leave the simulation's thread here: a worker thread writes each frame's
// PNG (when the run keeps frames) and feeds the first camera's frames to ffmpeg, while the
// simulation and the drawing go on. Images travel in a fixed ring of slots, so that a
// slow disk or encoder holds the run back (it waits for a free slot) instead of filling
// memory.
#pragma once

#include <condition_variable>
#include <exception>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "handsim/render/scene.h"
#include "video.h"

namespace handsim::scenario {

class FrameWriter {
 public:
  struct Slot {
    render::Image image;
    std::filesystem::path png;  // where to write it, empty for none
    bool video = false;         // feed it to ffmpeg
  };

  // `video`: the first camera's size and the rate, or none for no video.
  struct VideoSpec {
    int width, height;
    double fps;
  };
  FrameWriter(const std::filesystem::path& dir, const std::optional<VideoSpec>& video);
  // Stops the worker; frames not yet written are dropped (the run failed).
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  // A slot to draw into, waiting while all are in flight. Rethrows the worker's failure.
  Slot& acquire();
  // Hands a slot from acquire() to the worker, or back unused.
  void submit(Slot& slot);
  void release(Slot& slot);
  // Waits until every frame is written, then ends the video. Rethrows a write failure.
  // The video's result, if one was asked for.
  std::optional<VideoResult> finish();
  // Seconds the worker spent encoding PNGs, and writing to ffmpeg (valid after finish()).
  double png_s() const { return png_s_; }
  double video_s() const { return video_s_; }

 private:
  static constexpr int kSlots = 6;
  void work();
  void rethrow();
  std::vector<Slot> slots_;
  std::vector<Slot*> free_, queue_;  // queue_: FIFO, front first
  std::mutex mutex_;
  std::condition_variable changed_;
  bool stopping_ = false;
  std::exception_ptr failure_;
  std::optional<VideoStream> stream_;
  bool stream_ok_ = true;
  double png_s_ = 0, video_s_ = 0;
  std::thread worker_;  // last: starts after everything it uses
};

}  // namespace handsim::scenario
