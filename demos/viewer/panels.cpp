#include "panels.h"

#include <algorithm>
#include <cstddef>
#include <glm/gtc/type_ptr.hpp>
#include <vector>

#include "lamina/geometry/camera.h"

namespace lamina {

namespace {

// GL viewports count rows from the bottom of the framebuffer.
void set_viewport(const Rect& r, int framebuffer_height) {
  glViewport(r.x, framebuffer_height - r.y - r.height, r.width, r.height);
}

GLint uniform(const Program& program, const char* name) { return glGetUniformLocation(program.id(), name); }

void set_vec3(const Program& p, const char* name, const glm::dvec3& v) {
  glUniform3f(uniform(p, name), float(v.x), float(v.y), float(v.z));
}

struct LineVertex {
  glm::vec3 position;
  glm::vec3 color;
};

}  // namespace

PanelPainter::PanelPainter()
    : image_program_(build_program({"viewer_panel.vert.glsl", "viewer_image.frag.glsl", {}})),
      slice_program_(build_program({"viewer_panel.vert.glsl", "viewer_slice.frag.glsl", {}})),
      line_program_(build_program({"viewer_line.vert.glsl", "viewer_line.frag.glsl", {}})),
      no_vertices_(create_vertex_array()),
      line_vertices_(create_vertex_array()),
      line_buffer_(create_buffer()) {
  glBindVertexArray(line_vertices_.id());
  glBindBuffer(GL_ARRAY_BUFFER, line_buffer_.id());
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(LineVertex), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(LineVertex),
                        reinterpret_cast<const void*>(offsetof(LineVertex, color)));
  glBindVertexArray(0);
  check_gl("creating the viewer's panel programs");
}

void PanelPainter::set_volume(const Volume& volume, const Capabilities& caps) {
  volume_.reset();
  volume_ = upload_volume_texture(volume, caps);
}

void PanelPainter::draw_image(unsigned texture, glm::ivec2 image_size, const Rect& panel, const glm::vec3& background,
                              int framebuffer_height) {
  set_viewport(panel, framebuffer_height);
  glDisable(GL_BLEND);
  glUseProgram(image_program_.id());
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, texture);
  glUniform1i(uniform(image_program_, "u_image"), 0);
  glUniform2i(uniform(image_program_, "u_origin"), panel.x, framebuffer_height - panel.y - panel.height);
  glUniform2i(uniform(image_program_, "u_panel_size"), panel.width, panel.height);
  glUniform2i(uniform(image_program_, "u_image_size"), image_size.x, image_size.y);
  set_vec3(image_program_, "u_background", background);
  draw_fullscreen_triangle(no_vertices_);
  check_gl("drawing the 3D view");
}

void PanelPainter::draw_slice(const SliceGeometry& g, const Rect& panel, const glm::dvec3& crosshair,
                              const WindowLevel& wl, int framebuffer_height) {
  if (!volume_) return;
  set_viewport(panel, framebuffer_height);
  glDisable(GL_BLEND);
  const Program& p = slice_program_;
  glUseProgram(p.id());
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_3D, volume_->texture.id());
  glUniform1i(uniform(p, "u_volume"), 0);
  glUniform1f(uniform(p, "u_value_scale"), float(volume_->value_scale));
  glUniform1f(uniform(p, "u_value_offset"), float(volume_->value_offset));
  glUniform1f(uniform(p, "u_low"), float(wl.level - 0.5 * wl.window));
  glUniform1f(uniform(p, "u_window"), float(wl.window));
  // The picture's rectangle in panel uv (y up).
  const Rect& im = g.image;
  glUniform4f(uniform(p, "u_image"), float(im.x - panel.x) / float(panel.width),
              float(panel.y + panel.height - im.y - im.height) / float(panel.height),
              float(im.width) / float(panel.width), float(im.height) / float(panel.height));
  glUniform2f(uniform(p, "u_panel_pixels"), float(panel.width), float(panel.height));
  glm::dvec3 t0(0.0), du(0.0), dv(0.0);
  t0[g.fixed] = crosshair[g.fixed];
  du[g.u] = 1;
  dv[g.v] = 1;
  set_vec3(p, "u_t0", t0);
  set_vec3(p, "u_du", du);
  set_vec3(p, "u_dv", dv);
  glUniform2f(uniform(p, "u_cross"), float(crosshair[g.u]), float(crosshair[g.v]));
  set_vec3(p, "u_color_u", kAxisColors[size_t(g.u)]);
  set_vec3(p, "u_color_v", kAxisColors[size_t(g.v)]);
  set_vec3(p, "u_color_frame", kAxisColors[size_t(g.fixed)]);
  draw_fullscreen_triangle(no_vertices_);
  check_gl("drawing a slice panel");
}

void PanelPainter::draw_plane_outlines(const Volume& volume, const Camera& camera, const glm::dvec3& crosshair,
                                       const Rect& panel, int framebuffer_height) {
  std::vector<LineVertex> vertices;
  const glm::dvec3 extent = volume.extent();
  for (int fixed = 0; fixed < 3; ++fixed) {
    const int u = (fixed + 1) % 3, v = (fixed + 2) % 3;
    // The plane's four corners in texture coordinates, then in world space.
    glm::dvec3 corners[4];
    for (int c = 0; c < 4; ++c) {
      glm::dvec3 t(0.0);
      t[fixed] = crosshair[fixed];
      t[u] = (c == 1 || c == 2) ? 1.0 : 0.0;
      t[v] = c >= 2 ? 1.0 : 0.0;
      corners[c] = volume_to_world(volume, t * extent);
    }
    for (int c = 0; c < 4; ++c) {
      vertices.push_back({glm::vec3(corners[c]), kAxisColors[size_t(fixed)]});
      vertices.push_back({glm::vec3(corners[(c + 1) % 4]), kAxisColors[size_t(fixed)]});
    }
  }
  // Near and far enclose the box's bounding sphere (clamped in front of a
  // perspective eye); lines are drawn over the volume without depth.
  const double radius = 0.5 * glm::length(extent);
  const double distance = glm::dot(camera.center - camera.eye, camera.forward);
  const double near_distance = std::max(distance - 1.5 * radius, 1e-3 * radius);
  const glm::mat4 view_projection(projection_matrix(camera, near_distance, distance + 1.5 * radius) *
                                  view_matrix(camera));

  set_viewport(panel, framebuffer_height);
  glDisable(GL_BLEND);
  glUseProgram(line_program_.id());
  glUniformMatrix4fv(uniform(line_program_, "u_view_projection"), 1, GL_FALSE, glm::value_ptr(view_projection));
  glBindVertexArray(line_vertices_.id());
  glBindBuffer(GL_ARRAY_BUFFER, line_buffer_.id());
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(LineVertex)), vertices.data(), GL_STREAM_DRAW);
  glDrawArrays(GL_LINES, 0, GLsizei(vertices.size()));
  glBindVertexArray(0);
  check_gl("drawing the slice planes in the 3D view");
}

}  // namespace lamina
