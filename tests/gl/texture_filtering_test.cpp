// The driver's texture filtering as lamina's shaders meet it (docs/portable-gl.md):
// a texture that steps from 0 to 1 between two texels, read at 4096
// sub-texel positions, where the value read is the filter's weight of the
// second texel and shows how many bits of sub-texel weight the driver keeps
// (llvmpipe: 8 for R8, floats otherwise; softpipe: floats); and a constant
// 3D texture, which must read its constant everywhere.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <iostream>
#include <set>
#include <vector>

#include <glm/vec3.hpp>
#include <utility>

#include "lamina/gl/context.h"
#include "lamina/gl/resources.h"
#include "lamina/gl/shaders.h"

namespace lamina {
namespace {

// Draws `fragment` (u_volume on texture unit 0, the texture bound there)
// over a 64 x 64 RGBA32F target, `set_uniforms` given the program, and reads
// the target back.
std::vector<float> draw_probe(const std::string& fragment_source, const std::function<void(GLuint)>& set_uniforms) {
  constexpr int kN = 64;
  Texture color = create_texture();
  glBindTexture(GL_TEXTURE_2D, color.id());
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, kN, kN, 0, GL_RGBA, GL_FLOAT, nullptr);
  const Framebuffer framebuffer = create_framebuffer(color, "texture probe");
  glViewport(0, 0, kN, kN);
  const Shader vertex = compile_shader(GL_VERTEX_SHADER, "fullscreen.vert.glsl", shader_source("fullscreen.vert.glsl"));
  const Shader fragment = compile_shader(GL_FRAGMENT_SHADER, "texture_probe.frag", fragment_source);
  const Program program = link_program(vertex, fragment, "texture probe");
  const VertexArray none = create_vertex_array();
  glUseProgram(program.id());
  glUniform1i(glGetUniformLocation(program.id(), "u_volume"), 0);
  set_uniforms(program.id());
  glBindVertexArray(none.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  std::vector<float> pixels(size_t(kN * kN * 4));
  glReadPixels(0, 0, kN, kN, GL_RGBA, GL_FLOAT, pixels.data());
  check_gl("probing a texture");
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return pixels;
}

struct FilterProbe {
  double worst = 0;   // largest |weight - fraction|
  int levels = 0;     // distinct weights seen
};

// One position a pixel: fraction (y * 64 + x) / 4096.
FilterProbe probe_filter(GLenum target, GLenum internal_format, GLenum type, int width, int edge) {
  // Texels 0 but for 1 from texel `edge` on: the filter between texels
  // edge - 1 and edge reads the second's weight.
  Texture volume = create_texture();
  glBindTexture(target, volume.id());
  set_texture_sampling(target, GL_LINEAR);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  std::vector<float> f32(size_t(width) * 4, 0.0f);
  std::vector<uint16_t> u16(size_t(width), 0);
  std::vector<uint8_t> u8(size_t(width), 0);
  for (int i = edge; i < width; i++) {
    for (int c = 0; c < 4; c++) f32[size_t(i) * 4 + c] = 1.0f;
    u16[size_t(i)] = 65535;
    u8[size_t(i)] = 255;
  }
  const void* data = type == GL_FLOAT ? static_cast<const void*>(f32.data())
                     : type == GL_UNSIGNED_SHORT ? static_cast<const void*>(u16.data()) : u8.data();
  const GLenum format = type == GL_FLOAT ? GL_RGBA : GL_RED;
  if (target == GL_TEXTURE_1D) glTexImage1D(target, 0, GLint(internal_format), width, 0, format, type, data);
  else glTexImage3D(target, 0, GLint(internal_format), width, 1, 1, 0, format, type, data);
  const std::string sampler = target == GL_TEXTURE_1D ? "sampler1D" : "sampler3D";
  const std::string point = target == GL_TEXTURE_1D ? "x" : "vec3(x, 0.5, 0.5)";
  const std::vector<float> pixels = draw_probe("#version 330 core\nuniform " + sampler + R"( u_volume;
uniform float u_width;
uniform float u_edge;
out vec4 c;
void main() {
  float f = (floor(gl_FragCoord.y) * 64.0 + floor(gl_FragCoord.x)) / 4096.0;
  // The point a fraction f from the centre of texel edge - 1 to the next.
  float x = (u_edge - 0.5 + f) / u_width;
  c = vec4(texture(u_volume, )" + point + R"().r, f, 0.0, 1.0);
})",
                                                 [&](GLuint program) {
                                                   glUniform1f(glGetUniformLocation(program, "u_width"), float(width));
                                                   glUniform1f(glGetUniformLocation(program, "u_edge"), float(edge));
                                                 });
  FilterProbe probe;
  std::set<float> weights;
  for (size_t i = 0; i < pixels.size(); i += 4) {
    probe.worst = std::max(probe.worst, std::abs(double(pixels[i]) - double(pixels[i + 1])));
    weights.insert(pixels[i]);
  }
  probe.levels = int(weights.size());
  return probe;
}

struct ProbeCase {
  const char* name;
  GLenum target, format, type;
  int width, edge;
};

TEST(TextureFiltering, SubTexelWeights) {
  auto context = create_offscreen_context(Backend::egl);
  const ProbeCase cases[] = {{"3D R8, 2 texels", GL_TEXTURE_3D, GL_R8, GL_UNSIGNED_BYTE, 2, 1},
                             {"3D R8, 256 texels, at 128", GL_TEXTURE_3D, GL_R8, GL_UNSIGNED_BYTE, 256, 128},
                             {"3D R8, 256 texels, at 64", GL_TEXTURE_3D, GL_R8, GL_UNSIGNED_BYTE, 256, 64},
                             {"3D R8, 256 texels, at 61", GL_TEXTURE_3D, GL_R8, GL_UNSIGNED_BYTE, 256, 61},
                             {"3D R16, 256 texels, at 64", GL_TEXTURE_3D, GL_R16, GL_UNSIGNED_SHORT, 256, 64},
                             {"3D R32F, 256 texels, at 64", GL_TEXTURE_3D, GL_R32F, GL_FLOAT, 256, 64},
                             {"1D RGBA32F, 256 texels", GL_TEXTURE_1D, GL_RGBA32F, GL_FLOAT, 256, 128},
                             {"1D RGBA32F, 4096 texels", GL_TEXTURE_1D, GL_RGBA32F, GL_FLOAT, 4096, 2048}};
  for (const ProbeCase& c : cases) {
    const FilterProbe p = probe_filter(c.target, c.format, c.type, c.width, c.edge);
    std::cout << context->gl_renderer() << " " << c.name << ": " << p.levels << " distinct weights over 4096 positions, "
              << "worst |weight - fraction| " << p.worst << "\n";
    EXPECT_GE(p.levels, 256) << c.name;
  }
}

// A constant 3D texture reads its constant everywhere, whatever the format:
// 64 x 64 x 8 texels, read at 64 x 64 points across the whole x range at
// every texel row y and mid-way between two layers. The smallest and largest
// value read (1 is exact); the position of the first wrong one.
struct ConstantProbe {
  float lo = 1, hi = 1;
  int wrong = 0;
  float first_wrong_x = -1;  // in texels
};

ConstantProbe probe_constant(GLenum internal_format, GLenum type, glm::ivec3 size, float x0) {
  Texture volume = create_texture();
  glBindTexture(GL_TEXTURE_3D, volume.id());
  set_texture_sampling(GL_TEXTURE_3D, GL_LINEAR);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  const size_t n = size_t(size.x) * size.y * size.z;
  std::vector<uint8_t> u8(n, 255);
  std::vector<uint16_t> u16(n, 65535);
  glTexImage3D(GL_TEXTURE_3D, 0, GLint(internal_format), size.x, size.y, size.z, 0, GL_RED, type,
               type == GL_UNSIGNED_BYTE ? static_cast<const void*>(u8.data()) : u16.data());
  const std::vector<float> pixels = draw_probe(R"(#version 330 core
uniform sampler3D u_volume;
uniform vec3 u_size;
uniform float u_x0;
out vec4 c;
void main() {
  // x: 0.25 texel steps from texel x0 (column 0) over 16 texels and on per row, y: the row's texel centre, z mid-way.
  float x = u_x0 + floor(gl_FragCoord.x) * 0.25 + floor(gl_FragCoord.y) * (0.25 / 64.0);
  vec3 t = vec3(x, floor(gl_FragCoord.y) + 0.5, u_size.z * 0.5) / u_size;
  c = vec4(texture(u_volume, t).r, x, 0.0, 1.0);
})",
                                                 [&](GLuint program) {
                                                   glUniform3f(glGetUniformLocation(program, "u_size"), float(size.x),
                                                               float(size.y), float(size.z));
                                                   glUniform1f(glGetUniformLocation(program, "u_x0"), x0);
                                                 });
  ConstantProbe probe;
  for (size_t i = 0; i < pixels.size(); i += 4) {
    probe.lo = std::min(probe.lo, pixels[i]);
    probe.hi = std::max(probe.hi, pixels[i]);
    if (std::abs(pixels[i] - 1.0f) > 1e-6f) {
      if (probe.wrong++ == 0) probe.first_wrong_x = pixels[i + 1];
    }
  }
  return probe;
}

TEST(TextureFiltering, AConstantTextureReadsItsConstant) {
  auto context = create_offscreen_context(Backend::egl);
  for (const auto& [name, format, type] : {std::tuple{"R8", GL_R8, GLenum(GL_UNSIGNED_BYTE)},
                                           std::tuple{"R16", GL_R16, GLenum(GL_UNSIGNED_SHORT)}}) {
    for (const auto& [size, x0] : {std::pair{glm::ivec3(64, 64, 8), 16.0f}, std::pair{glm::ivec3(256, 64, 16), 56.0f},
                                   std::pair{glm::ivec3(256, 256, 128), 56.0f}}) {
      const ConstantProbe p = probe_constant(format, type, size, x0);
      std::cout << context->gl_renderer() << " " << name << " " << size.x << "x" << size.y << "x" << size.z
                << ": values read " << p.lo << " to " << p.hi << ", " << p.wrong << " of 4096 wrong, the first at texel x "
                << p.first_wrong_x << "\n";
      EXPECT_EQ(p.wrong, 0) << name << " " << size.x << "x" << size.y << "x" << size.z;
    }
  }
}

}  // namespace
}  // namespace lamina
