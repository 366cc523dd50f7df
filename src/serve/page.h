// The page `lamina serve` serves (src/serve/page/: HTML, JavaScript, CSS),
// compiled into the binary at build time so nothing is fetched from
// anywhere else at run time.
#pragma once

#include <optional>
#include <string_view>

namespace lamina {

struct EmbeddedFile {
  const char* name;  // file name, e.g. "app.js"
  const char* text;
};

// The table of the page's files, ended by an entry whose name is null (generated).
const EmbeddedFile* serve_page_files();

// The text of page file `name`, or nullopt.
std::optional<std::string_view> page_file(std::string_view name);
// Its Content-Type by extension.
std::string_view content_type(std::string_view name);

}  // namespace lamina
