#include "exorehab/render/offscreen_context.hpp"

#include <GL/osmesa.h>

#include <stdexcept>

namespace exorehab::render {
namespace {
// Depth, stencil and accumulation bits of the context: MuJoCo renders shadows and reflections
// in its own framebuffer objects, the default framebuffer needs a depth buffer only.
constexpr int kDepthBits = 24;
constexpr int kStencilBits = 8;
constexpr int kAccumBits = 0;
constexpr int kBytesPerPixel = 4;  // RGBA
}  // namespace

OffscreenContext::OffscreenContext(int width, int height) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("render: frame size must be positive");
  }
  OSMesaContext context =
      OSMesaCreateContextExt(OSMESA_RGBA, kDepthBits, kStencilBits, kAccumBits, nullptr);
  if (!context) throw std::runtime_error("render: OSMesa could not create an OpenGL context");
  buffer_.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
                 kBytesPerPixel);
  if (!OSMesaMakeCurrent(context, buffer_.data(), GL_UNSIGNED_BYTE, width, height)) {
    OSMesaDestroyContext(context);
    throw std::runtime_error("render: OSMesa could not make its OpenGL context current");
  }
  context_ = context;
}

OffscreenContext::~OffscreenContext() {
  OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

}  // namespace exorehab::render
