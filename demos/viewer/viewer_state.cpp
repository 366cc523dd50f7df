// lamina-viewer's state changes: a volume loaded and installed, the mode
// switched, a transfer function applied, the camera and window/level reset.
#include "viewer.h"

#include <GLFW/glfw3.h>

#include <iostream>

#include "lamina/transfer/auto_classify.h"

namespace lamina {

namespace {

// The slice panels hold a 3D texture of the volume up to this size, else of its coarse level.
constexpr int64_t kPanelTextureBytes = int64_t(256) << 20;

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

}  // namespace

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
  // The worker lets go of the old volume before it is replaced.
  surface_worker_.set_volume(nullptr);
  surface_renderer_.reset();  // its gradients are the old volume's
  surface_mesh_.reset();
  frame_has_surface_ = false;
  volume_ = std::move(loaded.volume);
  histogram_ = std::move(loaded.histogram);
  ranges_ = std::move(loaded.ranges);
  coarse_volume_ = loaded.coarse ? std::make_shared<const Volume>(std::move(*loaded.coarse)) : nullptr;
  coarse_ranges_ = std::move(loaded.coarse_ranges);
  coarse_factor_ = loaded.coarse_factor;
  coarse_from_file_ = loaded.coarse_file_level > 0;
  has_volume_ = true;
  reset_budget();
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
  surface_worker_.set_volume(shared_volume());
  // An isovalue outside the new volume's data moves to the middle of its range.
  const ValueRange range = data_range(volume_);
  if (!(surface_style_.isovalues[0] > range.min && surface_style_.isovalues[0] <= range.max))
    surface_style_.isovalues[0] = 0.5 * (range.min + range.max);
  request_surface();
  crosshair_ = glm::dvec3(0.5);
  reset_window_level();
  reset_camera();
  if (first) open_first_renderer();
}

// With the brick ranges the loader found.
void Viewer::share_volume_with(VolumeRenderer& renderer) { renderer.share_volume(shared_volume(), ranges_); }

// A new volume or mode costs anew; slice3d's coarse level gives the budget its coarse rungs.
void Viewer::reset_budget() {
  InteractionParams params;
  if (coarse_volume_ && mode_ == RenderMode::slice3d) params.coarse_factor = coarse_factor_;
  budget_ = InteractionBudget(params);
}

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
    reset_budget();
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

}  // namespace lamina
