#include "lamina/gl/resources.h"

#include <algorithm>

#include "lamina/common/error.h"
#include "lamina/gl/context.h"
#include "lamina/gl/shaders.h"

namespace lamina {

namespace {

std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && (text.back() == ' ' || text.back() == '\0')) text.pop_back();
  return text;
}

// The source with "#define NAME" lines after its #version line (which must stay first).
std::string with_defines(const std::string& source, const std::vector<std::string>& defines) {
  std::string lines;
  for (const std::string& d : defines) lines += "#define " + d + "\n";
  if (lines.empty()) return source;
  const size_t version = source.find("#version");
  if (version == std::string::npos) return lines + source;
  const size_t end = source.find('\n', version);
  if (end == std::string::npos) return source + "\n" + lines;
  return source.substr(0, end + 1) + lines + source.substr(end + 1);
}

}  // namespace

void delete_gl_object(GlObjectKind kind, GLuint id) {
  switch (kind) {
    case GlObjectKind::texture: glDeleteTextures(1, &id); break;
    case GlObjectKind::buffer: glDeleteBuffers(1, &id); break;
    case GlObjectKind::vertex_array: glDeleteVertexArrays(1, &id); break;
    case GlObjectKind::framebuffer: glDeleteFramebuffers(1, &id); break;
    case GlObjectKind::shader: glDeleteShader(id); break;
    case GlObjectKind::program: glDeleteProgram(id); break;
  }
}

Texture create_texture() {
  GLuint id = 0;
  glGenTextures(1, &id);
  if (id == 0) check_gl("glGenTextures");
  return Texture(id);
}

Buffer create_buffer() {
  GLuint id = 0;
  glGenBuffers(1, &id);
  if (id == 0) check_gl("glGenBuffers");
  return Buffer(id);
}

VertexArray create_vertex_array() {
  GLuint id = 0;
  glGenVertexArrays(1, &id);
  if (id == 0) check_gl("glGenVertexArrays");
  return VertexArray(id);
}

