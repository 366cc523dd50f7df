// The compositor: the targets, the blending order, the slab draws and early
// ray termination (framebuffer fetch or depth marking), and the counters.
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

Slice3dRenderer::QueryPool::~QueryPool() {
  if (!ids.empty()) glDeleteQueries(GLsizei(ids.size()), ids.data());
}

GLuint Slice3dRenderer::QueryPool::at(size_t i) {
  while (ids.size() <= i) {
    GLuint id = 0;
    glGenQueries(1, &id);
    ids.push_back(id);
  }
  return ids[i];
}

void Slice3dRenderer::begin_compositing(const FramePlan& plan, const RenderParams& params) {
  const Capabilities& caps = context_.capabilities();
  queries_ = 0;
  const int64_t per_slab = std::max<int64_t>(plan.layout.planes_per_slab, 1);
  slab_planes_drawn_.assign(size_t(std::max<int64_t>((plan.frame.lattice.count() + per_slab - 1) / per_slab, 0)), 0);
  if (params.count_samples) {
    if (!caps.at_least(4, 3)) throw_gl("slice3d", "counting samples needs GL 4.3 (shader storage buffers)");
    if (!sample_counter_) sample_counter_ = create_buffer();
    const GLuint zero = 0;
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, sample_counter_.id());
    glBufferData(GL_SHADER_STORAGE_BUFFER, sizeof(zero), &zero, GL_DYNAMIC_READ);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, sample_counter_.id());
    check_gl("setting up the sample counter");
  }
  if (params.mip) {
    maximum_.begin_frame(caps, plan.width, plan.height, FramebufferFormat::rgba32f);
    return;
  }
  target_.begin_frame(caps, plan.width, plan.height, params.framebuffer);
  if (plan.front_to_back && !plan.fetch_termination) bind_termination_target(plan.width, plan.height);
}

void Slice3dRenderer::draw_run(const FramePlan& plan, const RenderParams& params, const std::vector<DrawBox>& run,
                               bool last_run, FrameStats& stats) {
  const SlabGeometry geometry = build_slabs(plan.frame.box, run, plan.frame.lattice, plan.layout, plan.front_to_back);
  for (size_t g = 0; g < geometry.slab_index.size(); ++g)
    slab_planes_drawn_[size_t(geometry.slab_index[g])] = geometry.slab_planes_drawn[g];
  stats.slab_polygons += geometry.polygons;
  stats.polygon_vertices += geometry.polygon_vertices;
  stats.triangles += int64_t(geometry.vertices.size() / 3);
  const GLsizei vertices = GLsizei(geometry.vertices.size());
  if (vertices == 0) return;
  stream_vertices(vertex_buffer_, vertex_buffer_bytes_, geometry.vertices.data(),
                  GLsizeiptr(geometry.vertices.size() * sizeof(SlabVertex)));
  check_gl("uploading the slice polygons");
  auto draw_range = [&](GLint first, GLsizei count) {
    glBindVertexArray(slice_vertices_.id());
    glBeginQuery(GL_SAMPLES_PASSED, samples_passed_.at(queries_++));
    glDrawArrays(GL_TRIANGLES, first, count);
    glEndQuery(GL_SAMPLES_PASSED);
    ++stats.draw_calls;
  };
  use_slice_program(plan, params);
  glEnable(GL_BLEND);
  glBlendEquation(GL_FUNC_ADD);
  if (params.mip) {
    glBindFramebuffer(GL_FRAMEBUFFER, maximum_.framebuffer());
    glViewport(0, 0, plan.width, plan.height);
    glBlendEquation(GL_MAX);
    draw_range(0, vertices);
  } else if (!plan.front_to_back || plan.fetch_termination) {
    glBindFramebuffer(GL_FRAMEBUFFER, target_.framebuffer());
    glViewport(0, 0, plan.width, plan.height);
    if (plan.fetch_termination) {
      // The shader composites "under" the pixel it reads (FETCH_TERMINATION), so nothing is blended.
      glDisable(GL_BLEND);
    } else {
      // Premultiplied back to front: C = C_src + (1 - A_src) C_dst, likewise A.
      glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    }
    draw_range(0, vertices);
  } else {
    const glm::ivec4 scissor = screen_rect(plan.camera, plan.frame.box, 0);
    // A marking pass after every termination_interval planes (whole slabs) and after each run but the last.
    const int64_t slabs = geometry.slabs();
    for (int64_t first = 0; first < slabs;) {
      int64_t last = first, planes = 0;
      while (last < slabs && (planes == 0 || planes + geometry.slab_planes[size_t(last)] <= options_.termination_interval))
        planes += geometry.slab_planes[size_t(last++)];
      use_slice_program(plan, params);
      glBindFramebuffer(GL_FRAMEBUFFER, composite_framebuffer_.id());
      // Premultiplied front to back ("under"): C = C_dst + (1 - A_dst) C_src, likewise A.
      glEnable(GL_BLEND);
      glBlendEquation(GL_FUNC_ADD);
      glBlendFunc(GL_ONE_MINUS_DST_ALPHA, GL_ONE);
      glEnable(GL_DEPTH_TEST);
      glDepthFunc(GL_LESS);
      glDepthMask(GL_FALSE);
      draw_range(geometry.slab_start[size_t(first)],
                 geometry.slab_start[size_t(last)] - geometry.slab_start[size_t(first)]);
      if (last < slabs || !last_run) {
        mark_terminated_pixels(scissor);
        ++stats.draw_calls;
      }
      first = last;
    }
    glDisable(GL_DEPTH_TEST);
    glDepthMask(GL_TRUE);
  }
  glDisable(GL_BLEND);
  glBlendEquation(GL_FUNC_ADD);
}

