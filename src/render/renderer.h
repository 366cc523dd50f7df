// The interface every renderer shares, so the CLI, the benchmarks and the
// viewer drive all modes the same way:
//
//   auto context = create_offscreen_context();
//   auto renderer = make_renderer(RenderMode::slice3d, *context);
//   renderer->set_volume(volume);               // uploads once
//   renderer->set_transfer_function(tf);        // rebuilds the table only when tf changed
//   FrameStats stats = renderer->draw(camera, params);
//   Image image = renderer->read_image();       // premultiplied, before the background
//
// A renderer draws into its own framebuffer of the camera's size; the
// background is added only when the image is written or shown (SPEC 5).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lamina/geometry/bricks.h"
#include "lamina/common/progress.h"
#include "lamina/geometry/camera.h"
#include "lamina/gl/context.h"
#include "lamina/image/image.h"
#include "lamina/paging/budget.h"
#include "lamina/transfer/shading.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/volume.h"

namespace lamina {

enum class RenderMode { slice3d, slice2d, splat, reference, shear_warp };

std::string_view to_string(RenderMode mode);
// "slice3d", "slice2d", "splat", "reference", "shear-warp"; throws a usage error naming `flag`.
RenderMode parse_render_mode(std::string_view text, const std::string& flag);

// Precision of the colour target the slices are composited into.
enum class FramebufferFormat { rgba32f, rgba16f, rgba8 };

std::string_view to_string(FramebufferFormat format);
FramebufferFormat parse_framebuffer_format(std::string_view text, const std::string& flag);

// Early ray termination: pixels whose accumulated opacity exceeds
// 1 - epsilon are terminated, so the image differs from compositing every
// sample by at most epsilon per channel, a sixteenth of an 8-bit step.
inline constexpr double kTerminationEpsilon = 1.0 / 4096.0;

// How to draw a frame; which renderer draws it is the renderer's own mode().
struct RenderParams {
  // Sample distance (geometry/slicing.h, resolve_sample_distance): --slices N
  // planes across the box along the view, or --sample-distance D world
  // units; both 0: 2 slices per voxel.
  int64_t slices = 0;
  double sample_distance = 0;
  bool shading = false;
  ShadingParams shading_params;
  bool mip = false;
  bool preintegrated = false;
  FramebufferFormat framebuffer = FramebufferFormat::rgba32f;
  // Empty-space skipping and early ray termination (--no-skip turns both
  // off). slice3d does both; slice2d and splat ignore them (splat never
  // draws transparent voxels anyway).
  bool skip_empty_space = true;
  bool early_termination = true;
  // slice3d: count the samples the shader takes into FrameStats::samples
  // (an atomic counter, GL 4.3; it costs time, so only tests and --json ask).
  bool count_samples = false;
  // slice3d, distributed rendering (src/distributed): draw only the sample
  // points inside these bricks of the renderer's brick grid, [lo, hi) in
  // bricks of Slice3dOptions::brick_size; the rest belong to other ranks.
  // The camera, the plane lattice and the box where rays enter and leave
  // stay the whole volume's, so the ranks' pieces of a ray add up to it.
  std::optional<BrickBox> owned_bricks;
  // slice3d, distributed rendering by a host that cuts the volume itself
  // (ParaView's pieces, whose faces are sample planes, not brick lines): draw
  // only the sample points inside this box of the volume's frame (0 to
  // dims * spacing), with the same whole-volume camera, lattice and box.
  std::optional<Box> owned_box;
  // slice3d: texture memory its textures may take (--gpu-memory), 0: what
  // the GL reports free, or on a GL whose textures are host memory
  // (llvmpipe) a share of it (paging/budget.h). A volume beyond it, or
  // beyond GL_MAX_3D_TEXTURE_SIZE, is paged (render/slice3d/renderer.h).
  int64_t texture_budget_mb = 0;
  // Host memory budget in MB (--memory; 0: none): bounds the default texture
  // budget where textures are host memory, and is checked against what the
  // mode needs (paging/budget.h: check_host_memory).
  int64_t host_memory_mb = 0;
  // slice3d and slice2d: where each pixel's ray ends, for a host that drew opaque
  // geometry first (a ParaView surface, an isosurface): the GL name of a GL_TEXTURE_2D of
  // the camera's size, R32F, row 0 at the bottom, holding per pixel the
  // depth along Camera::forward from Camera::eye, in world units, of the
  // surface that stops the ray (beyond the volume, e.g. +inf: none). A ray
  // composites only its stretch in front of that depth, the last plane
  // standing for the stretch up to it. 0: rays cross the whole volume.
  unsigned ray_end_texture = 0;
};

// What a frame did. slice3d fills sample_distance, slices, slab_polygons,
// polygon_vertices, triangles and draw_calls (slice2d all but slab_polygons); the
// brick and fragment counters belong to empty-space skipping and early
// termination and stay 0 where a mode does not do them; splats is the splat
// mode's count.
struct FrameStats {
  double sample_distance = 0;      // world units between planes
  int64_t slices = 0;              // planes drawn
  int64_t slab_polygons = 0;       // slice3d: one per box and run of planes (geometry/slabs.h)
  int64_t polygon_vertices = 0;    // vertices of the slice (slab) polygons
  int64_t triangles = 0;           // after fan triangulation
  int64_t draw_calls = 0;
  int64_t bricks_drawn = 0;
  int64_t bricks_total = 0;
  int64_t fragments_shaded = 0;
  // slice3d with RenderParams::count_samples: the ray samples taken, and
  // those a frame without skipping or termination takes beyond them.
  int64_t samples = 0;
  int64_t samples_skipped = 0;
  int64_t splats = 0;
  // slice3d: bytes of its volume textures (one texture, or the page pool's,
  // gradients included); with paging, the pages resident after the frame,
  // those uploaded for it and the runs it was drawn in (1: every visible
  // page fit the pool).
  int64_t texture_bytes = 0;
  int64_t pages_resident = 0;
  int64_t pages_uploaded = 0;
  int64_t page_runs = 0;
};

class VolumeRenderer {
 public:
  virtual ~VolumeRenderer() = default;

