#include "gl_context.h"

#include <stdexcept>
#include <string>

#include <GL/osmesa.h>

namespace handsim::render {

GlContext::GlContext(int width, int height)
    : width_(width), height_(height), buffer_(static_cast<std::size_t>(width) * height * 4) {
  // RGBA, 24-bit depth, no stencil or accumulation buffer.
  context_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (context_ == nullptr) throw std::runtime_error("OSMesa: cannot create a context");
  make_current();
}

GlContext::~GlContext() {
  if (context_ != nullptr) OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

void GlContext::make_current() {
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_.data(), GL_UNSIGNED_BYTE,
                         width_, height_))
    throw std::runtime_error("OSMesa: cannot bind a " + std::to_string(width_) + "x" +
                             std::to_string(height_) + " buffer");
}

void GlContext::release() { OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0); }

}  // namespace handsim::render
