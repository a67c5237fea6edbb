// Draws a Scene (scene.h) off screen, without display, X server or GPU, and reads it back
// as an Image with rows from the top. The drawing is in a module loaded by the first
// Renderer (libhandsim_render_gl.so: OSMesa), so that a program that never renders never
// loads GL. The GL context lives in gl_context.cpp alone, so that a move from OSMesa to
// EGL surfaceless touches one file.
#pragma once

#include <memory>
#include <string>

#include "handsim/render/scene.h"

namespace handsim::render {

class Renderer {
 public:
  // Throws std::runtime_error if the GL module cannot be loaded or no off-screen context
  // of this size can be made.
  Renderer(int width, int height);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders `scene` seen by `camera` (whose size must be the renderer's) into `out`. Any
  // thread may call it, one at a time.
  void render(const Scene& scene, const Camera& camera, Image& out);

 private:
  int width_, height_;
  struct Impl;  // the loaded module and its backend (renderer.cpp)
  std::unique_ptr<Impl> impl_;
};

// The largest image side: a 4096 x 4096 frame is 64 MB in the GL buffer and 48 MB as RGB.
inline constexpr int kMaxImageSide = 4096;

// Checks a camera: size in [1, kMaxImageSide], finite numbers, target distinct from
// position, field of view in (0, 180). Returns "" if good, else what is wrong (for a load
// error).
std::string camera_problem(const Camera& camera);

// Writes `image` as PNG (libpng, fastest compression) through a temporary file and a
// rename. Throws std::runtime_error on failure.
void write_png(const std::string& path, const Image& image);

}  // namespace handsim::render
