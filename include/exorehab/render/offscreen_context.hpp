// An OpenGL context without a display, for rendering videos on a headless machine: Mesa's
// OSMesa (software rendering into a memory buffer; Debian's libosmesa6). MuJoCo then renders
// into its own offscreen framebuffer inside it.
#pragma once

#include <memory>
#include <vector>

namespace exorehab::render {

/// Makes an OSMesa context of `width` x `height` pixels current on the calling thread for the
/// object's life. Throws std::runtime_error when OSMesa cannot create one.
class OffscreenContext {
 public:
  OffscreenContext(int width, int height);
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

 private:
  void* context_ = nullptr;            // OSMesaContext
  std::vector<unsigned char> buffer_;  // the default framebuffer OSMesa draws into
};

}  // namespace exorehab::render
