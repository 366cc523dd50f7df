#include "host_renderer.h"

#include <glad/gl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "lamina/gl/context.h"
#include "lamina/gl/resources.h"
#include "lamina/paging/page_fill.h"
#include "lamina/render/slice3d/renderer.h"

namespace lamina {

namespace {

// The texture units slice3d and the composite pass bind (slice3d: 0-6).
constexpr int kUnitsTouched = 8;
constexpr GLenum kTextureTargets[] = {GL_TEXTURE_1D, GL_TEXTURE_2D, GL_TEXTURE_3D, GL_TEXTURE_BUFFER};
constexpr GLenum kTargetBindings[] = {GL_TEXTURE_BINDING_1D, GL_TEXTURE_BINDING_2D, GL_TEXTURE_BINDING_3D,
                                      GL_TEXTURE_BINDING_BUFFER};
constexpr GLenum kCapabilities[] = {GL_BLEND, GL_DEPTH_TEST, GL_CULL_FACE, GL_SCISSOR_TEST, GL_STENCIL_TEST,
                                    GL_FRAMEBUFFER_SRGB, GL_MULTISAMPLE};
constexpr GLenum kPixelStore[] = {GL_PACK_ALIGNMENT, GL_UNPACK_ALIGNMENT, GL_PACK_ROW_LENGTH, GL_UNPACK_ROW_LENGTH};

// Everything of the host's GL state that slice3d or the composite pass
// changes, read before the frame and written back after it: the host (VTK's
// vtkOpenGLState) caches this state and would otherwise act on stale values.
struct HostGlState {
  GLint draw_framebuffer = 0, read_framebuffer = 0, program = 0, vertex_array = 0, array_buffer = 0;
  GLint active_texture = 0, viewport[4] = {}, scissor[4] = {};
  GLint blend_src_rgb = 0, blend_dst_rgb = 0, blend_src_alpha = 0, blend_dst_alpha = 0;
  GLint blend_equation_rgb = 0, blend_equation_alpha = 0, depth_func = 0;
  GLboolean depth_mask = GL_TRUE, color_mask[4] = {GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE};
  GLfloat clear_color[4] = {};
  std::array<GLboolean, std::size(kCapabilities)> enabled{};
  std::array<GLint, std::size(kPixelStore)> pixel_store{};
  std::array<std::array<GLint, std::size(kTextureTargets)>, kUnitsTouched> textures{};
  std::array<GLint, kUnitsTouched> samplers{};
  GLint shader_storage_buffer = 0, texture_buffer = 0;

