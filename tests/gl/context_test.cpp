// The GL layer on real OSMesa and EGL contexts (llvmpipe here, a GPU where there is one).
#include <gtest/gtest.h>

#include <functional>
#include <iostream>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/gl/context.h"
#include "lamina/gl/resources.h"
#include "lamina/gl/shaders.h"
#include "support/test_support.h"

namespace lamina {
namespace {

class ContextTest : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override { context = create_offscreen_context(GetParam()); }
  std::unique_ptr<Context> context;
};

// A w x h RGBA32F texture in a framebuffer, bound for drawing.
struct Target {
  Texture color;
  Framebuffer framebuffer;
  Target(int w, int h) {
    color = create_texture();
    glBindTexture(GL_TEXTURE_2D, color.id());
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, w, h, 0, GL_RGBA, GL_FLOAT, nullptr);
    framebuffer = create_framebuffer(color, "test target");
    glViewport(0, 0, w, h);
  }
};

std::vector<float> read_rgba(int w, int h) {
  std::vector<float> pixels(size_t(w * h * 4), -1.0f);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, pixels.data());
  check_gl("glReadPixels");
  return pixels;
}

TEST_P(ContextTest, GivesCoreProfileWithCapabilities) {
  EXPECT_EQ(context->backend(), GetParam());
  const Capabilities& caps = context->capabilities();
  EXPECT_TRUE(caps.at_least(3, 3)) << context->gl_version();
  EXPECT_FALSE(context->gl_renderer().empty());
  EXPECT_FALSE(context->gl_version().empty());
  EXPECT_GE(caps.max_3d_texture_size, 256);
  EXPECT_GE(caps.max_texture_size, 1024);
  EXPECT_GT(caps.max_viewport_width, 0);
  EXPECT_TRUE(caps.rgba32f_renderable);
  EXPECT_TRUE(caps.rgba16f_renderable);
  // A core profile, as both backends ask for.
  GLint mask = 0;
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &mask);
  EXPECT_TRUE(mask & GL_CONTEXT_CORE_PROFILE_BIT);
  std::cout << to_string(GetParam()) << " " << context->platform() << ": " << context->gl_renderer() << ", "
            << context->gl_version() << ", 3D textures up to " << caps.max_3d_texture_size
            << ", KHR_debug " << caps.khr_debug << "\n";
}

TEST_P(ContextTest, ClearsAFloatFramebufferThroughTheLoader) {
  // A loader pointed at the wrong library makes GL calls that do nothing; the
  // clear colour coming back proves the calls reach the context.
  Target target(8, 4);
  glClearColor(0.25f, 0.5f, 0.75f, 0.125f);
  glClear(GL_COLOR_BUFFER_BIT);
  const std::vector<float> pixels = read_rgba(8, 4);
  for (size_t i = 0; i < pixels.size(); i += 4) {
    ASSERT_EQ(pixels[i], 0.25f);
    ASSERT_EQ(pixels[i + 1], 0.5f);
    ASSERT_EQ(pixels[i + 2], 0.75f);
    ASSERT_EQ(pixels[i + 3], 0.125f);
  }
}

TEST_P(ContextTest, DrawsWithAnEmbeddedProgram) {
  Target target(16, 16);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT);
  const Shader vertex = compile_shader(GL_VERTEX_SHADER, "fullscreen.vert.glsl", shader_source("fullscreen.vert.glsl"));
  const Shader fragment = compile_shader(GL_FRAGMENT_SHADER, "test.frag",
                                         "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(gl_FragCoord.xy, 1, 1); }\n");
  const Program program = link_program(vertex, fragment, "test");
  const VertexArray none = create_vertex_array();
  glUseProgram(program.id());
  glBindVertexArray(none.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  check_gl("drawing");
  const std::vector<float> pixels = read_rgba(16, 16);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      const float* p = &pixels[size_t((y * 16 + x) * 4)];
      ASSERT_EQ(p[0], x + 0.5f);
      ASSERT_EQ(p[1], y + 0.5f);
    }
}

TEST_P(ContextTest, EveryEmbeddedProgramCompilesAndLinks) {
  for (const std::string define : {"", "SHADING", "MIP"}) {
    ProgramSource source{"slice3d.vert.glsl", "slice3d.frag.glsl", {}};
    if (!define.empty()) source.defines.push_back(define);
    EXPECT_NO_THROW(build_program(source)) << define;
  }
  EXPECT_NO_THROW(build_program({"fullscreen.vert.glsl", "mip_resolve.frag.glsl", {}}));
}

