#include "glfw_context.h"

#include <GLFW/glfw3.h>

#include "lamina/common/error.h"

namespace lamina {

namespace {

// GLFW reports its errors through a callback; the last one explains a failed call.
std::string last_glfw_error = "unknown GLFW error";

void record_glfw_error(int, const char* description) { last_glfw_error = description ? description : "(none)"; }

}  // namespace

GlfwContext::GlfwContext(const WindowParams& params) {
  glfwSetErrorCallback(&record_glfw_error);
  if (!glfwInit()) throw_gl("glfw", "glfwInit failed: " + last_glfw_error);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_DEPTH_BITS, 0);
  glfwWindowHint(GLFW_STENCIL_BITS, 0);
  window_ = glfwCreateWindow(params.width, params.height, params.title.c_str(), nullptr, nullptr);
  if (!window_) {
    const std::string why = last_glfw_error;
    glfwTerminate();
    throw_gl("glfw", "cannot open a " + std::to_string(params.width) + "x" + std::to_string(params.height) +
                         " window with a GL 3.3 core context: " + why);
  }
  platform_ = "window";
  try {
    glfwMakeContextCurrent(window_);
    initialize_gl(&glfwGetProcAddress);
  } catch (...) {
    glfwDestroyWindow(window_);
    glfwTerminate();
    throw;
  }
}

GlfwContext::~GlfwContext() {
  glfwDestroyWindow(window_);
  glfwTerminate();
}

void GlfwContext::make_current() {
  glfwMakeContextCurrent(window_);
  bind_loader();
}

}  // namespace lamina
