#include "frame_writer.h"

#include <pthread.h>
#include <signal.h>
#include <algorithm>
#include <chrono>

#include "handsim/render/renderer.h"
#include "handsim/scenario/run_dir.h"

namespace handsim::scenario {

FrameWriter::FrameWriter(const std::filesystem::path& dir, const std::optional<VideoSpec>& video)
    : slots_(kSlots) {
  for (Slot& s : slots_) free_.push_back(&s);
  queue_.reserve(kSlots);
  if (video) stream_.emplace(video->width, video->height, video->fps, dir);
  worker_ = std::thread([this] { work(); });
}

FrameWriter::~FrameWriter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    queue_.clear();
  }
  changed_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void FrameWriter::rethrow() {
  if (failure_) std::rethrow_exception(failure_);
}

FrameWriter::Slot& FrameWriter::acquire() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !free_.empty() || failure_; });
  rethrow();
  Slot* s = free_.back();
  free_.pop_back();
  return *s;
}

void FrameWriter::submit(Slot& slot) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back(&slot);
  }
  changed_.notify_all();
}

void FrameWriter::release(Slot& slot) {
  std::lock_guard<std::mutex> lock(mutex_);
  free_.push_back(&slot);
}

void FrameWriter::work() {
  // A write into a pipe whose reader has gone must fail with EPIPE, not end the process:
  // the signal is blocked in this thread, the one that writes to ffmpeg.
  sigset_t pipe_signal;
  sigemptyset(&pipe_signal);
  sigaddset(&pipe_signal, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_signal, nullptr);
  using Clock = std::chrono::steady_clock;
  for (;;) {
    Slot* s = nullptr;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return !queue_.empty() || stopping_; });
      if (queue_.empty()) return;  // stopping, nothing left
      s = queue_.front();
      queue_.erase(queue_.begin());
    }
    try {
      if (!s->png.empty()) {
        const auto t0 = Clock::now();
        try {
          render::write_png(s->png.string(), s->image);
        } catch (const std::runtime_error& e) {
          throw WriteError(e.what());  // a full disk is the outputs' failure, not a bug
        }
        png_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
      }
      if (s->video && stream_ && stream_ok_) {
        const auto t0 = Clock::now();
        stream_ok_ = stream_->write(s->image);
        video_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      failure_ = std::current_exception();
      free_.push_back(s);
      changed_.notify_all();
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      free_.push_back(s);
    }
    changed_.notify_all();
  }
}

std::optional<VideoResult> FrameWriter::finish() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return queue_.empty() || failure_; });
    stopping_ = true;
  }
  changed_.notify_all();
  worker_.join();
  rethrow();
  if (!stream_) return std::nullopt;
  return stream_->finish();
}

}  // namespace handsim::scenario