TEST_P(ContextTest, ShaderErrorsCarryTheNameAndTheLog) {
  std::string message;
  EXPECT_EQ(test::error_kind([] { compile_shader(GL_FRAGMENT_SHADER, "broken.frag", "#version 330 core\nvoid main() { x = 1; }\n"); },
                       &message),
            int(ErrorKind::gl));
  EXPECT_NE(message.find("broken.frag"), std::string::npos) << message;
  EXPECT_NE(message.find("does not compile"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << "error message spans lines";
  EXPECT_GT(message.size(), std::string("broken.frag: does not compile: ").size()) << "no info log";
  EXPECT_EQ(test::error_kind([] { shader_source("no_such.glsl"); }), int(ErrorKind::gl));
  EXPECT_NO_THROW(check_gl("after a failed compile"));
}

// Shared functions come in through #include lines, resolved before compiling:
// each shader gets one copy, and the #version line stays first.
TEST(Shaders, IncludesAreResolvedOnce) {
  for (const char* name : {"slice3d.frag.glsl", "slice2d.frag.glsl", "splat.frag.glsl", "splat_sheet.frag.glsl"}) {
    const std::string source = shader_source(name);
    EXPECT_EQ(source.find("\n#include"), std::string::npos) << name;
    const size_t first = source.find("float opacity(");
    ASSERT_NE(first, std::string::npos) << name;
    EXPECT_EQ(source.find("float opacity(", first + 1), std::string::npos) << name;
    EXPECT_EQ(source.rfind("#version", 0), 0u) << name;
  }
}

TEST_P(ContextTest, CheckGlReportsErrorsOnce) {
  glEnable(0x7fff);  // not a capability: GL_INVALID_ENUM
  std::string message;
  EXPECT_EQ(test::error_kind([] { check_gl("glEnable(0x7fff)"); }, &message), int(ErrorKind::gl));
  EXPECT_NE(message.find("glEnable(0x7fff)"), std::string::npos) << message;
  EXPECT_NE(message.find("GL_INVALID_ENUM"), std::string::npos) << message;
  if (context->capabilities().khr_debug) {
    EXPECT_NE(message.find(";"), std::string::npos) << "no KHR_debug message: " << message;
  }
  EXPECT_NO_THROW(check_gl("nothing wrong since"));
}

TEST_P(ContextTest, IncompleteFramebufferIsAnError) {
  Texture empty = create_texture();
  glBindTexture(GL_TEXTURE_2D, empty.id());  // a name with no storage: an incomplete attachment
  std::string message;
  EXPECT_EQ(test::error_kind([&] { create_framebuffer(empty, "storage-less target"); }, &message), int(ErrorKind::gl));
  EXPECT_NE(message.find("storage-less target"), std::string::npos) << message;
  EXPECT_NO_THROW(check_gl("after the incomplete framebuffer"));
}

TEST_P(ContextTest, ObjectsAreMoveOnlyOwners) {
  Texture a = create_texture();
  const GLuint id = a.id();
  glBindTexture(GL_TEXTURE_2D, id);
  EXPECT_TRUE(glIsTexture(id));
  Texture b = std::move(a);
  EXPECT_EQ(a.id(), 0u);
  EXPECT_EQ(b.id(), id);
  b.reset();
  EXPECT_FALSE(glIsTexture(id));
  static_assert(!std::is_copy_constructible_v<Texture>);
  static_assert(std::is_nothrow_move_constructible_v<Buffer>);
}

INSTANTIATE_TEST_SUITE_P(Backends, ContextTest, ::testing::Values(Backend::osmesa, Backend::egl),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(Contexts, OsmesaAndEglLiveSideBySide) {
  auto osmesa = create_offscreen_context(Backend::osmesa);
  auto egl = create_offscreen_context(Backend::egl);
  for (int round = 0; round < 3; ++round) {
    for (Context* c : {osmesa.get(), egl.get()}) {
      c->make_current();
      EXPECT_EQ(current_context(), c);
      Target target(2, 2);
      const float value = c == osmesa.get() ? 0.25f : 0.75f;
      glClearColor(value, value, value, 1);
      glClear(GL_COLOR_BUFFER_BIT);
      EXPECT_EQ(read_rgba(2, 2)[0], value) << to_string(c->backend()) << " round " << round;
    }
  }
}

TEST(Contexts, DefaultChoiceWorks) {
  auto context = create_offscreen_context();
  EXPECT_TRUE(context->backend() == Backend::egl || context->backend() == Backend::osmesa);
  EXPECT_TRUE(context->capabilities().at_least(3, 3));
}

TEST(Contexts, BackendNames) {
  EXPECT_EQ(parse_backend("osmesa", "--backend"), Backend::osmesa);
  EXPECT_EQ(parse_backend("egl", "--backend"), Backend::egl);
  EXPECT_EQ(parse_backend("auto", "--backend"), std::nullopt);
  EXPECT_EQ(test::error_kind([] { parse_backend("vulkan", "--backend"); }), int(ErrorKind::usage));
  EXPECT_EQ(test::error_kind([] { create_offscreen_context(Backend::glfw); }), int(ErrorKind::gl));
}

}  // namespace
}  // namespace lamina
