#include "viewer.h"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iostream>

#include "lamina/cli/commands.h"
#include "lamina/common/error.h"
#include "lamina/common/quote.h"
#include "lamina/common/timing.h"
#include "lamina/gl/resources.h"
#include "lamina/image/image.h"
#include "lamina/render/coarse_render.h"
#include "lamina/transfer/auto_classify.h"

namespace lamina {

namespace {

constexpr RenderMode kModes[] = {RenderMode::slice3d, RenderMode::slice2d, RenderMode::splat};
constexpr const char* kSliceNames[] = {"axial", "coronal", "sagittal"};
constexpr const char* kAxisNames = "xyz";
constexpr double kOrbitDegreesPerPixel = 0.4;
constexpr double kZoomPerWheelStep = 1.15;
// While dragging, without a coarse level: a quarter of the slices (four times the sample distance).
constexpr double kInteractiveFactor = 4;
// The full-resolution upload a frame takes, idle and while dragging (ms).
constexpr double kUploadBudgetMs = 40;
constexpr double kDragUploadBudgetMs = 10;
// Work that lasts longer than this shows a progress bar (s).
constexpr double kProgressAfterSeconds = 0.5;
// The slice panels hold a 3D texture of the volume up to this size, else of its coarse level.
constexpr int64_t kPanelTextureBytes = int64_t(256) << 20;

constexpr const char* kShortcuts[][2] = {
    {"left drag (3D)", "orbit"},
    {"middle drag, shift+left drag (3D)", "pan"},
    {"wheel (3D)", "zoom"},
    {"left click/drag (slice)", "move the crosshair"},
    {"right drag (slice)", "window (across) / level (up and down)"},
    {"wheel (slice)", "step the slice"},
    {"drop a file", "open a volume (.json: a transfer function)"},
    {"1 2 3", "mode: slice3d, slice2d, splat"},
    {"M", "maximum intensity projection"},
    {"L", "shading (lighting)"},
    {"I", "pre-integration"},
    {"[ ]", "fewer / more slices"},
    {"A", "auto classification"},
    {"P", "slice planes in the 3D view"},
    {"B", "background: black, grey, white"},
    {"R", "reset the camera"},
    {"W", "reset window/level"},
    {"S, F12", "screenshot (PNG, path printed)"},
    {"H, F1", "this help"},
    {"Q, Esc", "quit"},
};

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

WindowParams window_params(const ViewerOptions& options) {
  const glm::ivec2 size = window_size_for_view(options.camera.width, options.camera.height);
  std::string title = "lamina-viewer: ";
  title += options.volume_path.empty() ? "marschner-lobb phantom" : options.volume_path;
  return {size.x, size.y, title};
}

// The sample distance the default (2 per voxel) stands for, for the
// interactive quarter and for the [ ] keys.
double default_sample_distance(const Volume& volume) {
  const glm::dvec3 s = volume.spacing;
  return 0.5 * std::min({s.x, s.y, s.z});
}

LoadRequest load_request(const std::string& path, const std::optional<RawParams>& raw, const ReadParams& read,
                         int coarse_factor) {
  LoadRequest request;
  request.path = path;
  request.raw = raw;
  request.read = read;
  request.coarse_factor = coarse_factor;
  request.brick_size = Slice3dOptions{}.brick_size;  // make_renderer's slice3d
  return request;
}

bool panels_hold(const Volume& volume, const Capabilities& caps) {
  const bool fits = !glm::any(glm::greaterThan(volume.dims, glm::ivec3(caps.max_3d_texture_size)));
  return fits && volume.voxel_count() * int64_t(voxel_size(volume.type)) <= kPanelTextureBytes;
}

RenderParams interactive(RenderParams params, const Volume& volume) {
  if (params.slices > 0)
    params.slices = std::max<int64_t>(1, int64_t(double(params.slices) / kInteractiveFactor));
  else
    params.sample_distance =
        kInteractiveFactor * (params.sample_distance > 0 ? params.sample_distance : default_sample_distance(volume));
  return params;
}

}  // namespace

Viewer::Viewer(const ViewerOptions& options)
    : context_(window_params(options)),
      mode_(options.mode),
      params_(options.render),
      camera_(options.camera),
      initial_camera_(options.camera),
      background_(options.background),
      show_planes_(options.show_planes),
      show_help_(options.show_help),
      screenshot_path_(options.screenshot),
      frames_(options.frames) {
  GLFWwindow* window = context_.window();
  glfwSetWindowUserPointer(window, this);
  // Installed before ImGui's, which chain to them.
  glfwSetKeyCallback(window, &Viewer::on_key);
  glfwSetDropCallback(window, &Viewer::on_drop);
  glfwSwapInterval(1);
  painter_ = std::make_unique<PanelPainter>();

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  imgui_ready_ = true;

  sampling_ = params_.slices > 0 ? 1 : params_.sample_distance > 0 ? 2 : 0;
  placement_ = options.placement;
  initial_tf_ = options.tf;
  coarse_request_ = options.coarse;
  show_coarse_ = options.show_coarse;
  // The window is live meanwhile; a bad file ends the viewer when the load fails (poll_loader).
  start_loading(options.volume_path, options.raw, options.read);
}

// The mode asked for, else slice3d with the reason shown.
void Viewer::open_first_renderer() {
  switch_mode(mode_);
  if (!renderer_ && frames_ > 0) throw Error(ErrorKind::usage, error_);
  if (!renderer_) {
    // A mode this build does not have: say so in the window and show slice3d.
    const std::string why = error_;
    std::cerr << "lamina-viewer: " << why << "; showing slice3d\n";
    switch_mode(RenderMode::slice3d);
    if (!renderer_) throw_gl("lamina-viewer", why + "; " + error_);
    error_ = why;
  }
}

Viewer::~Viewer() {
  context_.make_current();
  coarse_renderer_.reset();
  renderer_.reset();
  painter_.reset();
  if (imgui_ready_) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
}

void Viewer::on_key(GLFWwindow* window, int key, int, int action, int mods) {
  auto* viewer = static_cast<Viewer*>(glfwGetWindowUserPointer(window));
  if (action == GLFW_PRESS || (action == GLFW_REPEAT && (key == GLFW_KEY_LEFT_BRACKET || key == GLFW_KEY_RIGHT_BRACKET)))
    viewer->keys_.push_back({key, mods});
}

void Viewer::on_drop(GLFWwindow* window, int count, const char** paths) {
  auto* viewer = static_cast<Viewer*>(glfwGetWindowUserPointer(window));
  for (int i = 0; i < count; ++i) viewer->drops_.emplace_back(paths[i]);
}

int Viewer::run() {
  GLFWwindow* window = context_.window();
  if (frames_ > 0) {
    // Scripted: as a user would see it, the volume loads and uploads first
    // (over the coarse level, where it has one); then every frame renders
    // the volume, and the last one is captured.
    while (!glfwWindowShouldClose(window) && (!has_volume_ || busy() || volume_dirty_)) {
      glfwWaitEventsTimeout(0.01);
      frame(false);
      glfwSwapBuffers(window);
    }
    for (int f = 0; f < frames_ && !glfwWindowShouldClose(window); ++f) {
      glfwPollEvents();
      frame(true);
      if (f + 1 == frames_ && !screenshot_path_.empty()) {
        int width = 0, height = 0;
        glfwGetFramebufferSize(window, &width, &height);
        const Layout layout = make_layout(width, height);
        if (layout.view.width != camera_.width || layout.view.height != camera_.height)
          throw_gl("lamina-viewer", "the window gives a " + std::to_string(layout.view.width) + "x" +
                                        std::to_string(layout.view.height) + " 3D view, not the " +
                                        std::to_string(camera_.width) + "x" + std::to_string(camera_.height) +
                                        " asked for (is the screen too small?)");
        std::cout << take_screenshot(screenshot_path_, width, height) << "\n";
      }
      glfwSwapBuffers(window);
    }
    if (render_error_) throw *render_error_;
    std::cout << "lamina-viewer: " << to_string(mode_) << ", " << stats_.slices << " slices, last frame "
              << frame_ms_ << " ms (" << context_.gl_renderer() << ")"
              << (frame_coarse_ ? ", coarse level 1/" + std::to_string(coarse_factor_) : std::string()) << "\n";
    return 0;
  }
  // Interactive: sleep until an event arrives, then draw a few frames so
  // ImGui's hover and activation states settle.
  int settle = 2;
  while (!glfwWindowShouldClose(window)) {
    if (settle == 0 && !volume_dirty_ && !busy()) {
      glfwWaitEvents();
      settle = 2;
    } else if (settle == 0 && !volume_dirty_ && !refining_) {
      glfwWaitEventsTimeout(0.05);  // loading: the progress bar moves
    } else {
      glfwPollEvents();
    }
    frame(false);
    if (!screenshot_request_.empty()) {
      int width = 0, height = 0;
      glfwGetFramebufferSize(window, &width, &height);
      try {
        std::cout << take_screenshot(screenshot_request_, width, height) << std::endl;
        message_ = "screenshot: " + screenshot_request_;
      } catch (const Error& e) {
        error_ = e.what();
      }
      screenshot_request_.clear();
    }
    glfwSwapBuffers(window);
    if (settle > 0) --settle;
  }
  return 0;
}

void Viewer::frame(bool force_volume) {
  context_.make_current();
  poll_loader();
  GLFWwindow* window = context_.window();
  int width = 0, height = 0, window_width = 0, window_height = 0;
  glfwGetFramebufferSize(window, &width, &height);
  glfwGetWindowSize(window, &window_width, &window_height);
  framebuffer_scale_ = window_width > 0 ? float(width) / float(window_width) : 1.0f;
  const Layout layout = make_layout(width, height);

  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  handle_drops();
  handle_keys();
  if (!has_volume_) {
    // The first volume is still loading: its progress alone.
    draw_progress(layout);
    ImGui::Render();
    compose(layout);
    return;
  }
  handle_input(layout);
  // The volume first, so the controls show this frame's figures; what the
  // controls change is drawn by the next frame, which follows at once.
  const bool has_view = layout.view.width > 0 && layout.view.height > 0;
  if (has_view && (layout.view.width != rendered_size_.x || layout.view.height != rendered_size_.y)) changed();
  const bool interactive = drag_ == Drag::orbit || drag_ == Drag::pan || tf_editor_.dragging();
  // Releasing the mouse brings the full-quality frame back.
  if (interactive != last_interactive_) changed();
  last_interactive_ = interactive;
  // Idle over the coarse level: upload on, and draw the full resolution once it is all there.
  if (refining_ && !volume_dirty_ && has_view && fine_uploaded(view_camera(layout.view), kUploadBudgetMs)) changed();
  if (!has_view) {
    // Minimised: nothing to render until the view comes back at some size.
    volume_dirty_ = frame_valid_ = false;
    rendered_size_ = glm::ivec2(0);
  } else if (volume_dirty_ || force_volume) {
    render_volume(layout.view, interactive);
  }
  draw_controls(layout);
  draw_slice_labels(layout);
  if (show_help_) draw_help(layout);
  draw_progress(layout);
  ImGui::Render();
  compose(layout);
}

void Viewer::render_volume(const Rect& view, bool interactive) {
  volume_dirty_ = false;
  frame_valid_ = false;
  rendered_size_ = {view.width, view.height};
  if (!renderer_) return;
  const Camera camera = view_camera(view);
  try {
    renderer_->set_transfer_function(tf_);
    const auto start = std::chrono::steady_clock::now();
    if (draws_coarse(camera, interactive))
      draw_coarse(camera);
    else
      draw_fine(camera, interactive);
    glFinish();
    frame_ms_ = milliseconds_since(start);
    frame_interactive_ = interactive;
    frame_valid_ = true;
    if (render_error_) error_.clear();
    render_error_.reset();
  } catch (const Error& e) {
    error_ = std::string(to_string(mode_)) + ": " + e.what();
    render_error_ = Error(e.kind, error_);
  }
}

// The coarse level stands in while dragging and until the full resolution is
// uploaded for this view (slice3d only; a categorical function's labels do not average).
bool Viewer::draws_coarse(const Camera& camera, bool interactive) {
  if (!coarse_volume_ || mode_ != RenderMode::slice3d || tf_.categorical) return false;
  if (show_coarse_) return true;
  if (!shown_) {
    // A new volume or mode: its coarse image first, then the upload (whose
    // texture allocation, one GL call, can take seconds on llvmpipe).
    refining_since_ = std::chrono::steady_clock::now();
    refining_ = true;
    upload_fraction_ = 0;
    return true;
  }
  const bool uploaded = fine_uploaded(camera, interactive ? kDragUploadBudgetMs : kUploadBudgetMs);
  return interactive || !uploaded;
}

// One upload step of the full resolution for `camera`; true when nothing is left.
bool Viewer::fine_uploaded(const Camera& camera, double budget_ms) {
  upload_fraction_ = renderer_->upload_step(camera, params_, budget_ms);
  const bool done = upload_fraction_ >= 1;
  if (!done && !refining_) refining_since_ = std::chrono::steady_clock::now();
  refining_ = !done;
  return done;
}

void Viewer::draw_coarse(const Camera& camera) {
  if (!coarse_renderer_) {
    coarse_renderer_ = std::make_unique<Slice3dRenderer>(context_);
    coarse_renderer_->share_volume(coarse_volume_, coarse_ranges_);
  }
  // The same camera (the boxes are equal), transfer function and sampling rule (render/coarse_render.h).
  coarse_renderer_->set_transfer_function(coarse_transfer_function(tf_, volume_));
  stats_ = coarse_renderer_->draw(camera, params_);
  shown_ = coarse_renderer_.get();
  frame_coarse_ = true;
}

void Viewer::draw_fine(const Camera& camera, bool interactive) {
  const bool quarter = interactive && !coarse_volume_;
  stats_ = renderer_->draw(camera, quarter ? lamina::interactive(params_, volume_) : params_);
  shown_ = renderer_.get();
  frame_coarse_ = false;
  refining_ = false;
}

void Viewer::draw_progress(const Layout& layout) {
  std::string what;
  double fraction = 0;
  if (loader_.busy()) {
    const LoadStatus status = loader_.status();
    if (status.seconds < kProgressAfterSeconds) return;
    what = status.phase + " " + (loader_.path().empty() ? std::string("phantom") : loader_.path());
    fraction = status.fraction;
  } else if (refining_) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - refining_since_).count() < kProgressAfterSeconds)
      return;
    what = "uploading the full resolution";
    fraction = upload_fraction_;
  } else {
    return;
  }
  const float s = framebuffer_scale_;
  const Rect& v = layout.view;
  const float width = float(std::max(v.width, 200)) / s;
  ImGui::SetNextWindowPos(ImVec2(float(v.x) / s, float(v.y + v.height) / s), ImGuiCond_Always, ImVec2(0, 1));
  ImGui::SetNextWindowSize(ImVec2(width, 0), ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.85f);
  ImGui::Begin("progress", nullptr,
               ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoResize);
  ImGui::TextUnformatted(what.c_str());
  char label[32];
  std::snprintf(label, sizeof label, "%.0f%%", 100 * fraction);
  ImGui::ProgressBar(float(fraction), ImVec2(-1, 0), label);
  ImGui::End();
}

