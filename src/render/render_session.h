// One frame the way `lamina render` makes it, for every program that renders:
// the CLI, the Python module and programs linking the installed package.
//
//   RenderSession session;                        // EGL where it works, else OSMesa
//   auto volume = std::make_shared<const Volume>(read_volume("head.nrrd"));
//   const TransferFunction tf = resolve_transfer_function("ct-bone", *volume);
//   FrameParams params;
//   params.camera.azimuth = 30;
//   params.render.shading = true;
//   const Frame frame = session.render(volume, tf, params);   // frame.image: premultiplied RGBA
//   write_png("head.png", frame.image, glm::vec3(0.0f));
//
// A session keeps its GL context and, for every volume it has drawn that is
// still alive, the renderer holding its textures, so a second frame of the
// same volume uploads nothing. A session may be used from any thread, and
// sessions on several threads at once: their GL work is serialised (the GL
// loader's function table is one per process) and a session leaves no
// context current between calls.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/common/progress.h"
#include "lamina/common/timing.h"
#include "lamina/paging/budget.h"
#include "lamina/geometry/camera.h"
#include "lamina/gl/context.h"
#include "lamina/render/renderer.h"
#include "lamina/transfer/surface_style.h"

namespace lamina {

struct FrameParams {
  RenderMode mode = RenderMode::slice3d;
  CameraParams camera;
  RenderParams render;
  int frames = 1;  // timed frames; the image is the last one's
  // The reference: where each pixel's ray ends (ReferenceParams::ray_end).
  std::vector<float> ray_end;
  // An opaque isosurface inside the volume or alone (slice3d, slice2d and
  // reference; docs/isosurfaces.md): the GL modes draw the mesh of the
  // isovalues (surface/isosurface.h), extracted once per volume and
  // isovalues, and end their rays at it (RenderParams::ray_end_texture).
  SurfaceStyle surface;
  // Hears slice3d's first sight of a volume: "brick ranges" (z-layers of
  // bricks) and "uploading" (the texture's layers or the view's pages).
  ProgressFn progress;
};

struct Frame {
  Image image;             // premultiplied RGBA before the background, row 0 at the top
  RenderMode mode = RenderMode::slice3d;  // what drew it
  FrameStats stats;        // the last frame's work; the reference fills only sample_distance
  TimeSummary frame_ms;    // each GL frame ends in glFinish
  // With FrameParams::surface on GL: the mesh drawn, and the time its
  // extraction took in this call (0 when the session held it already).
  int64_t surface_vertices = 0;
  int64_t surface_triangles = 0;
  double extract_ms = 0;
};

// Rejects parameters the mode cannot use, naming the parameter by its field
// ("width: expected 1..16384", "mip: is not available in splat mode"); throws a usage error.
void check_frame_params(const FrameParams& params);
// check_frame_params, and the surface's isovalues against the volume's data range (check_surface_style).
void check_frame_params(const FrameParams& params, const Volume& volume);

// The CPU reference (mode reference, no GL): shading, mip and
// render.sample_distance (the step; 0 its converged default) apply.
Frame render_reference_frame(const Volume& volume, const TransferFunction& tf, const FrameParams& params);
// The CPU shear-warp renderer (mode shear-warp) without a session: no GL.
Frame render_shear_warp_frame(const std::shared_ptr<const Volume>& volume, const TransferFunction& tf,
                              const FrameParams& params);

class SurfaceRenderer;

class RenderSession {
 public:
  // Throws a GL error when no context of `backend` (none: EGL, else OSMesa)
  // can be made; the context takes `paths` (gl/context.h, GlPaths).
  explicit RenderSession(std::optional<Backend> backend = std::nullopt, const GlPaths& paths = {});
  ~RenderSession();
  RenderSession(const RenderSession&) = delete;
  RenderSession& operator=(const RenderSession&) = delete;

  const Context& context() const { return *context_; }

  // Renders `volume` (uploaded the first time this session sees it) with
  // `tf`; mode reference renders on the CPU. Throws lamina::Error.
  Frame render(const std::shared_ptr<const Volume>& volume, const TransferFunction& tf, const FrameParams& params);

  // Volumes whose renderers (textures) the session holds.
  size_t volumes_held() const;
  // Drops the renderers of every volume, keeping the context.
  void release_volumes();

 private:
  struct Held {
    std::weak_ptr<const Volume> volume;
    std::map<RenderMode, std::unique_ptr<VolumeRenderer>> renderers;
    std::unique_ptr<SurfaceRenderer> surface;  // the mesh of surface_isovalues
    std::vector<double> surface_isovalues;
    int64_t surface_vertices = 0;
  };
  void drop_expired();
  // The held surface renderer of `style`'s isovalues, extracting the mesh when they changed.
  SurfaceRenderer& held_surface(Held& held, const Volume& volume, const SurfaceStyle& style, Frame& frame,
                                const HostMemoryParams& needs);

  std::unique_ptr<Context> context_;
  std::map<const Volume*, Held> held_;
};

}  // namespace lamina