void Slice3dRenderer::finish_compositing(const FramePlan& plan, const RenderParams& params, FrameStats& stats) {
  if (params.mip) {
    target_.begin_frame(context_.capabilities(), plan.width, plan.height, params.framebuffer);
    draw_mip_resolve(programs_.get({"fullscreen.vert.glsl", "mip_resolve.frag.glsl", transfer_.shader_defines()}), maximum_.color_texture(),
                     transfer_, no_vertices_);
    ++stats.draw_calls;
  }
  glBindVertexArray(0);
  for (GLenum unit : {GL_TEXTURE3, GL_TEXTURE2, GL_TEXTURE1, GL_TEXTURE0}) {
    glActiveTexture(unit);
    glBindTexture(GL_TEXTURE_3D, 0);
    glBindTexture(GL_TEXTURE_2D, 0);
    glBindTexture(GL_TEXTURE_1D, 0);
  }
  glUseProgram(0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("drawing slice3d");
}

void Slice3dRenderer::read_counters(const FramePlan& plan, const RenderParams& params, FrameStats& stats) {
  for (int64_t planes : slab_planes_drawn_) stats.slices += planes;
  if (pool_) {
    stats.texture_bytes = pool_->texture_bytes();
    stats.pages_resident = pool_->resident();
  } else {
    const glm::ivec3 d = volume_texture_->dims;
    stats.texture_bytes = int64_t(d.x) * d.y * d.z * texture_texel_bytes();
  }
  int64_t shaded = 0;
  for (size_t q = 0; q < queries_; ++q) {
    GLint64 passed = 0;
    glGetQueryObjecti64v(samples_passed_.at(q), GL_QUERY_RESULT, &passed);
    shaded += passed;
  }
  stats.fragments_shaded = shaded;
  if (params.count_samples) {
    GLuint taken = 0;
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, sample_counter_.id());
    glGetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, sizeof(taken), &taken);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, 0);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    check_gl("reading the sample counter");
    stats.samples = int64_t(taken);
    if (plan.skip || plan.front_to_back || pool_)
      stats.samples_skipped = std::max<int64_t>(
          0, int64_t(std::llround(unskipped_samples(plan.frame, plan.width, plan.height))) - stats.samples);
  }
}

void Slice3dRenderer::bind_termination_target(int width, int height) {
  if (!depth_ || width != depth_width_ || height != depth_height_) {
    mark_framebuffer_.reset();
    composite_framebuffer_.reset();
    depth_ = create_texture();
    glBindTexture(GL_TEXTURE_2D, depth_.id());
    set_texture_sampling(GL_TEXTURE_2D, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, width, height, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    glBindTexture(GL_TEXTURE_2D, 0);
    GLuint ids[2] = {0, 0};
    glGenFramebuffers(2, ids);
    composite_framebuffer_ = Framebuffer(ids[0]);
    mark_framebuffer_ = Framebuffer(ids[1]);
    glBindFramebuffer(GL_FRAMEBUFFER, mark_framebuffer_.id());
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth_.id(), 0);
    glDrawBuffer(GL_NONE);
    glReadBuffer(GL_NONE);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw_gl("early ray termination", "the depth-only framebuffer is incomplete");
    depth_width_ = width;
    depth_height_ = height;
    check_gl("allocating the early-termination depth buffer");
  }
  // The colour target may have been reallocated since (format or size): attach it every frame.
  glBindFramebuffer(GL_FRAMEBUFFER, composite_framebuffer_.id());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, target_.color_texture(), 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth_.id(), 0);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw_gl("early ray termination", "the colour and depth framebuffer is incomplete");
  glViewport(0, 0, width, height);
  glDepthMask(GL_TRUE);
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
}

void Slice3dRenderer::mark_terminated_pixels(const glm::ivec4& scissor) {
  const Program& p = programs_.get({"fullscreen.vert.glsl", "slice3d_terminate.frag.glsl", {}});
  glBindFramebuffer(GL_FRAMEBUFFER, mark_framebuffer_.id());
  glUseProgram(p.id());
  set_uniform(p, "u_accumulated", 0);
  set_uniform(p, "u_terminal_opacity", float(1.0 - kTerminationEpsilon));
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, target_.color_texture());
  glDisable(GL_BLEND);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_ALWAYS);
  glDepthMask(GL_TRUE);
  glEnable(GL_SCISSOR_TEST);
  glScissor(scissor.x, scissor.y, scissor.z, scissor.w);
  draw_fullscreen_triangle(no_vertices_);
  glDisable(GL_SCISSOR_TEST);
  glBindTexture(GL_TEXTURE_2D, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, composite_framebuffer_.id());
}

Image Slice3dRenderer::read_image() {
  context_.make_current();
  return target_.read_image();
}

Image Slice3dRenderer::read_mip_maximum() {
  context_.make_current();
  return maximum_.read_image();
}

}  // namespace lamina
