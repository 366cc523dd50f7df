#include "lamina/render/render_session.h"

#include <chrono>
#include <cmath>
#include <mutex>

#include "lamina/common/error.h"
#include "lamina/paging/budget.h"
#include "lamina/paging/page_fill.h"
#include "lamina/render/page_pool.h"
#include "lamina/render/shear_warp_renderer.h"
#include "lamina/render/surface_renderer.h"
#include "lamina/reference/reference.h"

namespace lamina {

namespace {

// glad's function pointers are process-wide, so two contexts must not draw at once.
std::mutex& gl_mutex() {
  static std::mutex mutex;
  return mutex;
}

// A frame with NaN or Inf is a renderer failure, never an image to show.
void check_finite(const Frame& frame) {
  if (has_non_finite(frame.image)) throw_gl(std::string(to_string(frame.mode)), "the rendered image contains NaN or Inf");
}

// A renderer of `volume`; slice3d fills its pages from the caller's voxels
// and finds the brick ranges with progress.
std::unique_ptr<VolumeRenderer> make_shared_renderer(RenderMode mode, Context& context,
                                                     const std::shared_ptr<const Volume>& volume,
                                                     const ProgressFn& progress) {
  auto renderer = make_renderer(mode, context);
  if (progress)
    renderer->share_volume_with_progress(volume, progress);
  else
    renderer->share_volume(volume);
  return renderer;
}

// The upload in steps, so the first frame's upload is heard as it goes.
void upload_with_progress(VolumeRenderer& renderer, const Camera& camera, const FrameParams& params) {
  constexpr int64_t kUnits = 1000;
  ProgressCounter counter(params.progress, "uploading", kUnits);
  counter.start();
  // Every step uploads something until the fraction is 1; one that does not ends the loop (draw() finishes).
  int64_t done = 0;
  for (double last = -1, fraction = 0; fraction < 1 && fraction > last;) {
    last = fraction;
    fraction = renderer.upload_step(camera, params.render, 100.0);
    const int64_t now = std::min(kUnits, int64_t(std::floor(fraction * kUnits)));
    if (now > done) counter.add(now - done);
    done = std::max(done, now);
  }
}

// Runs `draw_one` `frames` times (each a whole frame, GL finished), and
// summarises the frames' wall times.
template <class DrawOne>
TimeSummary time_frames(int frames, DrawOne draw_one) {
  std::vector<double> ms;
  for (int f = 0; f < frames; ++f) {
    const auto start = std::chrono::steady_clock::now();
    draw_one();
    ms.push_back(milliseconds_since(start));
  }
  return summarize_times(std::move(ms));
}

}  // namespace

void check_frame_params(const FrameParams& p) {
  const CameraParams& c = p.camera;
  if (c.width < 1 || c.width > 16384) throw_usage("width", "expected 1..16384, got " + std::to_string(c.width));
  if (c.height < 1 || c.height > 16384)
    throw_usage("height", "expected 1..16384, got " + std::to_string(c.height));
  if (!(c.zoom > 0) || !std::isfinite(c.zoom)) throw_usage("zoom", "must be finite and > 0");
  if (!std::isfinite(c.azimuth) || !std::isfinite(c.elevation))
    throw_usage("azimuth", "azimuth and elevation must be finite");
  if (p.frames < 1) throw_usage("frames", "must be >= 1");
  check_render_params(p.mode, p.render);
  if (p.surface.drawn() && p.mode != RenderMode::slice3d && p.mode != RenderMode::slice2d &&
      p.mode != RenderMode::reference)
    throw_usage("--iso", "is not available in " + std::string(to_string(p.mode)) +
                             " mode (slice3d, slice2d and reference draw isosurfaces)");
  if (p.surface.drawn() && p.render.mip) throw_usage("--iso", "cannot be combined with --mip");
}

void check_frame_params(const FrameParams& p, const Volume& volume) {
  check_frame_params(p);
  check_surface_style(p.surface, volume);
  if (p.surface.drawn()) require_voxels_in_memory(volume, "--iso");
}

Frame render_reference_frame(const Volume& volume, const TransferFunction& tf, const FrameParams& params) {
  check_frame_params(params, volume);
  require_voxels_in_memory(volume, "mode reference");
  const Camera camera = make_volume_camera(volume, params.camera);
  ReferenceParams ref;
  ref.shading = params.render.shading;
  ref.shading_params = params.render.shading_params;
  ref.mip = params.render.mip;
  ref.step = params.render.sample_distance;
  ref.ray_end = params.ray_end;
  ref.surface = params.surface;
  Frame frame;
  frame.mode = RenderMode::reference;
  frame.frame_ms = time_frames(params.frames, [&] { frame.image = render_reference(volume, tf, camera, ref); });
  frame.stats.sample_distance = ref.step > 0 ? ref.step : reference_step(volume, tf);
  check_finite(frame);
  return frame;
}

Frame render_shear_warp_frame(const std::shared_ptr<const Volume>& volume, const TransferFunction& tf,
                              const FrameParams& params) {
  if (!volume) throw_usage("volume", "no volume given");
  check_frame_params(params);
  require_voxels_in_memory(*volume, "mode shear-warp");
  check_host_memory(host_memory_needs(RenderMode::shear_warp, *volume, params.render, false, 0));
  const Camera camera = make_volume_camera(*volume, params.camera);
  ShearWarp renderer;
  renderer.set_volume(volume);
  renderer.set_transfer_function(tf);
  const ShearWarpParams sp = shear_warp_params(params.render);
  Frame frame;
  frame.mode = RenderMode::shear_warp;
  frame.frame_ms = time_frames(params.frames, [&] { renderer.render(camera, sp, frame.image); });
  frame.stats = frame_stats(renderer.stats());
  check_finite(frame);
  return frame;
}

RenderSession::RenderSession(std::optional<Backend> backend, const GlPaths& paths) {
  std::lock_guard lock(gl_mutex());
  context_ = create_offscreen_context(backend);
  context_->set_paths(paths);
  context_->release_current();
}

RenderSession::~RenderSession() {
  std::lock_guard lock(gl_mutex());
  held_.clear();  // the renderers delete their GL objects with the context still alive
  context_.reset();
}

size_t RenderSession::volumes_held() const {
  std::lock_guard lock(gl_mutex());
  return held_.size();
}

void RenderSession::release_volumes() {
  std::lock_guard lock(gl_mutex());
  held_.clear();
  context_->release_current();
}

void RenderSession::drop_expired() {
  // A volume is gone once the only references left are the renderers' own.
  for (auto it = held_.begin(); it != held_.end();) {
    long renderer_references = 0;
    for (const auto& [mode, renderer] : it->second.renderers) renderer_references += renderer->holds_shared_volume();
    it = it->second.volume.use_count() <= renderer_references ? held_.erase(it) : std::next(it);
  }
}

Frame RenderSession::render(const std::shared_ptr<const Volume>& volume, const TransferFunction& tf,
                            const FrameParams& params) {
  if (!volume) throw_usage("volume", "no volume given");
  if (params.mode == RenderMode::reference) return render_reference_frame(*volume, tf, params);
  check_frame_params(params, *volume);
  const Camera camera = make_volume_camera(*volume, params.camera);

  std::lock_guard lock(gl_mutex());
  context_->make_current();
  // The next call may come from another thread, which needs the context free.
  struct Release {
    Context& context;
    ~Release() { context.release_current(); }
  } release{*context_};
  drop_expired();
  Frame frame;
  frame.mode = params.mode;
  // slice3d pages any volume; slice2d and splat hold it whole or refuse.
  const int64_t gl_kb = gl_free_texture_memory_kb();
  const int64_t texture_budget = frame_texture_budget(params.render);
  check_host_memory(host_memory_needs(params.mode, *volume, params.render, gl_kb == 0, texture_budget));
  check_mode_holds(params.mode, *volume, context_->capabilities(), texture_budget);
  Held& held = held_[volume.get()];
  // A new volume at an address an expired one had is a different volume.
  if (held.volume.lock() != volume) {
    held = Held();
    held.volume = volume;
  }
  SurfaceRenderer* surface = params.surface.drawn() ? &held_surface(held, *volume, params.surface, frame) : nullptr;
  VolumeRenderer* renderer = nullptr;
  if (!surface || params.surface.volume) {
    std::unique_ptr<VolumeRenderer>& held_renderer = held.renderers[frame.mode];
    if (!held_renderer) held_renderer = make_shared_renderer(frame.mode, *context_, volume, params.progress);
    renderer = held_renderer.get();
    renderer->set_transfer_function(tf);
    if (params.progress) upload_with_progress(*renderer, camera, params);
  }
  // The surface first, where the volume's rays then end; the volume over it.
  RenderParams render = params.render;
  frame.frame_ms = time_frames(params.frames, [&] {
    if (surface) {
      surface->draw(camera, params.surface, render.shading_params);
      render.ray_end_texture = surface->ray_end_texture();
    }
    if (renderer) frame.stats = renderer->draw(camera, render);
    if (surface) surface->composite(renderer ? renderer->color_texture() : 0);
    context_->finish();
  });
  frame.image = surface ? surface->read_image() : renderer->read_image();
  check_finite(frame);
  return frame;
}

SurfaceRenderer& RenderSession::held_surface(Held& held, const Volume& volume, const SurfaceStyle& style, Frame& frame) {
  if (!held.surface || held.surface_isovalues != style.isovalues) {
    isosurface_params extraction;
    extraction.isovalues = style.isovalues;
    const auto start = std::chrono::steady_clock::now();
    const surface_mesh mesh = extract_isosurface(volume, extraction);
    frame.extract_ms = milliseconds_since(start);
    if (!held.surface) {
      held.surface = std::make_unique<SurfaceRenderer>(*context_);
      held.surface->set_volume(volume);
    }
    held.surface->set_mesh(mesh);
    held.surface_isovalues = style.isovalues;
    held.surface_vertices = int64_t(mesh.positions.size());
  }
  frame.surface_vertices = held.surface_vertices;
  frame.surface_triangles = held.surface->triangles();
  return *held.surface;
}

}  // namespace lamina
