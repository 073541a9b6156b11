#include "exorehab/render/viewer_window.hpp"

#include <GLFW/glfw3.h>

#include <array>
#include <cstdlib>
#include <stdexcept>
#include <utility>

namespace exorehab::render {
namespace {

constexpr std::array<std::pair<const char*, ViewKey>, 7> kKeyNames{{
    {"up", ViewKey::push_forward},
    {"down", ViewKey::push_backward},
    {"left", ViewKey::push_left},
    {"right", ViewKey::push_right},
    {"plus", ViewKey::effort_up},
    {"minus", ViewKey::effort_down},
    {"quit", ViewKey::quit},
}};

// The view key of a GLFW key, if any.
bool viewKeyOf(int key, ViewKey& out) {
  switch (key) {
    case GLFW_KEY_UP:
      out = ViewKey::push_forward;
      return true;
    case GLFW_KEY_DOWN:
      out = ViewKey::push_backward;
      return true;
    case GLFW_KEY_LEFT:
      out = ViewKey::push_left;
      return true;
    case GLFW_KEY_RIGHT:
      out = ViewKey::push_right;
      return true;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD:
      out = ViewKey::effort_up;
      return true;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT:
      out = ViewKey::effort_down;
      return true;
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q:
      out = ViewKey::quit;
      return true;
    default:
      return false;
  }
}

}  // namespace

ViewKey parseViewKey(const std::string& name) {
  for (const auto& [text, key] : kKeyNames) {
    if (name == text) return key;
  }
  throw std::invalid_argument("view: unknown key '" + name +
                              "' (up, down, left, right, plus, minus, quit)");
}

const char* toString(ViewKey key) noexcept {
  for (const auto& [text, k] : kKeyNames) {
    if (k == key) return text;
  }
  return "?";
}

struct ViewerWindow::Impl {
  GLFWwindow* window = nullptr;
  std::vector<ViewKey> pressed;
};

ViewerWindow::ViewerWindow(int width, int height, const std::string& title)
    : impl_(std::make_unique<Impl>()) {
  if (!std::getenv("DISPLAY")) {
    throw std::runtime_error(
        "view: no X display (DISPLAY is not set); on a headless machine run it under Xvfb, e.g. "
        "xvfb-run -a exorehab view ...");
  }
  if (!glfwInit()) throw std::runtime_error("view: GLFW could not start on this display");
  glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
  impl_->window = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!impl_->window) {
    glfwTerminate();
    throw std::runtime_error("view: GLFW could not create an OpenGL window");
  }
  glfwMakeContextCurrent(impl_->window);
  glfwSwapInterval(0);  // the walk paces itself on the clock, not on the screen's refresh
  glfwGetFramebufferSize(impl_->window, &framebuffer_width_, &framebuffer_height_);
  glfwSetWindowUserPointer(impl_->window, impl_.get());
  glfwSetKeyCallback(impl_->window, [](GLFWwindow* window, int key, int, int action, int) {
    ViewKey view_key{};
    if (action == GLFW_PRESS && viewKeyOf(key, view_key)) {
      static_cast<Impl*>(glfwGetWindowUserPointer(window))->pressed.push_back(view_key);
    }
  });
}

ViewerWindow::~ViewerWindow() {
  glfwDestroyWindow(impl_->window);
  glfwTerminate();
}

std::vector<ViewKey> ViewerWindow::poll() {
  glfwPollEvents();
  std::vector<ViewKey> keys = std::move(impl_->pressed);
  impl_->pressed.clear();
  if (glfwWindowShouldClose(impl_->window)) keys.push_back(ViewKey::quit);
  return keys;
}

void ViewerWindow::present() {
  glfwSwapBuffers(impl_->window);
}

}  // namespace exorehab::render
