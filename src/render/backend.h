// Between the renderer (renderer.cpp, linked into every program) and its GL module
// (gl_renderer.cpp, libhandsim_render_gl.so, loaded on first use). Both are built by the
// same compiler from this one header, so the module may hand back a C++ object.
#pragma once

#include <cstddef>

#include "handsim/render/scene.h"

namespace handsim::render {

// m: a segment or an offset that is drawn (an arrow, a camera's line of sight) shorter
// than this has no direction worth drawing: a thousandth of a millimetre.
inline constexpr double kDrawnLength = 1e-6;

class Backend {
 public:
  virtual ~Backend() = default;
  // Draws `scene` seen by `camera` (of the backend's size) into `out`, on any thread (one
  // at a time): no GL context is left current on the calling thread.
  virtual void render(const Scene& scene, const Camera& camera, Image& out) = 0;
};

}  // namespace handsim::render

// The module's entry point: a backend for images of width x height in *out. Returns
// kCreated, kOutOfMemory, or kFailed with the reason written into error[size].
enum HandsimRenderGlStatus { kCreated, kOutOfMemory, kFailed };
extern "C" HandsimRenderGlStatus handsim_render_gl_create(int width, int height,
                                                          handsim::render::Backend** out,
                                                          char* error, std::size_t size);
using HandsimRenderGlCreate = decltype(&handsim_render_gl_create);
