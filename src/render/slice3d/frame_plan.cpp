#include "lamina/render/slice3d/frame_plan.h"

#include <algorithm>
#include <cmath>

#include "lamina/common/cpu.h"
#include "lamina/common/error.h"
#include "lamina/common/parallel.h"
#include "lamina/common/timing.h"
#include "lamina/geometry/screen_rect.h"
#include "lamina/geometry/slabs.h"
#include "lamina/paging/budget.h"
#include "lamina/paging/page_fill.h"
#include "lamina/paging/page_stream.h"
#include "lamina/render/mip_resolve.h"
#include "lamina/render/uniforms.h"
#include "lamina/transfer/opacity_correction.h"
#include "lamina/volume/gradient.h"

namespace lamina {

namespace {

double frame_sample_distance(const Volume& volume, const Camera& volume_camera, const RenderParams& params) {
  return resolve_sample_distance(volume.local_box(), volume.spacing, volume_camera.forward,
                                 SamplingRequest{params.slices, params.sample_distance});
}

// 1 / cos of the widest ray's angle to the view direction.
double widest_ray(const Camera& camera) {
  return camera.perspective ? std::sqrt(1 + camera.half_height * camera.half_height * (1 + camera.aspect() * camera.aspect()))
                            : 1.0;
}

}  // namespace

int ghost_voxels(const glm::dvec3& spacing, double d, double widest, const RenderParams& params) {
  const double smallest = std::min({spacing.x, spacing.y, spacing.z});
  int ghost = params.shading ? 2 : 1;
  if (params.preintegrated) ghost = std::max(ghost, int(std::floor(d * widest / smallest + 0.5)) + 1);
  return ghost;
}

int slice3d_ghost_voxels(const Volume& volume, const Camera& world_camera, const RenderParams& params) {
  const Camera camera = camera_in_volume_frame(world_camera, volume);
  return ghost_voxels(volume.spacing, frame_sample_distance(volume, camera, params), widest_ray(camera), params);
}

Slice3dRenderer::FramePlan Slice3dRenderer::plan_frame(const Camera& world_camera, const RenderParams& params) const {
  FramePlan plan;
  plan.camera = camera_in_volume_frame(world_camera, volume_);
  const Camera& camera = plan.camera;
  plan.d = frame_sample_distance(volume_, camera, params);
  plan.frame = plan_slice_frame(volume_, world_camera, camera.forward, plan.d);
  plan.width = world_camera.width;
  plan.height = world_camera.height;
  plan.front_to_back = params.early_termination && !params.mip;
  plan.fetch_termination = plan.front_to_back && fetch_termination_;
  // A pre-integrated slab reaches d / cos(theta) beyond its plane; skipping
  // looks one brick ahead, so it needs the slab to fit in a brick.
  plan.widest = widest_ray(camera);
  const double smallest = std::min({volume_.spacing.x, volume_.spacing.y, volume_.spacing.z});
  const double brick_side = options_.brick_size * smallest;
  plan.skip = params.skip_empty_space && !params.mip && (!params.preintegrated || plan.d * plan.widest <= brick_side);
  const Camera& c = plan.frame.camera;
  // A fragment that knows its pixel's opacity needs no slab boundaries to stop at.
  plan.layout.planes_per_slab =
      plan.fetch_termination ? std::max<int64_t>(plan.frame.lattice.count(), 1) : options_.planes_per_slab;
  plan.layout.rays = ViewRays{plan.frame.lattice.normal, c.perspective, c.eye};
  plan.layout.pixel_size = 2 * std::max(c.half_height / plan.height, c.half_height * c.aspect() / plan.width);
  plan.layout.outer_margin = 1e-3 * smallest;
  plan.texture_budget = frame_texture_budget(params);
  return plan;
}

// Orthographic frames composite their interior samples from the table
// corrected for d; a perspective ray's stretch d / cos(theta) varies per pixel.
// The refined table is read nearest, which would move a jump (transfer_table.h).
bool Slice3dRenderer::uses_corrected_table(const FramePlan& plan, const RenderParams& params) const {
  return !plan.frame.camera.perspective && !params.mip && !params.preintegrated && !transfer_.has_jumps();
}

}  // namespace lamina
