// Setting uniforms of a program by name from the double-precision types the
// renderers plan frames in (GL takes them as float).
#pragma once

#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include "lamina/gl/resources.h"

namespace lamina {

inline GLint uniform_location(const Program& program, const char* name) {
  return glGetUniformLocation(program.id(), name);
}

inline void set_uniform(const Program& p, const char* name, double v) {
  glUniform1f(uniform_location(p, name), float(v));
}
inline void set_uniform(const Program& p, const char* name, int v) { glUniform1i(uniform_location(p, name), v); }
inline void set_uniform(const Program& p, const char* name, const glm::dvec2& v) {
  glUniform2f(uniform_location(p, name), float(v.x), float(v.y));
}
inline void set_uniform(const Program& p, const char* name, const glm::dvec3& v) {
  glUniform3f(uniform_location(p, name), float(v.x), float(v.y), float(v.z));
}
inline void set_uniform(const Program& p, const char* name, const glm::dvec4& v) {
  glUniform4f(uniform_location(p, name), float(v.x), float(v.y), float(v.z), float(v.w));
}
inline void set_uniform(const Program& p, const char* name, const glm::dmat3& m) {
  const glm::mat3 f(m);
  glUniformMatrix3fv(uniform_location(p, name), 1, GL_FALSE, glm::value_ptr(f));
}
inline void set_uniform(const Program& p, const char* name, const glm::dmat4& m) {
  const glm::mat4 f(m);
  glUniformMatrix4fv(uniform_location(p, name), 1, GL_FALSE, glm::value_ptr(f));
}

}  // namespace lamina