  virtual RenderMode mode() const = 0;
  // Uploads the volume (the renderer keeps what it needs; `volume` may go away).
  virtual void set_volume(const Volume& volume) = 0;
  // The same for a volume the caller shares: a renderer that keeps the
  // voxels (slice3d, to fill pages) keeps these instead of a copy.
  virtual void share_volume(std::shared_ptr<const Volume> volume) { set_volume(*volume); }
  // The same, with the brick ranges of the renderer's brick grid already
  // found (volume_brick_ranges, e.g. on a loading thread; empty: found
  // here). A renderer without empty-space skipping ignores them.
  virtual void share_volume(std::shared_ptr<const Volume> volume, std::vector<BrickRange> ranges) {
    (void)ranges;
    share_volume(std::move(volume));
  }
  // share_volume, reporting the work it does on the volume (finding the
  // brick ranges) through `progress`.
  virtual void share_volume_with_progress(std::shared_ptr<const Volume> volume, const ProgressFn& progress) {
    (void)progress;
    share_volume(std::move(volume));
  }
  // Whether the renderer holds a reference to the volume share_volume gave
  // it (so an owner that keeps renderers per volume, RenderSession, can tell
  // when nobody else does).
  virtual bool holds_shared_volume() const { return false; }
  // Builds the transfer-function table for the current volume; a call with
  // an unchanged function does nothing. Call after set_volume.
  virtual void set_transfer_function(const TransferFunction& tf) = 0;
  // Renders with a world-space camera (make_volume_camera) into the
  // renderer's framebuffer, resized to the camera's width x height.
  virtual FrameStats draw(const Camera& world_camera, const RenderParams& params) = 0;
  // The last frame as float RGBA, premultiplied, before the background, row 0 at the top.
  virtual Image read_image() = 0;
  // The GL name of the last frame's colour texture (a GL_TEXTURE_2D, row 0 at
  // the bottom as GL stores it), for a viewer that draws it on screen.
  virtual unsigned color_texture() const = 0;
  // Uploads part of what a frame of `world_camera` with `params` needs for
  // about `budget_ms` and returns the fraction of it now uploaded: at 1 that
  // frame's draw() uploads nothing. A viewer calls it between frames so a
  // large upload never freezes it; a renderer that uploads in one piece
  // (the default) has nothing to do in steps.
  virtual double upload_step(const Camera& world_camera, const RenderParams& params, double budget_ms) {
    (void)world_camera, (void)params, (void)budget_ms;
    return 1.0;
  }
};

// The one check of a frame's parameters, for every mode: throws a usage
// error naming the parameter when they ask for something impossible (both
// slices and a sample distance, shading or pre-integration with MIP) or
// something `mode` does not do. RenderSession and every renderer's draw()
// call it.
void check_render_params(RenderMode mode, const RenderParams& params);
// The bytes of texture memory a frame may take: RenderParams::texture_budget_mb,
// else what the GL reports free, within the host memory budget
// (paging/budget.h, texture_budget_bytes).
int64_t frame_texture_budget(const RenderParams& params);

// slice2d and splat hold the whole volume in texture (slice2d: three slice
// stacks) or host memory (splat: a float per voxel); slice3d pages. Throws a
// bad-input error naming the mode and the volume's size when `mode` cannot
// hold `volume` within `texture_budget` bytes or the GL's 2D texture limit.
void check_mode_holds(RenderMode mode, const Volume& volume, const Capabilities& caps, int64_t texture_budget);
// What `mode` needs of the host memory budget for `volume`: its voxels
// unless they are a mapping, slice2d's stacks and splat's and the
// reference's float copy, shear-warp's float copy while it finds the
// bricks' ranges, and (where textures are host memory) slice3d's least
// texture, one page slot. (Shear-warp checks its encodings against the
// budget when a frame has built them.)
HostMemoryParams host_memory_needs(RenderMode mode, const Volume& volume, const RenderParams& params,
                                   bool textures_in_host, int64_t texture_budget);

// A renderer of `mode` drawing with `context` (which must outlive it).
// Throws a usage error for a mode this build does not have.
std::unique_ptr<VolumeRenderer> make_renderer(RenderMode mode, Context& context);

}  // namespace lamina
