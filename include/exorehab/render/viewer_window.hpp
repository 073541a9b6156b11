// A window for watching a walk live (`exorehab view`): GLFW on the X display, its OpenGL context
// current on the calling thread, and the keys the user pressed since the last poll.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace exorehab::render {

/// What a key press asks of a live walk.
enum class ViewKey {
  push_forward,   ///< up arrow: push the pelvis forward (+x)
  push_backward,  ///< down arrow: backward (-x)
  push_left,      ///< left arrow: to the left (+y)
  push_right,     ///< right arrow: to the right (-y)
  effort_up,      ///< + (or =, keypad +): the patient pushes harder
  effort_down,    ///< - (keypad -): the patient holds back more
  quit,           ///< Escape, q, or the window closed
};

/// "up", "down", "left", "right", "plus", "minus", "quit" (names of --press); throws
/// std::invalid_argument naming the accepted names otherwise.
ViewKey parseViewKey(const std::string& name);
const char* toString(ViewKey key) noexcept;

/// A visible, fixed-size window. Throws std::runtime_error when there is no display (with how to
/// get one: Xvfb) or GLFW cannot create the window.
class ViewerWindow {
 public:
  ViewerWindow(int width, int height, const std::string& title);
  ~ViewerWindow();
  ViewerWindow(const ViewerWindow&) = delete;
  ViewerWindow& operator=(const ViewerWindow&) = delete;

  /// Processes the window's events; returns the keys pressed since the last call, in order.
  std::vector<ViewKey> poll();
  /// Shows the frame drawn into the back buffer.
  void present();
  int framebufferWidth() const noexcept { return framebuffer_width_; }
  int framebufferHeight() const noexcept { return framebuffer_height_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int framebuffer_width_ = 0, framebuffer_height_ = 0;
};

}  // namespace exorehab::render
