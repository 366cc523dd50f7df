// The GLFW backend of the GL layer: a window with a GL 3.3+ core,
// forward-compatible context, for the viewer. It is the third Context
// implementation beside OSMesa and EGL (gl/context.h); the window's default
// framebuffer is what the viewer draws its panels into.
#pragma once

#include <string>

#include "lamina/gl/context.h"

struct GLFWwindow;

namespace lamina {

struct WindowParams {
  int width = 1280;     // screen coordinates
  int height = 720;
  std::string title = "lamina-viewer";
};

class GlfwContext final : public Context {
 public:
  // Initialises GLFW, opens the window and fills the loader from
  // glfwGetProcAddress. Throws a GL error naming what failed (no display,
  // no 3.3 core context).
  explicit GlfwContext(const WindowParams& params);
  ~GlfwContext() override;

  void make_current() override;
  Backend backend() const override { return Backend::glfw; }
  GLFWwindow* window() const { return window_; }

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace lamina
