// lamina-viewer: a GLFW window with the 3D view, three orthogonal slice
// panels and Dear ImGui controls (layout.h), rendering on demand.
//
// The volume is re-rendered only when something it depends on changes
// (camera, mode, parameters, transfer function, panel size); other events
// redraw the interface around the last frame, and with nothing happening
// the viewer sleeps in glfwWaitEvents. While the camera or the transfer
// function is being dragged the budget below lowers the frame's quality,
// and it refines to full quality once the view rests.
//
// Big volumes (docs/large-volumes.md): the file is read, and its histogram,
// brick ranges and coarse level (paging/coarse_level.h) made, on a loading
// thread (volume_loader.h) while the window stays live and shows a progress
// bar. In slice3d the coarse level (a second Slice3dRenderer over the
// downsampled copy, same camera, box and transfer function) is drawn while
// the camera is dragged and while the full-resolution texture or pages are
// still uploading, a step of about kUploadBudgetMs a frame
// (Slice3dRenderer::upload_step); once the upload is done and the mouse is
// released the full-resolution frame replaces it.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lamina/common/error.h"
#include "glfw_context.h"
#include "lamina/interaction/interaction_budget.h"
#include "layout.h"
#include "panels.h"
#include "lamina/render/renderer.h"
#include "lamina/render/slice3d/renderer.h"
#include "lamina/render/surface_renderer.h"
#include "surface_worker.h"
#include "tf_editor.h"
#include "lamina/volume/histogram.h"
#include "lamina/volume/readers.h"
#include "volume_loader.h"

namespace lamina {

struct ViewerOptions {
  std::string volume_path;              // empty: the Marschner-Lobb phantom; "phantom:NAME" a phantom
  std::optional<RawParams> raw;
  ReadParams read;  // --array / --component of a VTK file, --series of a DICOM folder
  std::string tf;                       // --tf: file, FILE:NAME, preset or "auto"; empty: the volume's default
  PlacementParams placement;            // --opacity and --tf-absolute: how presets meet the volume
  RenderMode mode = RenderMode::slice3d;
  RenderParams render;
  CameraParams camera{.width = 720, .height = 720};   // width x height: the 3D view's size
  glm::vec3 background{0.0f};
  bool show_planes = true;              // the slice planes' outlines in the 3D view
  bool show_help = false;
  std::string screenshot;               // write the window here after `frames` frames, then exit
  int frames = 0;                       // > 0: render this many frames (volume included), then exit
  int coarse = 0;                       // the coarse level's factor: 0 by size, 1 none, 2, 4, 8 or 16
  bool show_coarse = false;             // scripted frames show the coarse level (tests its placement)
  double drag_degrees = 0;              // scripted frames orbit this much each under the budget (a drag)
  std::optional<double> iso;            // --iso: start with the isosurface at this data value shown
  glm::dvec3 iso_color = SurfaceStyle{}.color;
};

// The sample distance the default (2 per voxel) stands for (the [ ] keys and the sampling controls).
double default_sample_distance(const Volume& volume);

// The viewer's parts: viewer.cpp (the event loop, a frame, drawing the volume),
// viewer_input.cpp (mouse, keys, drops), viewer_controls.cpp (the ImGui panel,
// labels, help, progress), viewer_state.cpp (loading, mode, transfer function,
// camera resets).
class Viewer {
 public:
  explicit Viewer(const ViewerOptions& options);
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  // The event loop; returns the exit code.
  int run();

 private:
  enum class Drag { none, orbit, pan, crosshair, window_level };
  struct KeyPress {
    int key = 0;
    int mods = 0;
  };

  void frame(bool force_volume);
  void poll_loader();
  void start_loading(const std::string& path, const std::optional<RawParams>& raw, const ReadParams& read);
  void install_volume(LoadedVolume loaded);
  void open_first_renderer();
  bool busy() const {
    return loader_.busy() || refining_ || (has_volume_ && !budget_.final_shown()) || surface_pending();
  }
  void handle_input(const Layout& layout);
  void handle_keys();
  void handle_drops();
  void draw_controls(const Layout& layout);
  void draw_rendering_controls();
  void draw_slice_controls();
  void draw_transfer_function_controls();
  void draw_help(const Layout& layout);
  void draw_slice_labels(const Layout& layout);
  void draw_progress(const Layout& layout);
  void render_volume(const Rect& view, const FrameQuality& quality, bool moving);
  bool draws_coarse(const Camera& camera, const FrameQuality& quality, bool moving);
  bool fine_uploaded(const Camera& camera, double budget_ms);
  void draw_coarse(const Camera& camera, const RenderParams& params);
  void draw_fine(const Camera& camera, const RenderParams& params);
  void share_volume_with(VolumeRenderer& renderer);
  void compose(const Layout& layout);

