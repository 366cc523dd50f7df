#include "lamina/render/surface_renderer.h"

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/render/uniforms.h"
#include "lamina/volume/gradient.h"

namespace lamina {

namespace {

// A width x height 2D texture of `internal` format, sampled nearest.
Texture target_texture(GLenum internal, GLenum format, GLenum type, int width, int height) {
  Texture texture = create_texture();
  glBindTexture(GL_TEXTURE_2D, texture.id());
  set_texture_sampling(GL_TEXTURE_2D, GL_NEAREST);
  glTexImage2D(GL_TEXTURE_2D, 0, GLint(internal), width, height, 0, format, type, nullptr);
  glBindTexture(GL_TEXTURE_2D, 0);
  return texture;
}

// The near and far distances along the view that hold every corner of the
// mesh's bounds (a little more, so no surface is clipped); perspective keeps
// near in front of the eye.
glm::dvec2 depth_range(const Camera& camera, const glm::dvec3& lo, const glm::dvec3& hi) {
  double nearest = std::numeric_limits<double>::infinity(), farthest = -nearest;
  for (int corner = 0; corner < 8; ++corner) {
    const glm::dvec3 p(corner & 1 ? hi.x : lo.x, corner & 2 ? hi.y : lo.y, corner & 4 ? hi.z : lo.z);
    const double d = glm::dot(p - camera.eye, camera.forward);
    nearest = std::min(nearest, d);
    farthest = std::max(farthest, d);
  }
  const double margin = 1e-3 * (farthest - nearest) + 1e-6 * std::max(std::abs(farthest), 1.0);
  nearest -= margin;
  farthest += margin;
  if (camera.perspective) nearest = std::max(nearest, 1e-5 * farthest);
  return {nearest, farthest};
}

}  // namespace

void SurfaceRenderer::set_mesh(const surface_mesh& mesh) {
  context_.make_current();
  std::vector<float> interleaved(mesh.positions.size() * 6);
  bounds_min_ = glm::dvec3(std::numeric_limits<double>::infinity());
  bounds_max_ = -bounds_min_;
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const glm::vec3 p = mesh.positions[i], n = i < mesh.normals.size() ? mesh.normals[i] : glm::vec3(0.0f);
    std::copy_n(&p.x, 3, &interleaved[6 * i]);
    std::copy_n(&n.x, 3, &interleaved[6 * i + 3]);
    bounds_min_ = glm::min(bounds_min_, glm::dvec3(p));
    bounds_max_ = glm::max(bounds_max_, glm::dvec3(p));
  }
  if (!vertices_) {
    vertices_ = create_buffer();
    indices_ = create_buffer();
    layout_ = create_interleaved_vertex_array(vertices_, {3, 3});
  }
  glBindBuffer(GL_ARRAY_BUFFER, vertices_.id());
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(interleaved.size() * sizeof(float)), interleaved.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glBindVertexArray(layout_.id());
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, indices_.id());
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(mesh.triangles.size() * sizeof(mesh.triangles[0])),
               mesh.triangles.data(), GL_STATIC_DRAW);
  glBindVertexArray(0);
  index_count_ = int64_t(mesh.triangles.size()) * 3;
  check_gl("uploading the isosurface mesh");
}

void SurfaceRenderer::set_volume(const Volume& volume) {
  context_.make_current();
  gradients_.reset();
  const Capabilities& caps = context_.capabilities();
  if (volume.voxel_count() > kSurfaceGradientVoxels ||
      glm::any(glm::greaterThan(volume.dims, glm::ivec3(caps.max_3d_texture_size))))
    return;
  const std::vector<glm::vec3> g = central_difference_gradients(volume);
  gradients_ = create_texture();
  glBindTexture(GL_TEXTURE_3D, gradients_.id());
  set_texture_sampling(GL_TEXTURE_3D, GL_LINEAR);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexImage3D(GL_TEXTURE_3D, 0, GL_RGB16F, volume.dims.x, volume.dims.y, volume.dims.z, 0, GL_RGB, GL_FLOAT, g.data());
  glBindTexture(GL_TEXTURE_3D, 0);
  check_gl("uploading the isosurface's gradients");
  // Texture coordinates u = D^T (p - origin) / extent (the gradients live in the volume's frame, D^T g in the world's).
  const glm::dmat4 rotation(glm::transpose(volume.direction));
  glm::dmat4 translate(1.0), scale(1.0);
  translate[3] = glm::dvec4(-volume.origin, 1.0);
  for (int a = 0; a < 3; ++a) scale[a][a] = 1.0 / volume.extent()[a];
  world_to_texture_ = scale * rotation * translate;
  world_direction_ = volume.direction;
  gradient_threshold_ = gradient_threshold(volume);
}

