// Shaders embedded at build time from shaders/*.glsl (cmake/embed_shaders.cmake).
#pragma once

#include <string>
#include <string_view>

namespace lamina {

struct EmbeddedShader {
  const char* name;    // file name, e.g. "slice3d.frag.glsl"
  const char* source;
};

// The table of every embedded shader, ended by an entry whose name is null.
const EmbeddedShader* embedded_shaders();

// The source of shaders/<name>, each line `#include "other.glsl"` replaced by
// that shader's source (GLSL has no include of its own); throws a GL error
// naming the shader when it or an included one is absent.
std::string shader_source(std::string_view name);

}  // namespace lamina