  void save() {
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &draw_framebuffer);
    glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read_framebuffer);
    glGetIntegerv(GL_CURRENT_PROGRAM, &program);
    glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &vertex_array);
    glGetIntegerv(GL_ARRAY_BUFFER_BINDING, &array_buffer);
    glGetIntegerv(GL_SHADER_STORAGE_BUFFER_BINDING, &shader_storage_buffer);
    glGetIntegerv(GL_TEXTURE_BUFFER_BINDING, &texture_buffer);
    glGetIntegerv(GL_ACTIVE_TEXTURE, &active_texture);
    glGetIntegerv(GL_VIEWPORT, viewport);
    glGetIntegerv(GL_SCISSOR_BOX, scissor);
    glGetIntegerv(GL_BLEND_SRC_RGB, &blend_src_rgb);
    glGetIntegerv(GL_BLEND_DST_RGB, &blend_dst_rgb);
    glGetIntegerv(GL_BLEND_SRC_ALPHA, &blend_src_alpha);
    glGetIntegerv(GL_BLEND_DST_ALPHA, &blend_dst_alpha);
    glGetIntegerv(GL_BLEND_EQUATION_RGB, &blend_equation_rgb);
    glGetIntegerv(GL_BLEND_EQUATION_ALPHA, &blend_equation_alpha);
    glGetIntegerv(GL_DEPTH_FUNC, &depth_func);
    glGetBooleanv(GL_DEPTH_WRITEMASK, &depth_mask);
    glGetBooleanv(GL_COLOR_WRITEMASK, color_mask);
    glGetFloatv(GL_COLOR_CLEAR_VALUE, clear_color);
    for (size_t i = 0; i < std::size(kCapabilities); ++i) enabled[i] = glIsEnabled(kCapabilities[i]);
    for (size_t i = 0; i < std::size(kPixelStore); ++i) glGetIntegerv(kPixelStore[i], &pixel_store[i]);
    for (int unit = 0; unit < kUnitsTouched; ++unit) {
      glActiveTexture(GLenum(GL_TEXTURE0 + unit));
      for (size_t t = 0; t < std::size(kTextureTargets); ++t) glGetIntegerv(kTargetBindings[t], &textures[unit][t]);
      glGetIntegerv(GL_SAMPLER_BINDING, &samplers[unit]);
    }
    glActiveTexture(GLenum(active_texture));
  }

  void restore() const {
    for (int unit = 0; unit < kUnitsTouched; ++unit) {
      glActiveTexture(GLenum(GL_TEXTURE0 + unit));
      for (size_t t = 0; t < std::size(kTextureTargets); ++t) glBindTexture(kTextureTargets[t], GLuint(textures[unit][t]));
      glBindSampler(GLuint(unit), GLuint(samplers[unit]));
    }
    glActiveTexture(GLenum(active_texture));
    for (size_t i = 0; i < std::size(kPixelStore); ++i) glPixelStorei(kPixelStore[i], pixel_store[i]);
    for (size_t i = 0; i < std::size(kCapabilities); ++i)
      enabled[i] ? glEnable(kCapabilities[i]) : glDisable(kCapabilities[i]);
    glClearColor(clear_color[0], clear_color[1], clear_color[2], clear_color[3]);
    glColorMask(color_mask[0], color_mask[1], color_mask[2], color_mask[3]);
    glDepthMask(depth_mask);
    glDepthFunc(GLenum(depth_func));
    glBlendEquationSeparate(GLenum(blend_equation_rgb), GLenum(blend_equation_alpha));
    glBlendFuncSeparate(GLenum(blend_src_rgb), GLenum(blend_dst_rgb), GLenum(blend_src_alpha), GLenum(blend_dst_alpha));
    glScissor(scissor[0], scissor[1], scissor[2], scissor[3]);
    glViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
    glBindBuffer(GL_TEXTURE_BUFFER, GLuint(texture_buffer));
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, GLuint(shader_storage_buffer));
    glBindBuffer(GL_ARRAY_BUFFER, GLuint(array_buffer));
    glBindVertexArray(GLuint(vertex_array));
    glUseProgram(GLuint(program));
    glBindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(read_framebuffer));
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(draw_framebuffer));
  }
};

// Per pixel of the frame, the depth along camera.forward from camera.eye of
// the point the host's depth buffer holds at the host pixel it lands on
// (pixel_shift): window depth z in [0, 1] is clip z = 2 z - 1 at that
// pixel's centre, taken to world by clip_to_world. Depth 1 (nothing drawn)
// and pixels off the host's viewport are +inf.
std::vector<float> ray_end_depths(const std::vector<float>& window_depth, const HostFrameParams& params) {
  const Camera& c = params.camera;
  std::vector<float> depths(window_depth.size(), std::numeric_limits<float>::infinity());
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const int hx = x + params.pixel_shift.x, hy = y + params.pixel_shift.y;
      if (hx < 0 || hy < 0 || hx >= c.width || hy >= c.height) continue;
      const double z = window_depth[size_t(hy) * size_t(c.width) + size_t(hx)];
      if (z >= 1.0) continue;
      const size_t i = size_t(y) * size_t(c.width) + size_t(x);
      const glm::dvec4 clip(2.0 * (hx + 0.5) / c.width - 1.0, 2.0 * (hy + 0.5) / c.height - 1.0, 2.0 * z - 1.0, 1.0);
      const glm::dvec4 world = params.clip_to_world * clip;
      depths[i] = float(glm::dot(glm::dvec3(world) / world.w - c.eye, c.forward));
    }
  return depths;
}

}  // namespace

struct HostVolumeRenderer::Impl {
  std::unique_ptr<Context> context = adopt_current_context();
  Slice3dRenderer renderer{*context};
  Texture ray_end = create_texture();
  int ray_end_width = 0, ray_end_height = 0;
  ProgramCache programs;
  VertexArray no_vertices = create_vertex_array();

