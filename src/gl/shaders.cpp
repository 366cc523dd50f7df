#include "gl/shaders.h"

#include "common/error.h"

namespace lamina {

std::string shader_source(std::string_view name) {
  for (const EmbeddedShader* s = embedded_shaders(); s->name; ++s)
    if (name == s->name) return s->source;
  throw_gl(std::string(name), "no such embedded shader");
}

}  // namespace lamina
