#include "lamina/gl/shaders.h"

#include <algorithm>
#include <vector>

#include "lamina/common/error.h"

namespace lamina {

namespace {

std::vector<const EmbeddedShader*>& tables() {
  static std::vector<const EmbeddedShader*> all{embedded_shaders()};
  return all;
}

std::string embedded_source(std::string_view name) {
  for (const EmbeddedShader* table : tables())
    for (const EmbeddedShader* s = table; s->name; ++s)
      if (name == s->name) return s->source;
  throw_gl(std::string(name), "no such embedded shader");
}

// `source` with every line `#include "file.glsl"` replaced by that shader's
// source, itself resolved; `depth` bounds a cycle.
std::string resolve_includes(std::string_view name, const std::string& source, int depth) {
  if (depth > 8) throw_gl(std::string(name), "#include nested too deep (a cycle?)");
  const std::string directive = "#include \"";
  std::string out;
  size_t start = 0;
  while (start < source.size()) {
    size_t end = source.find('\n', start);
    if (end == std::string::npos) end = source.size();
    const std::string_view line(source.data() + start, end - start);
    if (line.substr(0, directive.size()) == directive) {
      const size_t close = line.find('"', directive.size());
      if (close == std::string_view::npos) throw_gl(std::string(name), "unterminated #include");
      const std::string_view included = line.substr(directive.size(), close - directive.size());
      out += resolve_includes(included, embedded_source(included), depth + 1);
    } else {
      out.append(line);
      out += '\n';
    }
    start = end + 1;
  }
  return out;
}

}  // namespace

void register_shaders(const EmbeddedShader* table) {
  if (std::find(tables().begin(), tables().end(), table) == tables().end()) tables().push_back(table);
}

std::string shader_source(std::string_view name) { return resolve_includes(name, embedded_source(name), 0); }

}  // namespace lamina