void Viewer::compose(const Layout& layout) {
  int width = 0, height = 0;
  glfwGetFramebufferSize(context_.window(), &width, &height);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_SCISSOR_TEST);
  glViewport(0, 0, width, height);
  glClearColor(0.12f, 0.12f, 0.13f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  if (frame_valid_ && shown_ && layout.view.width > 0) {
    painter_->draw_image(shown_->color_texture(), layout.view, background_, height);
    if (show_planes_) painter_->draw_plane_outlines(volume_, view_camera(layout.view), crosshair_, layout.view, height);
  }
  for (size_t k = 0; k < 3 && has_volume_; ++k)
    if (layout.slices[k].width > 2)
      painter_->draw_slice(slice_geometry(kSliceAxes[k], layout.slices[k], volume_.extent()), layout.slices[k],
                           crosshair_, window_level_, height);
  glViewport(0, 0, width, height);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  check_gl("drawing the viewer window");
}

Camera Viewer::view_camera(const Rect& view) const {
  CameraParams params = camera_;
  params.width = view.width;
  params.height = view.height;
  Camera camera = make_volume_camera(volume_, params);
  const glm::dvec3 shift = pan_.x * camera.right + pan_.y * camera.up;
  camera.center += shift;
  camera.eye += shift;
  return camera;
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
      case GLFW_KEY_M: params_.mip = !params_.mip; changed(); break;
      case GLFW_KEY_L: params_.shading = !params_.shading; changed(); break;
      case GLFW_KEY_I: params_.preintegrated = !params_.preintegrated; changed(); break;
      case GLFW_KEY_A: apply_transfer_function("auto"); break;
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

// The renderer's view of volume_, not a copy: the viewer outlives its
// renderer and shares every newly loaded volume with it at once.
std::shared_ptr<const Volume> Viewer::shared_volume() const {
  return std::shared_ptr<const Volume>(std::shared_ptr<const void>(), &volume_);
}

void Viewer::start_loading(const std::string& path, const std::optional<RawParams>& raw, const ReadParams& read) {
  loader_.start(load_request(path, raw, read, coarse_request_));
}

// A finished load becomes the volume shown; a failed one is fatal for the
// volume named on the command line (one line, as `lamina` does) and shown
// in the window for a dropped one.
void Viewer::poll_loader() {
  if (!loader_.busy()) return;
  std::optional<LoadedVolume> loaded;
  try {
    loaded = loader_.take();
  } catch (const std::exception& e) {
    if (!has_volume_) throw;
    error_ = e.what();
    std::cerr << "lamina-viewer: " << e.what() << "\n";
    return;
  }
  if (!loaded) return;
  const bool dropped = has_volume_;
  const std::string path = loader_.path();
  install_volume(std::move(*loaded));
  glfwSetWindowTitle(context_.window(), ("lamina-viewer: " + (path.empty() ? "marschner-lobb phantom" : path)).c_str());
  if (dropped) message_ = "opened " + path;
}

void Viewer::install_volume(LoadedVolume loaded) {
  const bool first = !has_volume_;
  context_.make_current();
  // Before anything changes: a volume the panels cannot hold leaves the old one shown.
  const bool fine_panels = panels_hold(loaded.volume, context_.capabilities()) || !loaded.coarse;
  painter_->set_volume(fine_panels ? loaded.volume : *loaded.coarse, context_.capabilities());
  coarse_renderer_.reset();
  shown_ = nullptr;
  frame_valid_ = false;
  refining_ = false;
  volume_ = std::move(loaded.volume);
  histogram_ = std::move(loaded.histogram);
  ranges_ = std::move(loaded.ranges);
  coarse_volume_ = loaded.coarse ? std::make_shared<const Volume>(std::move(*loaded.coarse)) : nullptr;
  coarse_ranges_ = std::move(loaded.coarse_ranges);
  coarse_factor_ = loaded.coarse_factor;
  has_volume_ = true;
  if (renderer_) {
    try {
      share_volume_with(*renderer_);
    } catch (const Error& e) {
      error_ = std::string(to_string(mode_)) + ": " + e.what();
      renderer_.reset();
    }
  }
  if (first) {
    apply_transfer_function(initial_tf_);
  } else {
    // The same preset or file again, the volume's default after an edit or a failure.
    try {
      apply_transfer_function(tf_source_ == "edited" ? "" : tf_source_);
    } catch (const Error& e) {
      error_ = e.what();
      apply_transfer_function("");
    }
  }
  crosshair_ = glm::dvec3(0.5);
  reset_window_level();
  reset_camera();
  if (first) open_first_renderer();
}

// With the brick ranges the loader found.
void Viewer::share_volume_with(VolumeRenderer& renderer) { renderer.share_volume(shared_volume(), ranges_); }

void Viewer::switch_mode(RenderMode mode) {
  context_.make_current();
  try {
    auto renderer = make_renderer(mode, context_);
    share_volume_with(*renderer);
    shown_ = nullptr;
    frame_valid_ = false;
    refining_ = false;
    renderer_ = std::move(renderer);
    mode_ = mode;
    error_.clear();
    changed();
  } catch (const Error& e) {
    error_ = std::string(to_string(mode)) + ": " + e.what();
  }
}

// Throws the reader's error for a bad file; the caller shows it.
void Viewer::apply_transfer_function(const std::string& spec) {
  boundaries_.clear();
  if (spec == "auto") {
    Classification c = classify_automatically(histogram_);
    tf_ = std::move(c.transfer_function);
    tf_.name = "auto";
    boundaries_ = std::move(c.boundaries);
  } else if (spec.ends_with(".json") && !spec.empty()) {
    // A preset file of several presets (ParaView's own list): the first, and
    // the names to choose from in the panel.
    const std::vector<TransferFunction> presets = load_preset_collection(spec);
    if (presets.size() > 1) {
      collection_path_ = spec;
      collection_names_.clear();
      for (const TransferFunction& p : presets) collection_names_.push_back(p.name);
      tf_ = place_on_volume(presets.front(), volume_, placement_);
      tf_source_ = spec + ":" + presets.front().name;
      tf_editor_ = {};
      changed();
      return;
    }
    tf_ = place_on_volume(presets.front(), volume_, placement_);
  } else {
    tf_ = resolve_transfer_function(spec, volume_, placement_);
  }
  tf_source_ = spec;
  tf_editor_ = {};
  changed();
}

void Viewer::reset_camera() {
  camera_.azimuth = initial_camera_.azimuth;
  camera_.elevation = initial_camera_.elevation;
  camera_.zoom = initial_camera_.zoom;
  camera_.perspective = initial_camera_.perspective;
  pan_ = glm::dvec2(0.0);
  changed();
}

void Viewer::reset_window_level() {
  const ValueRange r = data_range(volume_);
  // A constant volume gets a unit window, which shows it mid-grey.
  window_level_.window = r.width() > 0 ? r.width() : 1.0;
  window_level_.level = 0.5 * (r.min + r.max);
}

std::string Viewer::take_screenshot(const std::string& path, int width, int height) {
  std::vector<unsigned char> bytes(size_t(width) * size_t(height) * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, bytes.data());
  check_gl("reading the window back");
  // GL's rows run from the bottom; the image's from the top. Alpha is 1:
  // the window is opaque whatever ImGui left in the alpha channel.
  Image image(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const unsigned char* p = &bytes[(size_t(height - 1 - y) * size_t(width) + size_t(x)) * 4];
      image.at(x, y) = glm::vec4(p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f, 1.0f);
    }
  write_png(path, image, glm::vec3(0.0f));
  return path;
}

void Viewer::draw_controls(const Layout& layout) {
  const float s = framebuffer_scale_;
  ImGui::SetNextWindowPos(ImVec2(float(layout.controls.x) / s, 0), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(float(layout.controls.width) / s, float(layout.controls.height) / s),
                           ImGuiCond_Always);
  ImGui::Begin("lamina", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  ImGui::PushItemWidth(-110);

  ImGui::TextWrapped("%s", volume_.source.c_str());
  ImGui::Text("%d x %d x %d %s, values %.6g .. %.6g", volume_.dims.x, volume_.dims.y, volume_.dims.z,
              std::string(to_string(volume_.type)).c_str(), data_range(volume_).min, data_range(volume_).max);
  if (coarse_volume_)
    ImGui::TextDisabled("coarse level 1/%d: %d x %d x %d (dragging, uploading)", coarse_factor_, coarse_volume_->dims.x,
                        coarse_volume_->dims.y, coarse_volume_->dims.z);
  if (!error_.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.4f, 0.35f, 1.0f));
    ImGui::TextWrapped("%s", error_.c_str());
    ImGui::PopStyleColor();
  }
  if (!message_.empty()) ImGui::TextDisabled("%s", message_.c_str());

  draw_rendering_controls();
  draw_slice_controls();
  draw_transfer_function_controls();
  ImGui::TextDisabled("H or F1: keyboard and mouse help");
  ImGui::PopItemWidth();
  ImGui::End();
}

