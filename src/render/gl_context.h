// The off-screen GL context (OSMesa). The only file that knows how the context is made.
#pragma once

#include <vector>

namespace handsim::render {

class GlContext {
 public:
  GlContext(int width, int height);  // throws std::runtime_error
  ~GlContext();
  void make_current();
  // Leaves the calling thread with no current context, so that another thread may make
  // this one current.
  void release();
  const unsigned char* pixels() const { return buffer_.data(); }  // RGBA, rows bottom-up

 private:
  void* context_ = nullptr;
  int width_, height_;
  std::vector<unsigned char> buffer_;
};

}  // namespace handsim::render
