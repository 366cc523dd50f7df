// Shaders embedded at build time from shaders/*.glsl (cmake/embed_shaders.cmake).
#pragma once

#include <string>
#include <string_view>

namespace lamina {

struct EmbeddedShader {
  const char* name;    // file name, e.g. "slice3d.frag.glsl"
  const char* source;
};

// The table of lamina's shaders (shaders/*.glsl), ended by an entry whose name is null.
const EmbeddedShader* embedded_shaders();

// Adds a program's own table (cmake's lamina_embed_shaders), searched after
// lamina's; a second call with the same table does nothing.
void register_shaders(const EmbeddedShader* table);

// The source of the shader `name` (shaders/<name> or a registered table's), each line `#include "other.glsl"` replaced by
// that shader's source (GLSL has no include of its own); throws a GL error
// naming the shader when it or an included one is absent.
std::string shader_source(std::string_view name);

}  // namespace lamina
