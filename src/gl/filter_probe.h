// The driver's trilinear filtering of 3D textures, probed on the current
// context: whether GL_LINEAR reads the eight texels it should and mixes them
// as closely as 8-bit weights and results would (GlPaths::volume_filtering
// turns a driver that fails it to filtering in the shader).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <glad/gl.h>

namespace lamina {

// Draws `fragment_source` over a side x side RGBA32F target (one triangle,
// shaders/fullscreen.vert.glsl) with its u_volume on texture unit 0, whatever
// is bound there, `set_uniforms` given the program, and reads the target
// back (RGBA floats, the bottom row first). The probes of the driver's
// texture reads are such draws.
std::vector<float> draw_texture_probe(const std::string& fragment_source, int side,
                                      const std::function<void(GLuint program)>& set_uniforms = {});

struct LinearFilterProbe {
  int reads = 0;                    // points read
  int wrong = 0;                    // reads off their eight texels' mix by more than 1e-3
  double worst = 0;                 // largest |read - mix|
  std::vector<int> wrong_columns;   // the first texel column (x) of the wrong reads, ascending, once each
  bool exact() const { return wrong == 0; }
};

// A 64 x 64 x 4 R16 texture whose neighbouring texels differ, read with
// GL_LINEAR at 64 x 64 points, point (i, j) between texel columns i and
// i + 1, rows j and j + 1 (weights 1/4 of the second on both) and layers 1
// and 2 (1/2), so the reads cross every column and row of the texture and
// every 32-texel tile's faces. The weights are exact in 8 bits, so a
// filter with 8-bit weights (many GPUs') and half-float results is within
// 1e-3 of the mix. Restores the GL state it changes; throws a GL error when it cannot run.
LinearFilterProbe probe_linear_3d_filtering();

}  // namespace lamina
