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
#include "lamina/paging/coarse_level.h"
#include "lamina/render/coarse_render.h"
#include "lamina/render/frame_quality.h"

namespace lamina {

namespace {

// The full-resolution upload a frame takes, idle and while dragging (ms).
constexpr double kUploadBudgetMs = 40;
constexpr double kDragUploadBudgetMs = 10;

WindowParams window_params(const ViewerOptions& options) {
  const glm::ivec2 size = window_size_for_view(options.camera.width, options.camera.height);
  std::string title = "lamina-viewer: ";
  title += options.volume_path.empty() ? "marschner-lobb phantom" : options.volume_path;
  return {size.x, size.y, title};
}

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

// The sample distance the default (2 per voxel) stands for, for the [ ] keys.
double default_sample_distance(const Volume& volume) {
  const glm::dvec3 s = volume.spacing;
  return 0.5 * std::min({s.x, s.y, s.z});
}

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
      frames_(options.frames),
      drag_degrees_(options.drag_degrees) {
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
  surface_style_.isovalues = {options.iso.value_or(0.0)};
  surface_style_.color = options.iso_color;
  show_surface_ = options.iso.has_value();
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
  surface_renderer_.reset();
  coarse_renderer_.reset();
  renderer_.reset();
  painter_.reset();
  if (imgui_ready_) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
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
    std::vector<double> drag_ms;
    for (int f = 0; f < frames_ && !glfwWindowShouldClose(window); ++f) {
      glfwPollEvents();
      if (drag_degrees_ != 0) {
        // A drag: the camera moves every frame and the budget picks the quality.
        camera_.azimuth += drag_degrees_;
        changed();
        frame(false);
        drag_ms.push_back(frame_ms_);
      } else {
        frame(true);
      }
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
    if (!drag_ms.empty()) {
      const TimeSummary t = summarize_times(drag_ms);
      std::cout << "lamina-viewer: drag of " << drag_ms.size() << " frames: median " << t.median << " ms, max "
                << t.max << " ms (budget " << budget_.params().budget_ms << " ms); last frame image 1/"
                << frame_quality_.image_divisor << ", samples 1/" << frame_quality_.sample_factor << "\n";
    }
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
  poll_surface();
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
  const double now = now_ms();
  // Idle over the coarse level: upload on, and draw the full resolution once it is all there.
  if (refining_ && !volume_dirty_ && has_view && !budget_.moving(now) &&
      fine_uploaded(view_camera(layout.view), kUploadBudgetMs))
    changed();
  if (volume_dirty_) budget_.changed(now, double(layout.view.width) * double(layout.view.height));
  volume_dirty_ = false;
  if (!has_view) {
    // Minimised: nothing to render until the view comes back at some size.
    frame_valid_ = false;
    rendered_size_ = glm::ivec2(0);
  } else if (force_volume) {
    render_volume(layout.view, budget_.ladder().front(), false);
  } else if (const std::optional<FrameQuality> quality = budget_.next_frame(now)) {
    // The interaction budget (interaction/interaction_budget.h): a moving
    // view within budget, then refinement at rest.
    render_volume(layout.view, *quality, budget_.moving(now));
  }
  draw_controls(layout);
  draw_slice_labels(layout);
  if (show_help_) draw_help(layout);
  draw_progress(layout);
  ImGui::Render();
  compose(layout);
}

void Viewer::render_volume(const Rect& view, const FrameQuality& quality, bool moving) {
  frame_valid_ = false;
  rendered_size_ = {view.width, view.height};
  if (!renderer_) return;
  const Camera full_camera = view_camera(view);
  const Camera camera = reduced_camera(full_camera, quality);
  try {
    renderer_->set_transfer_function(tf_);
    const auto start = std::chrono::steady_clock::now();
    RenderParams params = reduced_sampling(params_, volume_, quality.sample_factor);
    // The surface first, where the volume's rays then end; the volume over it.
    frame_has_surface_ = draws_surface();
    if (frame_has_surface_) {
      surface_renderer_->draw(camera, surface_style_, params.shading_params);
      params.ray_end_texture = surface_renderer_->ray_end_texture();
    }
    if (draws_coarse(full_camera, quality, moving))
      draw_coarse(camera, params);
    else
      draw_fine(camera, params);
    if (frame_has_surface_) surface_renderer_->composite(shown_->color_texture());
    glFinish();
    frame_ms_ = milliseconds_since(start);
    // Costs are learnt per level actually drawn (the coarse level also stands in during the upload).
    FrameQuality drawn = quality;
    drawn.coarse = frame_coarse_;
    budget_.frame_done(drawn, frame_ms_);
    frame_quality_ = quality;
    shown_size_ = {camera.width, camera.height};
    frame_valid_ = true;
    if (render_error_) error_.clear();
    render_error_.reset();
  } catch (const Error& e) {
    error_ = std::string(to_string(mode_)) + ": " + e.what();
    render_error_ = Error(e.kind, error_);
  }
}

// The coarse level stands in for the budget's coarse rungs and until the full
// resolution is uploaded for this view (slice3d only; a categorical
// function's labels do not average).
bool Viewer::draws_coarse(const Camera& camera, const FrameQuality& quality, bool moving) {
  if (!coarse_volume_ || mode_ != RenderMode::slice3d || tf_.categorical) return false;
  if (show_coarse_) return true;
  // A far view draws the file's lower level: the full resolution is neither read nor drawn.
  if (coarse_from_file_ && far_view_draws_level(camera, *coarse_volume_)) return true;
  if (!shown_) {
    // A new volume or mode: its coarse image first, then the upload (whose
    // texture allocation, one GL call, can take seconds on llvmpipe).
    refining_since_ = std::chrono::steady_clock::now();
    refining_ = true;
    upload_fraction_ = 0;
    return true;
  }
  const bool uploaded = fine_uploaded(camera, moving ? kDragUploadBudgetMs : kUploadBudgetMs);
  return quality.coarse || !uploaded;
}

// One upload step of the full resolution for `camera`; true when nothing is left.
bool Viewer::fine_uploaded(const Camera& camera, double budget_ms) {
  upload_fraction_ = renderer_->upload_step(camera, params_, budget_ms);
  const bool done = upload_fraction_ >= 1;
  if (!done && !refining_) refining_since_ = std::chrono::steady_clock::now();
  refining_ = !done;
  return done;
}

void Viewer::draw_coarse(const Camera& camera, const RenderParams& params) {
  if (!coarse_renderer_) {
    coarse_renderer_ = std::make_unique<Slice3dRenderer>(context_);
    coarse_renderer_->share_volume(coarse_volume_, coarse_ranges_);
  }
  // The same camera (the boxes are equal), transfer function and sampling rule (render/coarse_render.h).
  coarse_renderer_->set_transfer_function(coarse_transfer_function(tf_, volume_));
  stats_ = coarse_renderer_->draw(camera, params);
  shown_ = coarse_renderer_.get();
  frame_coarse_ = true;
}

void Viewer::draw_fine(const Camera& camera, const RenderParams& params) {
  stats_ = renderer_->draw(camera, params);
  shown_ = renderer_.get();
  frame_coarse_ = false;
  refining_ = false;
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
    const GLuint image = frame_has_surface_ ? surface_renderer_->color_texture() : shown_->color_texture();
    painter_->draw_image(image, shown_size_, layout.view, background_, height);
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

}  // namespace lamina
