// lamina-viewer's input: the mouse over the 3D view and the slice panels,
// the keyboard shortcuts and dropped files.
#include "viewer.h"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iostream>

#include "lamina/common/quote.h"

namespace lamina {

namespace {

constexpr double kOrbitDegreesPerPixel = 0.4;
constexpr double kZoomPerWheelStep = 1.15;

// lamina-viewer-YYYYmmdd-HHMMSS.png in the working folder, numbered when taken twice in a second.
std::string new_screenshot_name() {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  const std::string base = std::string("lamina-viewer-") + stamp;
  std::string name = base + ".png";
  for (int n = 2; std::filesystem::exists(name); ++n) name = base + "-" + std::to_string(n) + ".png";
  return name;
}

}  // namespace

void Viewer::on_key(GLFWwindow* window, int key, int, int action, int mods) {
  auto* viewer = static_cast<Viewer*>(glfwGetWindowUserPointer(window));
  if (action == GLFW_PRESS || (action == GLFW_REPEAT && (key == GLFW_KEY_LEFT_BRACKET || key == GLFW_KEY_RIGHT_BRACKET)))
    viewer->keys_.push_back({key, mods});
}

void Viewer::on_drop(GLFWwindow* window, int count, const char** paths) {
  auto* viewer = static_cast<Viewer*>(glfwGetWindowUserPointer(window));
  for (int i = 0; i < count; ++i) viewer->drops_.emplace_back(paths[i]);
}

void Viewer::handle_input(const Layout& layout) {
  const ImGuiIO& io = ImGui::GetIO();
  const glm::dvec2 mouse = glm::dvec2(io.MousePos.x, io.MousePos.y) * double(framebuffer_scale_);
  const glm::dvec2 delta = glm::dvec2(io.MouseDelta.x, io.MouseDelta.y) * double(framebuffer_scale_);
  const bool mouse_valid = ImGui::IsMousePosValid();
  int over_slice = -1;
  for (int k = 0; k < 3; ++k)
    if (layout.slices[size_t(k)].contains(mouse)) over_slice = k;
  const bool over_view = layout.view.contains(mouse);

  if (mouse_valid && !io.WantCaptureMouse && drag_ == Drag::none) {
    if (ImGui::IsMouseClicked(ImGuiMouseButton_Left) && over_view)
      drag_ = io.KeyShift ? Drag::pan : Drag::orbit;
    else if (ImGui::IsMouseClicked(ImGuiMouseButton_Middle) && over_view)
      drag_ = Drag::pan;
    else if (ImGui::IsMouseClicked(ImGuiMouseButton_Left) && over_slice >= 0)
      drag_ = Drag::crosshair;
    else if (ImGui::IsMouseClicked(ImGuiMouseButton_Right) && over_slice >= 0)
      drag_ = Drag::window_level;
    if (drag_ == Drag::crosshair || drag_ == Drag::window_level) drag_panel_ = over_slice;
    if (io.MouseWheel != 0 && over_view) {
      camera_.zoom = std::clamp(camera_.zoom * std::pow(kZoomPerWheelStep, double(io.MouseWheel)), 0.05, 50.0);
      changed();
    }
    if (io.MouseWheel != 0 && over_slice >= 0) {
      const int axis = int(kSliceAxes[size_t(over_slice)]);
      crosshair_[axis] = std::clamp(crosshair_[axis] + double(io.MouseWheel) / volume_.dims[axis], 0.0, 1.0);
    }
  }

  const bool held = drag_ == Drag::window_level ? ImGui::IsMouseDown(ImGuiMouseButton_Right)
                    : drag_ == Drag::pan       ? ImGui::IsMouseDown(ImGuiMouseButton_Left) ||
                                               ImGui::IsMouseDown(ImGuiMouseButton_Middle)
                                               : ImGui::IsMouseDown(ImGuiMouseButton_Left);
  if (!held) {
    drag_ = Drag::none;
    return;
  }
  switch (drag_) {
    case Drag::none: break;
    case Drag::orbit:
      if (delta != glm::dvec2(0.0)) {
        camera_.azimuth = std::remainder(camera_.azimuth - kOrbitDegreesPerPixel * delta.x, 360.0);
        camera_.elevation = std::clamp(camera_.elevation + kOrbitDegreesPerPixel * delta.y, -90.0, 90.0);
        changed();
      }
      break;
    case Drag::pan:
      if (delta != glm::dvec2(0.0)) {
        // World units per pixel at the box centre: the image's half-height
        // over half the panel's rows (times the eye distance with perspective).
        const Camera camera = view_camera(layout.view);
        double half = camera.half_height;
        if (camera.perspective) half *= glm::length(camera.center - camera.eye);
        const double per_pixel = 2 * half / std::max(1, layout.view.height);
        pan_ += glm::dvec2(-delta.x, delta.y) * per_pixel;
        changed();
      }
      break;
    case Drag::crosshair: {
      const SliceGeometry g =
          slice_geometry(kSliceAxes[size_t(drag_panel_)], layout.slices[size_t(drag_panel_)], volume_.extent());
      const Rect& r = g.image;
      const glm::dvec2 inside(std::clamp(mouse.x, double(r.x), double(r.x + r.width) - 1e-3),
                              std::clamp(mouse.y, double(r.y), double(r.y + r.height) - 1e-3));
      if (const auto uv = slice_coordinates(g, inside)) {
        crosshair_[g.u] = uv->x;
        crosshair_[g.v] = uv->y;
      }
      break;
    }
    case Drag::window_level: {
      // A drag across the panel spans the data range once.
      const double range = std::max(data_range(volume_).width(), 1e-12);
      const double per_pixel = range / std::max(1, layout.slices[size_t(drag_panel_)].width);
      window_level_.window = std::max(range * 1e-4, window_level_.window + delta.x * per_pixel);
      window_level_.level -= delta.y * per_pixel;
      break;
    }
  }
}

void Viewer::handle_keys() {
  std::vector<KeyPress> keys;
  keys.swap(keys_);
  if (ImGui::GetIO().WantTextInput) return;
  for (const KeyPress& k : keys) {
    // Shortcuts are plain keys; with Ctrl, Alt or Super held they belong to ImGui.
    if (k.mods & (GLFW_MOD_CONTROL | GLFW_MOD_ALT | GLFW_MOD_SUPER)) continue;
    // Before the first volume arrives only quitting and screenshots mean anything.
    const bool without_volume =
        k.key == GLFW_KEY_Q || k.key == GLFW_KEY_ESCAPE || k.key == GLFW_KEY_S || k.key == GLFW_KEY_F12;
    if (!has_volume_ && !without_volume) continue;
    switch (k.key) {
      case GLFW_KEY_H:
      case GLFW_KEY_F1: show_help_ = !show_help_; break;
      case GLFW_KEY_R: reset_camera(); break;
      case GLFW_KEY_S:
      case GLFW_KEY_F12: screenshot_request_ = new_screenshot_name(); break;
      case GLFW_KEY_1: switch_mode(RenderMode::slice3d); break;
      case GLFW_KEY_2: switch_mode(RenderMode::slice2d); break;
      case GLFW_KEY_3: switch_mode(RenderMode::splat); break;
      case GLFW_KEY_4: switch_mode(RenderMode::shear_warp); break;
      case GLFW_KEY_M: params_.mip = !params_.mip; changed(); break;
      case GLFW_KEY_L: params_.shading = !params_.shading; changed(); break;
      case GLFW_KEY_I: params_.preintegrated = !params_.preintegrated; changed(); break;
      case GLFW_KEY_A: apply_transfer_function("auto"); break;
      case GLFW_KEY_U: show_surface_ = !show_surface_; request_surface(); changed(); break;
      case GLFW_KEY_P: show_planes_ = !show_planes_; break;
      case GLFW_KEY_W: reset_window_level(); break;
      case GLFW_KEY_B:
        background_ = background_.x < 0.25f ? glm::vec3(0.5f) : background_.x < 0.75f ? glm::vec3(1.0f) : glm::vec3(0.0f);
        break;
      case GLFW_KEY_LEFT_BRACKET:
      case GLFW_KEY_RIGHT_BRACKET: {
        // Fewer or more slices by sqrt(2), as a sample distance.
        const double factor = k.key == GLFW_KEY_LEFT_BRACKET ? std::sqrt(2.0) : 1.0 / std::sqrt(2.0);
        const double d = params_.sample_distance > 0 ? params_.sample_distance : default_sample_distance(volume_);
        params_.slices = 0;
        params_.sample_distance = d * factor;
        sampling_ = 2;
        changed();
        break;
      }
      case GLFW_KEY_Q:
      case GLFW_KEY_ESCAPE: glfwSetWindowShouldClose(context_.window(), GLFW_TRUE); break;
      default: break;
    }
  }
}

void Viewer::handle_drops() {
  std::vector<std::string> drops;
  drops.swap(drops_);
  for (const std::string& path : drops) {
    try {
      if (path.ends_with(".json")) {
        if (!has_volume_) throw_usage(path, "a transfer function needs a volume; drop it once the volume is open");
        apply_transfer_function(path);
      } else if (loader_.busy()) {
        throw_usage(path, "still opening " + quote(loader_.path()) + "; drop it again when that is done");
      } else {
        start_loading(path, std::nullopt, {});
        message_ = "opening " + path;
        error_.clear();
      }
    } catch (const Error& e) {
      error_ = e.what();
      std::cerr << "lamina-viewer: " << e.what() << "\n";
    }
  }
}

}  // namespace lamina
