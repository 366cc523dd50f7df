// The driver's texture filtering as lamina's shaders meet it (docs/portable-gl.md):
// a texture that steps from 0 to 1 between two texels, read at 4096
// sub-texel positions, where the value read is the filter's weight of the
// second texel and shows how many bits of sub-texel weight the driver keeps
// (llvmpipe: 8 for R8, floats otherwise; softpipe: floats); a constant
// 3D texture, which must read its constant everywhere; and a texture whose
// texels all differ, where softpipe reads a wrong texel across its texture
// cache's tile columns, and the probe that sends such a driver to filtering
// in the shader (gl/filter_probe.h).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <iostream>
#include <set>
#include <vector>

#include <glm/vec3.hpp>
#include <utility>

#include "lamina/common/error.h"
#include "lamina/gl/context.h"
#include "lamina/gl/filter_probe.h"
#include "lamina/gl/resources.h"
#include "lamina/gl/shaders.h"

namespace lamina {
namespace {

// Draws `fragment` over a 64 x 64 target and reads it back (gl/filter_probe.h).
std::vector<float> draw_probe(const std::string& fragment_source, const std::function<void(GLuint)>& set_uniforms) {
  return draw_texture_probe(fragment_source, 64, set_uniforms);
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

// A 3D texture whose texels all differ (64 x 64 x 4, R16, the hash below),
// read with GL_LINEAR a quarter of the way from texel (x, y, 1) to (x + 1,
// y, 1) and mid-way to layer 2, one read a pixel: softpipe's read between
// texel columns 31 and 32 is the mix with texel (32, y, 1) replaced by (0, y,
// 2). Its texture cache holds 32 x 32-texel tiles of one layer, direct
// mapped, and the eight texels' pointers point into it: fetching tile (0, 0,
// layer 2) evicts tile (1, 0, layer 1), which texel (32, y, 1) was read from
// a moment before. Every read between two layers whose texels straddle a
// tile column is wrong there, whatever the format; constant or one-layer
// textures do not show it.
struct TileColumnRead {
  double read = 0, trilinear = 0, with_the_evicted_texel = 0;
};

std::vector<TileColumnRead> reads_between_columns(int x) {
  constexpr int kW = 64, kH = 64, kD = 4;
  std::vector<uint16_t> texels(size_t(kW) * kH * kD);
  for (size_t i = 0; i < texels.size(); ++i) texels[i] = uint16_t((uint32_t(i) * 2654435761u) >> 16);
  auto texel = [&](int tx, int ty, int tz) { return texels[(size_t(tz) * kH + ty) * kW + tx] / 65535.0; };
  Texture volume = create_texture();
  glBindTexture(GL_TEXTURE_3D, volume.id());
  set_texture_sampling(GL_TEXTURE_3D, GL_LINEAR);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage3D(GL_TEXTURE_3D, 0, GL_R16, kW, kH, kD, 0, GL_RED, GL_UNSIGNED_SHORT, texels.data());
  const std::vector<float> pixels = draw_probe(R"(#version 330 core
uniform sampler3D u_volume;
uniform float u_x;
out vec4 c;
void main() {
  vec3 t = vec3(u_x + 0.75, floor(gl_FragCoord.y) + 0.5, 2.0) / vec3(textureSize(u_volume, 0));
  c = vec4(texture(u_volume, t).r, 0.0, 0.0, 1.0);
})",
                                               [&](GLuint program) { glUniform1f(glGetUniformLocation(program, "u_x"), float(x)); });
  std::vector<TileColumnRead> reads;
  for (int y = 0; y < kH; ++y) {
    TileColumnRead r;
    r.read = pixels[size_t(y * 64) * 4];
    r.trilinear = 0.5 * (0.75 * texel(x, y, 1) + 0.25 * texel(x + 1, y, 1) + 0.75 * texel(x, y, 2) + 0.25 * texel(x + 1, y, 2));
    r.with_the_evicted_texel = r.trilinear + 0.5 * 0.25 * (texel(x / 32 * 32, y, 2) - texel(x + 1, y, 1));
    reads.push_back(r);
  }
  return reads;
}

TEST(TextureFiltering, SoftpipeReadsAWrongTexelAcrossItsTileColumns) {
  auto context = create_offscreen_context(Backend::egl);
  const bool softpipe = context->gl_renderer().find("softpipe") != std::string::npos;
  for (int x : {30, 31, 32}) {
    double off_trilinear = 0, off_evicted = 0;
    for (const TileColumnRead& r : reads_between_columns(x)) {
      off_trilinear = std::max(off_trilinear, std::abs(r.read - r.trilinear));
      off_evicted = std::max(off_evicted, std::abs(r.read - r.with_the_evicted_texel));
    }
    std::cout << context->gl_renderer() << ": reads between texel columns " << x << " and " << x + 1
              << ": farthest from the trilinear mix " << off_trilinear << ", from the mix with the evicted texel "
              << off_evicted << "\n";
    if (softpipe && x == 31) {
      EXPECT_GT(off_trilinear, 0.05) << "softpipe's tile cache no longer evicts: VolumeFiltering::probe may keep its filter";
      EXPECT_LT(off_evicted, 1e-5);
    } else {
      EXPECT_LT(off_trilinear, 1e-5) << "between texel columns " << x << " and " << x + 1;
    }
  }
}

// probe_linear_3d_filtering finds that defect, and nothing on llvmpipe; the
// context takes the shader's filtering where it finds it, or as forced.
TEST(TextureFiltering, TheProbeChoosesTheShadersFilteringWhereTheDriverErrs) {
  auto context = create_offscreen_context(Backend::egl);
  const LinearFilterProbe probe = probe_linear_3d_filtering();
  std::cout << context->gl_renderer() << ": " << probe.wrong << " of " << probe.reads << " probe reads wrong, worst "
            << probe.worst << ", in texel columns";
  for (int x : probe.wrong_columns) std::cout << " " << x;
  std::cout << "\n";
  EXPECT_EQ(probe.reads, 64 * 64);
  if (context->gl_renderer().find("softpipe") != std::string::npos) {
    EXPECT_EQ(probe.wrong_columns, std::vector<int>{31});
    EXPECT_GE(probe.wrong, 48);  // of 64: a wrong texel near the right one's value passes
  } else if (context->gl_renderer().find("llvmpipe") != std::string::npos) {
    EXPECT_TRUE(probe.exact());
    EXPECT_LT(probe.worst, 1e-5);  // R16: float weights and results
  }
  EXPECT_EQ(context->shader_filtering(), !probe.exact());
  GlPaths paths;
  paths.volume_filtering = VolumeFiltering::shader;
  context->set_paths(paths);
  EXPECT_TRUE(context->shader_filtering());
  paths.volume_filtering = VolumeFiltering::driver;
  context->set_paths(paths);
  EXPECT_FALSE(context->shader_filtering());
  EXPECT_EQ(parse_volume_filtering("shader", "--volume-filtering"), VolumeFiltering::shader);
  EXPECT_THROW(parse_volume_filtering("linear", "--volume-filtering"), Error);
}

}  // namespace
}  // namespace lamina
