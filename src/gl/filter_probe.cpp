#include "lamina/gl/filter_probe.h"

#include <cmath>
#include <cstdint>
#include <set>

#include "lamina/gl/resources.h"
#include "lamina/gl/shaders.h"

namespace lamina {

namespace {

constexpr int kSide = 64;  // texels along x and y, and pixels of the probe's target
constexpr int kLayers = 4;
// The weights are exact in 8 bits: a filter with 8-bit weights and half-float results is within this.
constexpr double kTolerance = 1e-3;

// The probe's texel (x, y, z): a hash, so no two neighbours are alike.
uint16_t probe_texel(int x, int y, int z) {
  return uint16_t((uint32_t((z * kSide + y) * kSide + x) * 2654435761u) >> 16);
}

// The GL state the probe changes, and its restoration (a host's context keeps its own).
struct SavedState {
  GLint draw_framebuffer = 0, read_framebuffer = 0, program = 0, vertex_array = 0, active_texture = 0;
  GLint texture_3d = 0, unpack_buffer = 0, pack_buffer = 0, unpack_alignment = 4, pack_alignment = 4;
  GLint unpack_row_length = 0, unpack_image_height = 0, unpack_skip_pixels = 0, unpack_skip_rows = 0,
        unpack_skip_images = 0;
  GLint viewport[4] = {0, 0, 0, 0};
  GLboolean enabled[5] = {};
  static constexpr GLenum kCapabilities[5] = {GL_DEPTH_TEST, GL_BLEND, GL_SCISSOR_TEST, GL_CULL_FACE, GL_STENCIL_TEST};

  SavedState() {
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &draw_framebuffer);
    glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read_framebuffer);
    glGetIntegerv(GL_CURRENT_PROGRAM, &program);
    glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &vertex_array);
    glGetIntegerv(GL_ACTIVE_TEXTURE, &active_texture);
    glActiveTexture(GL_TEXTURE0);
    glGetIntegerv(GL_TEXTURE_BINDING_3D, &texture_3d);
    glGetIntegerv(GL_PIXEL_UNPACK_BUFFER_BINDING, &unpack_buffer);
    glGetIntegerv(GL_PIXEL_PACK_BUFFER_BINDING, &pack_buffer);
    glGetIntegerv(GL_UNPACK_ALIGNMENT, &unpack_alignment);
    glGetIntegerv(GL_PACK_ALIGNMENT, &pack_alignment);
    glGetIntegerv(GL_UNPACK_ROW_LENGTH, &unpack_row_length);
    glGetIntegerv(GL_UNPACK_IMAGE_HEIGHT, &unpack_image_height);
    glGetIntegerv(GL_UNPACK_SKIP_PIXELS, &unpack_skip_pixels);
    glGetIntegerv(GL_UNPACK_SKIP_ROWS, &unpack_skip_rows);
    glGetIntegerv(GL_UNPACK_SKIP_IMAGES, &unpack_skip_images);
    glGetIntegerv(GL_VIEWPORT, viewport);
    for (int i = 0; i < 5; ++i) {
      enabled[i] = glIsEnabled(kCapabilities[i]);
      glDisable(kCapabilities[i]);
    }
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    for (GLenum p : {GL_UNPACK_ROW_LENGTH, GL_UNPACK_IMAGE_HEIGHT, GL_UNPACK_SKIP_PIXELS, GL_UNPACK_SKIP_ROWS,
                     GL_UNPACK_SKIP_IMAGES})
      glPixelStorei(p, 0);
  }
  ~SavedState() {
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(draw_framebuffer));
    glBindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(read_framebuffer));
    glUseProgram(GLuint(program));
    glBindVertexArray(GLuint(vertex_array));
    glBindTexture(GL_TEXTURE_3D, GLuint(texture_3d));
    glActiveTexture(GLenum(active_texture));
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, GLuint(unpack_buffer));
    glBindBuffer(GL_PIXEL_PACK_BUFFER, GLuint(pack_buffer));
    glPixelStorei(GL_UNPACK_ALIGNMENT, unpack_alignment);
    glPixelStorei(GL_PACK_ALIGNMENT, pack_alignment);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, unpack_row_length);
    glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, unpack_image_height);
    glPixelStorei(GL_UNPACK_SKIP_PIXELS, unpack_skip_pixels);
    glPixelStorei(GL_UNPACK_SKIP_ROWS, unpack_skip_rows);
    glPixelStorei(GL_UNPACK_SKIP_IMAGES, unpack_skip_images);
    glViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
    for (int i = 0; i < 5; ++i)
      if (enabled[i]) glEnable(kCapabilities[i]);
  }
};