void Viewer::draw_rendering_controls() {
  if (ImGui::CollapsingHeader("Rendering", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (ImGui::BeginCombo("mode", std::string(to_string(mode_)).c_str())) {
      for (RenderMode m : kModes)
        if (ImGui::Selectable(std::string(to_string(m)).c_str(), m == mode_) && m != mode_) switch_mode(m);
      ImGui::EndCombo();
    }
    if (ImGui::Checkbox("MIP", &params_.mip)) changed();
    ImGui::SameLine();
    if (ImGui::Checkbox("shading", &params_.shading)) changed();
    ImGui::SameLine();
    if (ImGui::Checkbox("pre-integration", &params_.preintegrated)) changed();
    bool sampling_changed = ImGui::RadioButton("2 per voxel", &sampling_, 0);
    ImGui::SameLine();
    sampling_changed |= ImGui::RadioButton("slices", &sampling_, 1);
    ImGui::SameLine();
    sampling_changed |= ImGui::RadioButton("distance", &sampling_, 2);
    if (sampling_changed) {
      params_.slices = 0;
      params_.sample_distance = 0;
      if (sampling_ == 1) params_.slices = stats_.slices > 0 ? stats_.slices : 256;
      if (sampling_ == 2) params_.sample_distance = default_sample_distance(volume_);
      changed();
    }
    if (sampling_ == 1) {
      int slices = int(params_.slices);
      if (ImGui::SliderInt("slice count", &slices, 4, 2048, "%d", ImGuiSliderFlags_Logarithmic)) {
        params_.slices = slices;
        changed();
      }
    } else if (sampling_ == 2) {
      float d = float(params_.sample_distance);
      const float d0 = float(default_sample_distance(volume_));
      if (ImGui::SliderFloat("sample distance", &d, d0 / 8, d0 * 16, "%.4g", ImGuiSliderFlags_Logarithmic)) {
        params_.sample_distance = std::max(double(d), 1e-6);
        changed();
      }
    }
    ImGui::ColorEdit3("background", &background_.x, ImGuiColorEditFlags_NoInputs);
    ImGui::SameLine();
    ImGui::Checkbox("slice planes in 3D", &show_planes_);
    float view[3] = {float(camera_.azimuth), float(camera_.elevation), float(camera_.zoom)};
    if (ImGui::DragFloat3("azim elev zoom", view, 0.2f, 0, 0, "%.4g")) {
      camera_.azimuth = view[0];
      camera_.elevation = std::clamp(double(view[1]), -90.0, 90.0);
      camera_.zoom = std::clamp(double(view[2]), 0.05, 50.0);
      changed();
    }
    if (ImGui::Checkbox("perspective", &camera_.perspective)) changed();
    ImGui::SameLine();
    if (ImGui::Button("reset camera")) reset_camera();

    const int64_t samples = stats_.samples + stats_.samples_skipped;
    const std::string level = frame_coarse_ ? " (coarse level 1/" + std::to_string(coarse_factor_) + ")"
                              : frame_interactive_ && !coarse_volume_ ? " (dragging: 1/4)"
                                                                      : "";
    ImGui::Text("frame %.1f ms, %lld slices, d %.4g%s", frame_ms_, static_cast<long long>(stats_.slices),
                stats_.sample_distance, level.c_str());
    if (ImGui::Checkbox("count samples (slower)", &params_.count_samples)) changed();
    if (samples > 0)
      ImGui::Text("skipped %.1f%% of %lld samples", 100.0 * double(stats_.samples_skipped) / double(samples),
                  static_cast<long long>(samples));
    else
      ImGui::TextDisabled("skipped: %s", params_.count_samples ? "not counted by this mode" : "not counted");
    ImGui::TextDisabled("%s", context_.gl_renderer().c_str());
  }
}

void Viewer::draw_slice_controls() {
  if (ImGui::CollapsingHeader("Slices", ImGuiTreeNodeFlags_DefaultOpen)) {
    const ValueRange r = data_range(volume_);
    const float speed = float(std::max(r.width(), 1e-9) / 500);
    float window = float(window_level_.window), level = float(window_level_.level);
    if (ImGui::DragFloat("window", &window, speed, float(r.width() * 1e-4), float(2 * r.width()), "%.5g"))
      window_level_.window = std::max(double(window), r.width() * 1e-4);
    if (ImGui::DragFloat("level", &level, speed, float(r.min - r.width()), float(r.max + r.width()), "%.5g"))
      window_level_.level = level;
    ImGui::SameLine();
    if (ImGui::Button("reset")) reset_window_level();
    const glm::ivec3 voxel = glm::clamp(glm::ivec3(crosshair_ * glm::dvec3(volume_.dims)), glm::ivec3(0),
                                        volume_.dims - 1);
    ImGui::Text("crosshair voxel %d, %d, %d: value %.6g", voxel.x, voxel.y, voxel.z,
                data_value(volume_, voxel.x, voxel.y, voxel.z));
  }
}

void Viewer::draw_transfer_function_controls() {
  if (ImGui::CollapsingHeader("Transfer function", ImGuiTreeNodeFlags_DefaultOpen)) {
    const std::string shown = tf_source_.empty() ? tf_.name : tf_source_;
    if (ImGui::BeginCombo("preset", shown.c_str())) {
      std::vector<std::string> names = preset_names();
      names.push_back("auto");
      for (const std::string& name : names)
        if (ImGui::Selectable(name.c_str(), name == tf_source_)) apply_transfer_function(name);
      ImGui::EndCombo();
    }
    if (!collection_names_.empty()) {
      // One preset of the last multi-preset file, by name (as --tf FILE:NAME).
      const std::string prefix = collection_path_ + ":";
      const std::string current = tf_source_.starts_with(prefix) ? tf_source_.substr(prefix.size()) : "";
      if (ImGui::BeginCombo("in file", current.c_str())) {
        for (const std::string& name : collection_names_) {
          if (ImGui::Selectable(name.c_str(), name == current)) {
            try {
              apply_transfer_function(prefix + name);
            } catch (const Error& e) {
              error_ = e.what();
            }
          }
        }
        ImGui::EndCombo();
      }
    }
    if (tf_.categorical) ImGui::TextDisabled("categorical: %d labels, each voxel's own", int(tf_.labels.size()));
    TfEditorParams editor;
    editor.width = std::max(100.0f, ImGui::GetContentRegionAvail().x);
    editor.boundaries = boundaries_;
    if (edit_transfer_function(tf_, histogram_, tf_editor_, editor)) {
      tf_source_ = "edited";
      changed();
    }
    ImGui::TextDisabled("click: add, drag: move, right-click: remove");
    ImGui::InputText("file", &tf_path_);
    if (ImGui::Button("save")) {
      try {
        save_transfer_function(tf_path_, tf_);
        message_ = "saved " + tf_path_;
      } catch (const Error& e) {
        error_ = e.what();
      }
    }
    ImGui::SameLine();
    if (ImGui::Button("load")) {
      try {
        apply_transfer_function(tf_path_);
        message_ = "loaded " + tf_path_;
      } catch (const Error& e) {
        error_ = e.what();
      }
    }
    ImGui::SameLine();
    ImGui::TextDisabled("ParaView preset JSON (FILE:NAME picks one of several)");
  }
}

void Viewer::draw_slice_labels(const Layout& layout) {
  if (!has_volume_) return;
  ImDrawList* draw = ImGui::GetBackgroundDrawList();
  const float s = framebuffer_scale_;
  for (size_t k = 0; k < 3; ++k) {
    const Rect& r = layout.slices[k];
    if (r.width < 40) continue;
    const int axis = int(kSliceAxes[k]);
    const int index = std::clamp(int(crosshair_[axis] * volume_.dims[axis]), 0, volume_.dims[axis] - 1);
    char text[64];
    std::snprintf(text, sizeof text, "%s %c %d/%d", kSliceNames[k], kAxisNames[axis], index + 1, volume_.dims[axis]);
    const glm::vec3 c = kAxisColors[size_t(axis)];
    const ImVec2 at(float(r.x + 5) / s, float(r.y + 3) / s), size = ImGui::CalcTextSize(text);
    draw->AddRectFilled(ImVec2(at.x - 2, at.y - 1), ImVec2(at.x + size.x + 2, at.y + size.y + 1), IM_COL32(0, 0, 0, 170));
    draw->AddText(at, ImGui::ColorConvertFloat4ToU32(ImVec4(c.x, c.y, c.z, 1)), text);
  }
}

void Viewer::draw_help(const Layout& layout) {
  const float s = framebuffer_scale_;
  ImGui::SetNextWindowPos(ImVec2(float(layout.view.x + 12) / s, float(layout.view.y + 12) / s), ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.85f);
  ImGui::Begin("help", nullptr,
               ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoTitleBar |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing);
  ImGui::Text("lamina-viewer: keyboard and mouse");
  ImGui::Separator();
  if (ImGui::BeginTable("shortcuts", 2)) {
    for (const auto& [keys, what] : kShortcuts) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "%s", keys);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(what);
    }
    ImGui::EndTable();
  }
  ImGui::End();
}

}  // namespace lamina
