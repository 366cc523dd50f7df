// The variants of slice3d's shader (shaders/slice3d.frag.glsl): what a frame
// asks of it, as the preprocessor defines the shader is compiled with.
// GL-free, so the table is tested on its own.
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace lamina {

struct Slice3dShaderVariant {
  bool mip = false;                // maximum intensity projection
  bool shading = false;            // gradient shading (SPEC 3)
  bool preintegrated = false;      // pre-integrated slabs
  bool count_samples = false;      // an atomic counter of the samples taken
  bool quantise = false;           // an R8 texture: 8-bit filter weights, as the texture's own filter
  bool part = false;               // a distributed part in one texture, sampled in the whole's texels
  bool terminate = false;          // early ray termination
  bool fetch_termination = false;  // ... through framebuffer fetch
  bool corrected_table = false;    // opacity read from a table corrected for the sample distance
  bool trim_empty = false;         // the fragments' runs drop empty bricks at their ends
  bool trim_cells = false;         // ... in cells finer than bricks
  bool ray_end = false;            // a host's depth ends the rays (RenderParams::ray_end_texture)
  bool table_jumps = false;        // a transfer table with jumps (shaders/transfer_lookup.glsl)
  bool shader_filtering = false;   // trilinear filtering from the eight texels, not GL_LINEAR (gl/context.h, VolumeFiltering)
  glm::ivec3 texel_axes{0, 1, 2};  // the volume axis each texel axis holds (render/volume_texture.h)
};

// The defines of `variant`, in a fixed order (the program cache's key):
// one name per option on, and "TEXEL_AXES abc" (the letters of the volume
// axes in texel order) where the texture is not in the volume's order.
std::vector<std::string> slice3d_shader_defines(const Slice3dShaderVariant& variant);

}  // namespace lamina