void draw_fullscreen_triangle(const VertexArray& no_vertices) {
  glBindVertexArray(no_vertices.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
}

void stream_vertices(const Buffer& buffer, GLsizeiptr& capacity, const void* data, GLsizeiptr bytes) {
  glBindBuffer(GL_ARRAY_BUFFER, buffer.id());
  if (bytes > capacity) capacity = std::max(bytes, 2 * capacity);
  glBufferData(GL_ARRAY_BUFFER, capacity, nullptr, GL_STREAM_DRAW);
  if (bytes > 0) glBufferSubData(GL_ARRAY_BUFFER, 0, bytes, data);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

void set_texture_sampling(GLenum target, GLenum filter) {
  glTexParameteri(target, GL_TEXTURE_MIN_FILTER, GLint(filter));
  glTexParameteri(target, GL_TEXTURE_MAG_FILTER, GLint(filter));
  for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
    glTexParameteri(target, wrap, GL_CLAMP_TO_EDGE);
  glTexParameteri(target, GL_TEXTURE_BASE_LEVEL, 0);
  glTexParameteri(target, GL_TEXTURE_MAX_LEVEL, 0);
}

VertexArray create_interleaved_vertex_array(const Buffer& buffer, std::initializer_list<int> components) {
  int stride = 0;
  for (int c : components) stride += c;
  VertexArray array = create_vertex_array();
  glBindVertexArray(array.id());
  glBindBuffer(GL_ARRAY_BUFFER, buffer.id());
  GLuint index = 0;
  size_t offset = 0;
  for (int c : components) {
    glEnableVertexAttribArray(index);
    glVertexAttribPointer(index, c, GL_FLOAT, GL_FALSE, GLsizei(stride * sizeof(GLfloat)),
                          reinterpret_cast<const void*>(offset * sizeof(GLfloat)));
    ++index;
    offset += size_t(c);
  }
  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  return array;
}

VertexArray create_vec4_vertex_array(const Buffer& buffer) { return create_interleaved_vertex_array(buffer, {4}); }

Shader compile_shader(GLenum stage, const std::string& name, const std::string& source) {
  Shader shader(glCreateShader(stage));
  if (!shader) throw_gl(name, "glCreateShader failed");
  const char* text = source.c_str();
  glShaderSource(shader.id(), 1, &text, nullptr);
  glCompileShader(shader.id());
  GLint ok = GL_FALSE;
  glGetShaderiv(shader.id(), GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint length = 0;
    glGetShaderiv(shader.id(), GL_INFO_LOG_LENGTH, &length);
    std::string log(size_t(std::max(length, 1)), '\0');
    glGetShaderInfoLog(shader.id(), GLsizei(log.size()), nullptr, log.data());
    if (Context* c = current_context()) c->take_debug_errors();
    throw_gl(name, "does not compile: " + one_line(log));
  }
  return shader;
}

Program link_program(const Shader& vertex, const Shader& fragment, const std::string& name) {
  Program program(glCreateProgram());
  if (!program) throw_gl(name, "glCreateProgram failed");
  glAttachShader(program.id(), vertex.id());
  glAttachShader(program.id(), fragment.id());
  glLinkProgram(program.id());
  glDetachShader(program.id(), vertex.id());
  glDetachShader(program.id(), fragment.id());
  GLint ok = GL_FALSE;
  glGetProgramiv(program.id(), GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint length = 0;
    glGetProgramiv(program.id(), GL_INFO_LOG_LENGTH, &length);
    std::string log(size_t(std::max(length, 1)), '\0');
    glGetProgramInfoLog(program.id(), GLsizei(log.size()), nullptr, log.data());
    if (Context* c = current_context()) c->take_debug_errors();
    throw_gl(name, "does not link: " + one_line(log));
  }
  check_gl("linking " + name);
  return program;
}

Program build_program(const ProgramSource& source) {
  const Shader vertex =
      compile_shader(GL_VERTEX_SHADER, source.vertex, with_defines(shader_source(source.vertex), source.defines));
  const Shader fragment = compile_shader(GL_FRAGMENT_SHADER, source.fragment,
                                         with_defines(shader_source(source.fragment), source.defines));
  std::string name = source.vertex + " + " + source.fragment;
  for (const std::string& d : source.defines) name += " " + d;
  return link_program(vertex, fragment, name);
}

Framebuffer create_framebuffer(const Texture& color, const std::string& what) {
  GLuint id = 0;
  glGenFramebuffers(1, &id);
  Framebuffer framebuffer(id);
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer.id());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color.id(), 0);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    const std::string reason = status == GL_FRAMEBUFFER_UNSUPPORTED ? "GL_FRAMEBUFFER_UNSUPPORTED"
                               : status == GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT
                                   ? "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT"
                               : status == GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT
                                   ? "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT"
                                   : "status " + std::to_string(status);
    if (Context* c = current_context()) c->take_debug_errors();
    while (glGetError() != GL_NO_ERROR) {
    }
    throw_gl(what, "framebuffer is incomplete (" + reason + ")");
  }
  check_gl(what);
  return framebuffer;
}

std::string gl_error_name(GLenum error) {
  switch (error) {
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    default: return "GL error " + std::to_string(error);
  }
}

void check_gl(const std::string& what) {
  std::string problem;
  // glGetError keeps one flag per error kind; a handful of reads drains them
  // all (a lost context could report forever, so the loop is bounded).
  for (int i = 0; i < 8; ++i) {
    const GLenum e = glGetError();
    if (e == GL_NO_ERROR) break;
    problem += (problem.empty() ? "" : ", ") + gl_error_name(e);
  }
  if (Context* c = current_context())
    for (const std::string& message : c->take_debug_errors()) problem += (problem.empty() ? "" : "; ") + message;
  if (!problem.empty()) throw_gl(what, problem);
}

const Program& ProgramCache::get(const ProgramSource& source) {
  std::string key = source.vertex + "|" + source.fragment;
  for (const std::string& d : source.defines) key += "|" + d;
  auto it = programs_.find(key);
  if (it == programs_.end()) it = programs_.emplace(key, build_program(source)).first;
  return it->second;
}

}  // namespace lamina
