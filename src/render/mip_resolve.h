// The second pass of MIP (SPEC 3): the maximum data value each pixel saw,
// through the transfer function without opacity correction, C = c(m) a(m),
// A = a(m). Shared by every mode that renders MIP by GL_MAX blending.
#pragma once

#include "lamina/gl/resources.h"
#include "lamina/render/transfer_texture.h"

namespace lamina {

// Draws one full-screen triangle with `program` (fullscreen.vert.glsl +
// mip_resolve.frag.glsl) into the bound framebuffer, reading the maxima from
// `maximum_texture` (GL_TEXTURE_2D). `no_vertices` is an empty vertex array.
void draw_mip_resolve(const Program& program, GLuint maximum_texture, const TransferTexture& transfer,
                      const VertexArray& no_vertices);

}  // namespace lamina
