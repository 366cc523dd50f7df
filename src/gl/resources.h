// RAII owners of GL objects, shader programs, framebuffers and error checks.
//
// Objects are move-only and delete their GL name when destroyed; the context
// that created them must be current then (renderers make it current first).
// Every failure throws lamina::Error(ErrorKind::gl) with one line naming what
// failed, so a broken context or shader ends with exit code 3, never a silent
// black image.
#pragma once

#include <glad/gl.h>

#include <initializer_list>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace lamina {

enum class GlObjectKind { texture, buffer, vertex_array, framebuffer, shader, program };

void delete_gl_object(GlObjectKind kind, GLuint id);

template <GlObjectKind Kind>
class GlObject {
 public:
  GlObject() = default;
  explicit GlObject(GLuint id) : id_(id) {}
  ~GlObject() { reset(); }
  GlObject(const GlObject&) = delete;
  GlObject& operator=(const GlObject&) = delete;
  GlObject(GlObject&& other) noexcept : id_(std::exchange(other.id_, 0)) {}
  GlObject& operator=(GlObject&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, 0);
    }
    return *this;
  }

  GLuint id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  void reset() {
    if (id_ != 0) delete_gl_object(Kind, id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

using Texture = GlObject<GlObjectKind::texture>;
using Buffer = GlObject<GlObjectKind::buffer>;
using VertexArray = GlObject<GlObjectKind::vertex_array>;
using Framebuffer = GlObject<GlObjectKind::framebuffer>;
using Shader = GlObject<GlObjectKind::shader>;
using Program = GlObject<GlObjectKind::program>;

Texture create_texture();
// Fills a vertex buffer rewritten every frame with `bytes` from `data`: the
// old storage is orphaned (no wait for draws still reading it) and the
// capacity, kept by the caller, grows geometrically.
void stream_vertices(const Buffer& buffer, GLsizeiptr& capacity, const void* data, GLsizeiptr bytes);
// The sampling every lamina texture uses, on the texture bound to `target`:
// `filter` (GL_LINEAR or GL_NEAREST) both ways, clamped to the edge on every
// axis, one level (no mipmaps).
void set_texture_sampling(GLenum target, GLenum filter);
Buffer create_buffer();
VertexArray create_vertex_array();
// A vertex array reading interleaved float attributes from `buffer`:
// attribute i has components[i] floats, one vertex after the other.
VertexArray create_interleaved_vertex_array(const Buffer& buffer, std::initializer_list<int> components);
// Attribute 0 alone, tightly packed vec4s (slice2d's layout: position and plane index).
VertexArray create_vec4_vertex_array(const Buffer& buffer);
// Draws fullscreen.vert.glsl's one triangle over the viewport with the bound
// program and state. `no_vertices` is an empty vertex array (the shader
// makes the corners from gl_VertexID); none is left bound.
void draw_fullscreen_triangle(const VertexArray& no_vertices);

// Compiles one stage; a failure names the shader and carries its info log (on one line).
Shader compile_shader(GLenum stage, const std::string& name, const std::string& source);

// Links a program from compiled stages; a failure names it and carries the info log.
Program link_program(const Shader& vertex, const Shader& fragment, const std::string& name);

// A program from the embedded shaders/<vertex> and shaders/<fragment>, with
// `#define NAME` lines inserted after each #version line (mode and feature variants).
struct ProgramSource {
  std::string vertex;
  std::string fragment;
  std::vector<std::string> defines;
};
Program build_program(const ProgramSource& source);

// Programs built on first use and kept, keyed by their shaders and defines:
// each renderer asks for the variant a frame needs.
class ProgramCache {
 public:
  const Program& get(const ProgramSource& source);

 private:
  std::map<std::string, Program> programs_;
};

// A framebuffer with `color` (level 0 of a 2D texture) as attachment 0,
// checked for completeness; `what` names it in the error.
Framebuffer create_framebuffer(const Texture& color, const std::string& what);

// Throws a GL error naming `what` when glGetError() or the current context's
// KHR_debug callback reported an error since the last check.
void check_gl(const std::string& what);

// "GL_INVALID_VALUE" and the like.
std::string gl_error_name(GLenum error);

}  // namespace lamina