  // The host's depth in its viewport, as ray ends in `ray_end`; false
  // (nothing uploaded) where the host drew nothing there, so that the frame
  // is drawn without the ray-end variant, whose every fragment reads the
  // texture (a volume shown alone costs what `lamina render` costs).
  bool upload_ray_ends(const HostGlState& host, const HostFrameParams& params) {
    const int w = params.camera.width, h = params.camera.height;
    std::vector<float> window_depth(size_t(w) * size_t(h));
    glBindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(host.draw_framebuffer));
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glPixelStorei(GL_PACK_ROW_LENGTH, 0);
    glReadPixels(host.viewport[0], host.viewport[1], w, h, GL_DEPTH_COMPONENT, GL_FLOAT, window_depth.data());
    check_gl("reading the host's depth buffer");
    if (std::all_of(window_depth.begin(), window_depth.end(), [](float z) { return z >= 1.0f; })) return false;
    const std::vector<float> depths = ray_end_depths(window_depth, params);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, ray_end.id());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    if (w != ray_end_width || h != ray_end_height) {
      glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, w, h, 0, GL_RED, GL_FLOAT, depths.data());
      set_texture_sampling(GL_TEXTURE_2D, GL_NEAREST);
      ray_end_width = w;
      ray_end_height = h;
    } else {
      glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RED, GL_FLOAT, depths.data());
    }
    check_gl("uploading the ray ends");
    return true;
  }

  // The frame over the host's framebuffer, premultiplied.
  void composite(const HostGlState& host, const glm::ivec2& shift) {
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(host.draw_framebuffer));
    glViewport(host.viewport[0], host.viewport[1], host.viewport[2], host.viewport[3]);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_STENCIL_TEST);
    glDisable(GL_SCISSOR_TEST);
    glDepthMask(GL_FALSE);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glEnable(GL_BLEND);
    glBlendEquation(GL_FUNC_ADD);
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    const Program& p = programs.get({"fullscreen.vert.glsl", "host_composite.frag.glsl", {}});
    glUseProgram(p.id());
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, renderer.color_texture());
    glBindSampler(0, 0);
    glUniform1i(glGetUniformLocation(p.id(), "u_frame"), 0);
    glUniform2i(glGetUniformLocation(p.id(), "u_viewport_origin"), host.viewport[0] + shift.x,
                host.viewport[1] + shift.y);
    glBindVertexArray(no_vertices.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    check_gl("compositing into the host's framebuffer");
  }
};

HostVolumeRenderer::HostVolumeRenderer() : impl_(std::make_unique<Impl>()) {}

HostVolumeRenderer::~HostVolumeRenderer() = default;

void HostVolumeRenderer::share_volume(std::shared_ptr<const Volume> volume) {
  impl_->context->make_current();
  impl_->renderer.share_volume(std::move(volume));
}

void HostVolumeRenderer::share_volume_part(const Volume& whole, std::shared_ptr<const Volume> samples,
                                           const glm::ivec3& first) {
  impl_->context->make_current();
  VolumePart part;
  part.geometry = volume_geometry(whole);
  part.first = first;
  // The brick ranges of the part's own samples: the bricks it draws sample
  // only these, the others are not drawn.
  const BrickGrid grid = impl_->renderer.brick_grid(whole);
  part.ranges = empty_brick_ranges(grid);
  add_to_brick_ranges(grid, *samples, first, part.ranges);
  part.samples = std::move(samples);
  impl_->renderer.share_volume_part(std::move(part));
}

void HostVolumeRenderer::set_transfer_function(const TransferFunction& tf) {
  impl_->context->make_current();
  impl_->renderer.set_transfer_function(tf);
}

FrameStats HostVolumeRenderer::draw(const HostFrameParams& params) {
  Impl& impl = *impl_;
  impl.context->make_current();
  // A host error left pending would be blamed on lamina's first check.
  while (glGetError() != GL_NO_ERROR) {
  }
  HostGlState host;
  host.save();
  FrameStats stats;
  try {
    RenderParams render = params.render;
    if (params.end_rays_at_host_depth) {
      if (impl.upload_ray_ends(host, params)) render.ray_end_texture = impl.ray_end.id();
    }
    glBindVertexArray(0);
    for (int unit = 0; unit < kUnitsTouched; ++unit) glBindSampler(GLuint(unit), 0);
    stats = impl.renderer.draw(params.camera, render);
    impl.composite(host, params.pixel_shift);
  } catch (...) {
    host.restore();
    throw;
  }
  host.restore();
  return stats;
}

std::string HostVolumeRenderer::describe_context() const {
  const Context& c = *impl_->context;
  return c.gl_version() + ", " + c.gl_renderer() + ", through " + c.platform();
}

}  // namespace lamina
