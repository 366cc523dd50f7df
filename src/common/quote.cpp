#include "lamina/common/quote.h"

#include <cstdint>
#include <cstdio>

namespace lamina {
namespace {

// Length of the valid UTF-8 sequence starting at text[pos] and its code
// point, or 0 when the bytes there are not one (overlong, surrogate, cut).
size_t utf8_sequence(std::string_view text, size_t pos, uint32_t& code_point) {
  const auto byte = [&](size_t i) { return uint8_t(text[i]); };
  const uint8_t lead = byte(pos);
  size_t length = 0;
  uint32_t min_value = 0;
  if (lead < 0x80) {
    code_point = lead;
    return 1;
  } else if ((lead & 0xe0) == 0xc0) {
    length = 2, code_point = lead & 0x1f, min_value = 0x80;
  } else if ((lead & 0xf0) == 0xe0) {
    length = 3, code_point = lead & 0x0f, min_value = 0x800;
  } else if ((lead & 0xf8) == 0xf0) {
    length = 4, code_point = lead & 0x07, min_value = 0x10000;
  } else {
    return 0;
  }
  if (pos + length > text.size()) return 0;
  for (size_t i = 1; i < length; ++i) {
    if ((byte(pos + i) & 0xc0) != 0x80) return 0;
    code_point = code_point << 6 | (byte(pos + i) & 0x3f);
  }
  if (code_point < min_value || code_point > 0x10ffff || (code_point >= 0xd800 && code_point <= 0xdfff)) return 0;
  return length;
}

// Code points a terminal treats as line breaks, controls or text-direction
// switches (which can make a message display as something else).
bool must_escape(uint32_t c) {
  return c < 0x20 || c == 0x7f || (c >= 0x80 && c <= 0x9f) || c == 0x2028 || c == 0x2029 ||
         (c >= 0x202a && c <= 0x202e) || (c >= 0x2066 && c <= 0x2069);
}

void append_escape(std::string& out, uint32_t c) {
  char buffer[12];
  switch (c) {
    case '\n': out += "\\n"; return;
    case '\r': out += "\\r"; return;
    case '\t': out += "\\t"; return;
    default: break;
  }
  std::snprintf(buffer, sizeof buffer, c < 0x100 ? "\\x%02x" : "\\u%04x", unsigned(c));
  out += buffer;
}

// Appends the escaped form of at most `max_chars` code points of `text`;
// returns whether all of it fitted.
bool append_escaped(std::string& out, std::string_view text, size_t max_chars) {
  size_t chars = 0;
  for (size_t pos = 0; pos < text.size(); ++chars) {
    if (chars == max_chars) return false;
    uint32_t c = 0;
    const size_t length = utf8_sequence(text, pos, c);
    if (length == 0) {
      append_escape(out, uint8_t(text[pos]));
      ++pos;
      continue;
    }
    if (must_escape(c))
      append_escape(out, c);
    else
      out.append(text.substr(pos, length));
    pos += length;
  }
  return true;
}

}  // namespace

std::string escape_for_message(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  append_escaped(out, text, text.size());
  return out;
}

std::string quote(std::string_view text, size_t max_chars) {
  std::string out = "'";
  const bool whole = append_escaped(out, text, max_chars);
  return out + (whole ? "'" : "...'");
}

}  // namespace lamina