constexpr const char* kProbeShader = R"(#version 330 core
uniform sampler3D u_volume;
out vec4 c;
void main() {
  // Pixel (i, j): a quarter of the way from texel (i, j) to (i + 1, j + 1), mid-way between layers 1 and 2.
  vec3 texel = vec3(floor(gl_FragCoord.xy) + 0.75, 2.0);
  c = vec4(texture(u_volume, texel / vec3(textureSize(u_volume, 0))).r, 0.0, 0.0, 1.0);
}
)";

}  // namespace

std::vector<float> draw_texture_probe(const std::string& fragment_source, int side,
                                      const std::function<void(GLuint program)>& set_uniforms) {
  Texture color = create_texture();
  glBindTexture(GL_TEXTURE_2D, color.id());
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, side, side, 0, GL_RGBA, GL_FLOAT, nullptr);
  glBindTexture(GL_TEXTURE_2D, 0);
  const Framebuffer framebuffer = create_framebuffer(color, "a texture probe");
  glViewport(0, 0, side, side);
  const Shader vertex = compile_shader(GL_VERTEX_SHADER, "fullscreen.vert.glsl", shader_source("fullscreen.vert.glsl"));
  const Shader fragment = compile_shader(GL_FRAGMENT_SHADER, "texture_probe.frag", fragment_source);
  const Program program = link_program(vertex, fragment, "a texture probe");
  const VertexArray none = create_vertex_array();
  glUseProgram(program.id());
  glUniform1i(glGetUniformLocation(program.id(), "u_volume"), 0);
  if (set_uniforms) set_uniforms(program.id());
  draw_fullscreen_triangle(none);
  std::vector<float> pixels(size_t(side) * side * 4);
  glReadPixels(0, 0, side, side, GL_RGBA, GL_FLOAT, pixels.data());
  check_gl("drawing a texture probe");
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return pixels;
}

LinearFilterProbe probe_linear_3d_filtering() {
  const SavedState saved;
  std::vector<uint16_t> texels(size_t(kSide) * kSide * kLayers);
  for (int z = 0; z < kLayers; ++z)
    for (int y = 0; y < kSide; ++y)
      for (int x = 0; x < kSide; ++x) texels[(size_t(z) * kSide + y) * kSide + x] = probe_texel(x, y, z);
  Texture volume = create_texture();
  glBindTexture(GL_TEXTURE_3D, volume.id());
  set_texture_sampling(GL_TEXTURE_3D, GL_LINEAR);
  glTexImage3D(GL_TEXTURE_3D, 0, GL_R16, kSide, kSide, kLayers, 0, GL_RED, GL_UNSIGNED_SHORT, texels.data());
  const std::vector<float> read = draw_texture_probe(kProbeShader, kSide);
  check_gl("probing the driver's 3D texture filtering");

  // The trilinear mix of each point's eight texels.
  LinearFilterProbe probe;
  std::set<int> columns;
  for (int j = 0; j < kSide; ++j)
    for (int i = 0; i < kSide; ++i) {
      double mix = 0;
      for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx) {
            const int x = std::min(i + dx, kSide - 1), y = std::min(j + dy, kSide - 1);
            mix += 0.5 * (dy ? 0.25 : 0.75) * (dx ? 0.25 : 0.75) * probe_texel(x, y, 1 + dz) / 65535.0;
          }
      const double error = std::abs(double(read[(size_t(j) * kSide + i) * 4]) - mix);
      ++probe.reads;
      probe.worst = std::max(probe.worst, error);
      if (error > kTolerance) {
        ++probe.wrong;
        columns.insert(i);
      }
    }
  probe.wrong_columns.assign(columns.begin(), columns.end());
  return probe;
}

}  // namespace lamina
