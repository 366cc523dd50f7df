// One way to show input in a message: every error lamina prints is one line
// that is safe to write to a terminal, whatever bytes a file or flag held.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace lamina {

// `text` with everything that could break a line or drive a terminal escaped:
// C0 and C1 control characters, DEL, U+2028/U+2029 and the bidirectional
// overrides become \n, \t, \r, \xNN or \uNNNN; bytes that are not valid UTF-8
// become \xNN. Valid UTF-8 otherwise passes through. Idempotent: the result
// contains nothing it would escape again.
std::string escape_for_message(std::string_view text);

// `text` escaped as above, in single quotes, cut after `max_chars` characters
// (code points, never inside one) with "..." to mark the cut.
std::string quote(std::string_view text, size_t max_chars = 60);

}  // namespace lamina
