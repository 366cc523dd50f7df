// The slice shader program of a frame: its variant and its uniforms.
#include "lamina/render/slice3d/frame_plan.h"
#include "lamina/render/slice3d/shader_variant.h"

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

void Slice3dRenderer::use_slice_program(const FramePlan& plan, const RenderParams& params) {
  const GLenum format = pool_ ? pool_->internal_format() : volume_texture_->internal_format;
  Slice3dShaderVariant variant;
  variant.mip = params.mip;
  variant.shading = params.shading;
  variant.preintegrated = params.preintegrated;
  variant.count_samples = params.count_samples;
  variant.quantise = format == GL_R8;
  variant.part = part_exact() && !pool_;
  variant.terminate = params.early_termination && !params.mip;
  variant.fetch_termination = plan.fetch_termination;
  variant.corrected_table = uses_corrected_table(plan, params);
  // Only skipping frames (never MIP's) have empty bricks in their boxes.
  variant.trim_empty = trims() && plan.skip;
  variant.trim_cells = variant.trim_empty && trims_cells(plan, params);
  variant.ray_end = params.ray_end_texture != 0 && !params.mip;
  variant.table_jumps = transfer_.has_jumps();
  // Labels are read nearest (below), one texel, which every driver reads right.
  variant.shader_filtering = shader_filtering_ && !transfer_.transfer_function().categorical;
  if (!pool_) variant.texel_axes = volume_texture_->axes;
  const bool part = variant.part, terminate = variant.terminate, corrected = variant.corrected_table;
  const bool trim = variant.trim_empty, trim_cells = variant.trim_cells;
  const std::vector<std::string> defines = slice3d_shader_defines(variant);
  const Program& p = programs_.get({"slice3d.vert.glsl", "slice3d.frag.glsl", defines});
  glUseProgram(p.id());
  const SliceFrame& frame = plan.frame;
  const Camera& c = frame.camera;
  // Image-plane offsets per pixel: half extents h (tan of half the field of
  // view for perspective) and h * aspect, across height and width pixels.
  const double h = c.half_height, w = h * c.aspect();
  const glm::dvec3 texels = pool_ ? glm::dvec3(pool_->layout().pool_texels()) : glm::dvec3(volume_texture_->dims);
  set_uniform(p, "u_view_projection", frame.view_projection);
  set_uniform(p, "u_extent", frame.box.extent());
  set_uniform(p, "u_voxels_per_unit", glm::dvec3(volume_.dims) / frame.box.extent());
  set_uniform(p, "u_inverse_texels", 1.0 / texels);
  if (part) {
    set_uniform(p, "u_whole_texels", glm::dvec3(volume_.dims));
    set_uniform(p, "u_inverse_whole_texels", 1.0 / glm::dvec3(volume_.dims));
    set_uniform(p, "u_part_first", glm::dvec3(source_first_));
  }
  set_uniform(p, "u_eye", c.eye);
  set_uniform(p, "u_forward", c.forward);
  set_uniform(p, "u_pixel_origin", -w * c.right - h * c.up);
  set_uniform(p, "u_pixel_right", c.right * (2 * w / c.width));
  set_uniform(p, "u_pixel_up", c.up * (2 * h / c.height));
  set_uniform(p, "u_normal", frame.lattice.normal);
  set_uniform(p, "u_perspective", c.perspective ? 1 : 0);
  set_uniform(p, "u_sample_distance", float(plan.d));
  set_uniform(p, "u_first_plane", float(frame.lattice.first));
  set_uniform(p, "u_last_plane", float(frame.lattice.last));
  const glm::dvec2 value_map = pool_ ? glm::dvec2(pool_->value_scale(), pool_->value_offset())
                                     : glm::dvec2(volume_texture_->value_scale, volume_texture_->value_offset);
  set_uniform(p, "u_value_map", value_map);
  set_uniform(p, "u_table_map", transfer_.coordinate_map());
  if (terminate) set_uniform(p, "u_terminal_opacity", float(1.0 - kTerminationEpsilon));
  set_uniform(p, "u_volume", 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_3D, pool_ ? pool_->values().id() : volume_texture_->texture.id());
  // Labels are sampled from the nearest voxel, so two labels never blend
  // into a value between them (the reference does the same).
  set_texture_sampling(GL_TEXTURE_3D, transfer_.transfer_function().categorical ? GL_NEAREST : GL_LINEAR);
  transfer_.bind(p, 1);
  if (params.shading) {
    const ShadingParams& s = params.shading_params;
    set_uniform(p, "u_inverse_2h", 0.5 / volume_.spacing);
    set_uniform(p, "u_voxels", glm::dvec3(volume_.dims));
    set_uniform(p, "u_gradient_threshold", float(gradient_threshold_));
    set_uniform(p, "u_shading", glm::dvec4(s.ambient, s.diffuse, s.specular, s.shininess));
  }
  if (corrected) {
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_1D, corrected_texture_.id());
    set_uniform(p, "u_corrected", 2);
    // Texel to data value to table coordinate, in one step.
    set_uniform(p, "u_corrected_map", glm::dvec2(value_map.x * corrected_map_.x,
                                                 value_map.y * corrected_map_.x + corrected_map_.y));
  }
  if (params.preintegrated) {
    glActiveTexture(GL_TEXTURE3);
    glBindTexture(GL_TEXTURE_2D, preintegration_texture_.id());
    set_uniform(p, "u_preintegrated", 3);
    set_uniform(p, "u_segment_map", table_coordinate_map(preintegration_source_.range, preintegration_source_.size()));
  }
  if (trim_cells)
    bind_block_grid(p, 5, cell_texture_, cell_grid_, {"u_cells", "u_cell_scale", "u_cell_grid"});
  else if (trim)
    bind_block_grid(p, 4, occupancy_texture_, grid_, {"u_occupancy", "u_brick_scale", "u_bricks"});
  if (variant.ray_end) {
    glActiveTexture(GL_TEXTURE6);
    glBindTexture(GL_TEXTURE_2D, params.ray_end_texture);
    set_uniform(p, "u_ray_end", 6);
  }
  glActiveTexture(GL_TEXTURE0);
  glDisable(GL_CULL_FACE);
  glBindVertexArray(slice_vertices_.id());
}

}  // namespace lamina
