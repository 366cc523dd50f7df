#include "lamina/serve/page.h"

namespace lamina {

std::optional<std::string_view> page_file(std::string_view name) {
  for (const EmbeddedFile* f = serve_page_files(); f->name; ++f)
    if (name == f->name) return std::string_view(f->text);
  return std::nullopt;
}

std::string_view content_type(std::string_view name) {
  if (name.ends_with(".html")) return "text/html; charset=utf-8";
  if (name.ends_with(".js")) return "text/javascript; charset=utf-8";
  if (name.ends_with(".css")) return "text/css; charset=utf-8";
  return "application/octet-stream";
}

}  // namespace lamina