  // The isosurface (viewer_surface.cpp): extracted on surface_worker_ as the
  // slider moves, drawn in slice3d and slice2d with the volume's rays ending at it.
  bool surface_pending() const;
  void request_surface();
  void poll_surface();
  bool draws_surface() const;
  void draw_surface_controls();
  void export_surface();

  void switch_mode(RenderMode mode);
  void reset_budget();
  void apply_transfer_function(const std::string& spec);
  void reset_camera();
  void reset_window_level();
  Camera view_camera(const Rect& view) const;
  std::string take_screenshot(const std::string& path, int width, int height);
  void changed() { volume_dirty_ = true; }

  static void on_key(struct GLFWwindow* window, int key, int scancode, int action, int mods);
  static void on_drop(struct GLFWwindow* window, int count, const char** paths);

  GlfwContext context_;
  std::unique_ptr<PanelPainter> painter_;
  bool imgui_ready_ = false;
  float framebuffer_scale_ = 1;

  VolumeLoader loader_;
  std::string initial_tf_;              // --tf, applied when the first volume arrives
  int coarse_request_ = 0;              // --coarse
  bool show_coarse_ = false;
  bool has_volume_ = false;

  Volume volume_;
  std::shared_ptr<const Volume> shared_volume() const;
  std::vector<BrickRange> ranges_;      // slice3d's brick ranges of volume_, found by the loader
  std::shared_ptr<const Volume> coarse_volume_;  // null: this volume has no coarse level
  std::vector<BrickRange> coarse_ranges_;
  int coarse_factor_ = 1;
  bool coarse_from_file_ = false;  // the coarse level is a level of the file's pyramid
  std::unique_ptr<Slice3dRenderer> coarse_renderer_;  // made on its first frame
  Histogram histogram_;
  TransferFunction tf_;
  std::string tf_source_;               // the preset, file, FILE:NAME or "auto" tf_ came from
  PlacementParams placement_;
  std::string collection_path_;         // the last preset file that held several presets, and their names
  std::vector<std::string> collection_names_;
  std::vector<double> boundaries_;      // of the auto classification, shown in the editor
  TfEditorState tf_editor_;
  std::string tf_path_ = "transfer_function.json";

  RenderMode mode_ = RenderMode::slice3d;
  std::unique_ptr<VolumeRenderer> renderer_;
  VolumeRenderer* shown_ = nullptr;     // the renderer (fine or coarse) whose frame the 3D view shows
  bool refining_ = false;               // slice3d's full-resolution upload for this view is not done
  double upload_fraction_ = 1;
  std::chrono::steady_clock::time_point refining_since_;
  RenderParams params_;
  int sampling_ = 0;                    // 0: 2 per voxel, 1: slice count, 2: sample distance
  CameraParams camera_;
  CameraParams initial_camera_;
  glm::dvec2 pan_{0.0};                 // world units along the camera's right and up
  glm::vec3 background_{0.0f};
  bool show_planes_ = true;
  bool show_help_ = false;

  glm::dvec3 crosshair_{0.5};           // texture coordinates of the slices' common point
  WindowLevel window_level_;

  Drag drag_ = Drag::none;
  int drag_panel_ = -1;
  bool volume_dirty_ = true;
  bool frame_valid_ = false;            // the renderer's texture holds a frame of the current view
  glm::ivec2 rendered_size_{0};         // the 3D view's size when it was last rendered
  FrameStats stats_;
  double frame_ms_ = 0;
  FrameQuality frame_quality_;          // the budget's quality of the shown frame
  glm::ivec2 shown_size_{0};            // its size (the 3D view's, or less: upsampled on screen)
  InteractionBudget budget_;            // each frame's quality, moving and at rest
  bool frame_coarse_ = false;

  std::vector<KeyPress> keys_;
  std::vector<std::string> drops_;
  std::string screenshot_request_;      // a path, set by the screenshot key
  std::string error_;                   // shown in red in the controls
  std::optional<Error> render_error_;   // why the last frame failed (a scripted run exits with it)
  std::string message_;

  SurfaceWorker surface_worker_;
  std::unique_ptr<SurfaceRenderer> surface_renderer_;  // made with the first mesh
  std::shared_ptr<const surface_mesh> surface_mesh_;   // the mesh drawn and exported
  SurfaceStyle surface_style_;          // isovalues: the slider's value
  bool show_surface_ = false;
  double surface_isovalue_ = 0;         // the isovalue surface_mesh_ was extracted at
  double extract_ms_ = 0;
  bool frame_has_surface_ = false;      // the shown frame is the volume over the surface
  std::string mesh_path_ = "isosurface.ply";

  std::string screenshot_path_;
  int frames_ = 0;
  double drag_degrees_ = 0;
};

}  // namespace lamina