void SurfaceRenderer::resize(int width, int height) {
  const Capabilities& caps = context_.capabilities();
  if (width <= 0 || height <= 0 || width > caps.max_texture_size || height > caps.max_texture_size)
    throw_gl("surface", std::to_string(width) + "x" + std::to_string(height) + " is outside the GL texture limit");
  if (framebuffer_ && width == width_ && height == height_) return;
  color_ = target_texture(GL_RGBA32F, GL_RGBA, GL_FLOAT, width, height);
  depth_along_ = target_texture(GL_R32F, GL_RED, GL_FLOAT, width, height);
  depth_buffer_ = target_texture(GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT, width, height);
  framebuffer_ = create_framebuffer(color_, "isosurface target");
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_.id());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, depth_along_.id(), 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth_buffer_.id(), 0);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw_gl("isosurface target", "the colour, view-depth and depth framebuffer is incomplete");
  check_gl("allocating the isosurface target");
  width_ = width;
  height_ = height;
}

void SurfaceRenderer::draw(const Camera& camera, const SurfaceStyle& style, const ShadingParams& shading) {
  context_.make_current();
  resize(camera.width, camera.height);
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_.id());
  const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glDrawBuffers(2, buffers);
  glViewport(0, 0, width_, height_);
  const float transparent[4] = {0, 0, 0, 0};
  const float nothing[4] = {std::numeric_limits<float>::infinity(), 0, 0, 0};
  glClearBufferfv(GL_COLOR, 0, transparent);
  glClearBufferfv(GL_COLOR, 1, nothing);
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
  if (index_count_ > 0) {
    const Program& program = programs_.get({"surface.vert.glsl", "surface.frag.glsl", {}});
    const glm::dvec2 range = depth_range(camera, bounds_min_, bounds_max_);
    glUseProgram(program.id());
    set_uniform(program, "u_view_projection", projection_matrix(camera, range.x, range.y) * view_matrix(camera));
    set_uniform(program, "u_eye", camera.eye);
    set_uniform(program, "u_forward", camera.forward);
    set_uniform(program, "u_perspective", int(camera.perspective));
    set_uniform(program, "u_color", style.color);
    set_uniform(program, "u_shading", glm::dvec4(shading.ambient, shading.diffuse, shading.specular, shading.shininess));
    set_uniform(program, "u_has_gradients", int(bool(gradients_)));
    set_uniform(program, "u_gradients", 0);
    set_uniform(program, "u_world_to_texture", world_to_texture_);
    set_uniform(program, "u_direction", world_direction_);
    set_uniform(program, "u_gradient_threshold", gradient_threshold_);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_3D, gradients_.id());
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glDisable(GL_SCISSOR_TEST);
    glBindVertexArray(layout_.id());
    glDrawElements(GL_TRIANGLES, GLsizei(index_count_), GL_UNSIGNED_INT, nullptr);
    glBindVertexArray(0);
    glBindTexture(GL_TEXTURE_3D, 0);
    glDisable(GL_DEPTH_TEST);
    glUseProgram(0);
  }
  glDrawBuffers(1, buffers);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("drawing the isosurface");
}

void SurfaceRenderer::composite(GLuint volume_color) {
  context_.make_current();
  if (!no_vertices_) no_vertices_ = create_vertex_array();
  output_.begin_frame(context_.capabilities(), width_, height_, FramebufferFormat::rgba32f);
  const Program& program = programs_.get({"fullscreen.vert.glsl", "surface_composite.frag.glsl", {}});
  glUseProgram(program.id());
  set_uniform(program, "u_surface", 0);
  set_uniform(program, "u_volume", 1);
  set_uniform(program, "u_has_volume", int(volume_color != 0));
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, color_.id());
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, volume_color != 0 ? volume_color : color_.id());
  glDisable(GL_BLEND);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_SCISSOR_TEST);
  draw_fullscreen_triangle(no_vertices_);
  glBindTexture(GL_TEXTURE_2D, 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, 0);
  glUseProgram(0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("compositing the volume over the isosurface");
}

}  // namespace lamina
