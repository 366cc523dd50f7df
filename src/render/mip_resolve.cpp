#include "lamina/render/mip_resolve.h"

#include "lamina/render/uniforms.h"

namespace lamina {

void draw_mip_resolve(const Program& program, GLuint maximum_texture, const TransferTexture& transfer,
                      const VertexArray& no_vertices) {
  glUseProgram(program.id());
  set_uniform(program, "u_maximum", 0);
  set_uniform(program, "u_unit_distance", transfer.table().unit_distance);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, maximum_texture);
  transfer.bind(program, 1);
  glDisable(GL_BLEND);
  draw_fullscreen_triangle(no_vertices);
  glBindTexture(GL_TEXTURE_1D, 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, 0);
  glUseProgram(0);
}

}  // namespace lamina
