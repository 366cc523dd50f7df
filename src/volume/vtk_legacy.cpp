// VTK's legacy format (.vtk, "# vtk DataFile Version 2.0" to 5.1), the
// STRUCTURED_POINTS dataset: keyword lines, then each array's values as text
// (ASCII) or big-endian binary (BINARY) right after its line.
#include <bit>
#include <cctype>
#include <cmath>
#include <optional>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/volume/reader_support.h"
#include "lamina/volume/readers.h"
#include "lamina/volume/vtk_arrays.h"

namespace lamina {

using namespace detail;

namespace {

std::vector<std::string_view> split_words(std::string_view text) {
  std::vector<std::string_view> words;
  size_t pos = 0;
  while (pos < text.size()) {
    while (pos < text.size() && (text[pos] == ' ' || text[pos] == '\t' || text[pos] == '\r')) ++pos;
    const size_t start = pos;
    while (pos < text.size() && text[pos] != ' ' && text[pos] != '\t' && text[pos] != '\r') ++pos;
    if (pos > start) words.push_back(text.substr(start, pos - start));
  }
  return words;
}

// The legacy type names vtkDataWriter writes; long and unsigned_long are
// refused, since their size is the writer's C long.
std::optional<FileType> legacy_type(std::string_view name) {
  const std::string n = lower(name);
  if (n == "unsigned_char") return FileType{VoxelType::u8};
  if (n == "char" || n == "signed_char") return FileType{VoxelType::i8};
  if (n == "unsigned_short") return FileType{VoxelType::u16};
  if (n == "short") return FileType{VoxelType::i16};
  if (n == "unsigned_int") return FileType{VoxelType::u32};
  if (n == "int") return FileType{VoxelType::i32};
  if (n == "float") return FileType{VoxelType::f32};
  if (n == "double") return FileType{VoxelType::f32, true};
  return std::nullopt;
}

// A position in the file: the keyword lines are read a line at a time, the
// values as whitespace-separated tokens (ASCII) or bytes (BINARY).
struct Cursor {
  std::string_view bytes;
  size_t pos = 0;
  int line = 0;

  bool at_end() const { return pos >= bytes.size(); }
  std::string_view next_line() {
    const size_t newline = bytes.find('\n', pos);
    const size_t end = newline == std::string_view::npos ? bytes.size() : newline;
    std::string_view text = bytes.substr(pos, end - pos);
    pos = newline == std::string_view::npos ? bytes.size() : newline + 1;
    ++line;
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    return text;
  }
  // The next line that holds more than whitespace, or "" at the end.
  std::string_view next_content_line() {
    while (!at_end()) {
      const std::string_view text = next_line();
      if (!trim(text).empty()) return text;
    }
    return {};
  }
  // Skips `count` tokens; returns the text they span.
  std::optional<std::string_view> skip_tokens(uint64_t count) {
    const size_t start = pos;
    for (uint64_t n = 0; n < count; ++n) {
      while (pos < bytes.size() && std::isspace(uint8_t(bytes[pos]))) {
        if (bytes[pos] == '\n') ++line;
        ++pos;
      }
      if (pos == bytes.size()) return std::nullopt;
      while (pos < bytes.size() && !std::isspace(uint8_t(bytes[pos]))) ++pos;
    }
    return bytes.substr(start, pos - start);
  }
};

// An array found in the file: its description and where its values are.
struct LegacyArray {
  ArrayEntry entry;
  std::optional<FileType> type;
  std::string_view values;  // ASCII text or BINARY bytes
  bool color = false;       // COLOR_SCALARS: unsigned char in BINARY, 0..1 floats in ASCII
};

}  // namespace

Volume read_vtk_legacy_memory(std::string_view bytes, const std::string& source, const ReadParams& params) {
  Cursor cursor{bytes};
  if (!cursor.next_line().starts_with("# vtk DataFile Version"))
    throw_bad_input(source, "not a legacy VTK file (no '# vtk DataFile Version' line)");
  cursor.next_line();  // the title
  const std::string mode = lower(trim(cursor.next_line()));
  if (mode != "ascii" && mode != "binary") throw_bad_input(source, "third line " + quote(mode) + " is not ASCII or BINARY");
  const bool binary = mode == "binary";

  const auto line_error = [&](const std::string& problem) {
    throw_bad_input(source, "line " + std::to_string(cursor.line) + ": " + problem);
  };
  const auto number = [&](std::string_view word, const char* what) {
    const std::optional<double> v = parse_double(word);
    if (!v) line_error(std::string(what) + ": bad number " + quote(word));
    return *v;
  };
  const auto count_of = [&](std::string_view word, const char* what) {
    const std::optional<int64_t> v = parse_int(word);
    if (!v || *v < 0) line_error(std::string(what) + ": " + quote(word) + " is not a count");
    return uint64_t(*v);
  };

  bool structured_points = false;
  std::optional<glm::i64vec3> dims;
  glm::dvec3 spacing(1.0), origin(0.0);
  std::string centering;  // the section the arrays belong to: "point", "cell" or "" (the dataset's field data)
  uint64_t tuples = 0;
  std::vector<LegacyArray> arrays;

  // Takes `tuples * components` values of `type` at the cursor.
  const auto take_values = [&](uint64_t count, uint64_t components, size_t value_size, const std::string& name) {
    if (components != 0 && count > (uint64_t(1) << 62) / components / 8) line_error("array " + quote(name) + " is too large");
    const uint64_t values = count * components;
    if (binary) {
      const uint64_t need = values * value_size;
      if (need > bytes.size() - cursor.pos)
        line_error("array " + quote(name) + " needs " + std::to_string(need) + " bytes, the file holds " +
                   std::to_string(bytes.size() - cursor.pos));
      const std::string_view data = bytes.substr(cursor.pos, size_t(need));
      cursor.pos += size_t(need);
      return data;
    }
    const std::optional<std::string_view> text = cursor.skip_tokens(values);
    if (!text) line_error("array " + quote(name) + " holds fewer than its " + std::to_string(values) + " values");
    return *text;
  };
  const auto add_array = [&](std::string_view name, std::string_view type_name, uint64_t components, bool scalars,
                             bool color = false) {
    LegacyArray a;
    a.entry.info = {std::string(name), centering, std::string(type_name), int(std::min<uint64_t>(components, 1 << 30))};
    a.entry.scalars = scalars;
    a.entry.index = arrays.size();
    a.type = color ? std::optional<FileType>(FileType{VoxelType::u8}) : legacy_type(type_name);
    a.color = color;
    // Values of a type lamina does not read are skipped by their size where it is known.
    const std::string t = lower(type_name);
    const bool wide = t.find("long") != std::string::npos || t.find("64") != std::string::npos || t == "vtkidtype";
    const size_t size = a.type ? a.type->size() : wide ? 8 : 0;
    if (binary && size == 0) line_error("array " + quote(name) + " has the unsupported type " + quote(type_name));
    a.values = take_values(centering.empty() ? 0 : tuples, components, size, a.entry.info.name);
    if (!centering.empty()) arrays.push_back(a);
  };
  const auto need_section = [&](const std::string& keyword) {
    if (centering.empty()) line_error(keyword + " before POINT_DATA or CELL_DATA");
  };

  bool scalars_seen[2] = {false, false};
  while (true) {
    const std::string_view line = cursor.next_content_line();
    if (line.empty()) break;
    const std::vector<std::string_view> words = split_words(line);
    const std::string keyword = lower(words[0]);
    const auto want = [&](size_t n) {
      if (words.size() < n) line_error(quote(words[0]) + " needs " + std::to_string(n - 1) + " values");
    };
    if (keyword == "dataset") {
      want(2);
      if (lower(words[1]) != "structured_points")
        line_error("DATASET " + quote(words[1]) + " is not STRUCTURED_POINTS (lamina reads image data)");
      structured_points = true;
    } else if (keyword == "dimensions") {
      want(4);
      glm::i64vec3 d(0);
      for (int a = 0; a < 3; ++a) {
        const std::optional<int64_t> n = parse_int(words[1 + a]);
        if (!n) line_error("DIMENSIONS: bad number " + quote(words[1 + a]));
        d[a] = *n;
      }
      dims = d;
    } else if (keyword == "spacing" || keyword == "aspect_ratio") {
      want(4);
      for (int a = 0; a < 3; ++a) spacing[a] = number(words[1 + a], "SPACING");
    } else if (keyword == "origin") {
      want(4);
      for (int a = 0; a < 3; ++a) origin[a] = number(words[1 + a], "ORIGIN");
    } else if (keyword == "point_data" || keyword == "cell_data") {
      want(2);
      if (!structured_points || !dims) line_error(std::string(words[0]) + " before DATASET STRUCTURED_POINTS and DIMENSIONS");
      check_geometry(source, *dims, spacing, VoxelType::u8, params.max_bytes);
      centering = keyword == "point_data" ? "point" : "cell";
      tuples = count_of(words[1], keyword == "point_data" ? "POINT_DATA" : "CELL_DATA");
      const Extent extent{0, (*dims)[0] - 1, 0, (*dims)[1] - 1, 0, (*dims)[2] - 1};
      const glm::i64vec3 samples = sample_dims(extent, centering == "cell");
      const uint64_t expected = uint64_t(samples.x) * uint64_t(samples.y) * uint64_t(samples.z);
      if (tuples != expected)
        line_error(std::string(words[0]) + " " + std::to_string(tuples) + " is not the " + std::to_string(expected) +
                   " " + centering + "s of DIMENSIONS");
    } else if (keyword == "scalars") {
      want(3);
      need_section("SCALARS");
      const uint64_t components = words.size() > 3 ? count_of(words[3], "SCALARS components") : 1;
      // An optional LOOKUP_TABLE line follows, before the values.
      const Cursor before = cursor;
      if (!lower(trim(cursor.next_line())).starts_with("lookup_table")) cursor = before;
      bool& seen = scalars_seen[centering == "cell"];
      add_array(words[1], words[2], components, !seen);
      seen = true;
    } else if (keyword == "color_scalars") {
      want(3);
      need_section("COLOR_SCALARS");
      // Colour scalars are the section's scalars too (VTK sets them active).
      bool& seen = scalars_seen[centering == "cell"];
      add_array(words[1], "unsigned_char", count_of(words[2], "COLOR_SCALARS components"), !seen, true);
      seen = true;
    } else if (keyword == "vectors" || keyword == "normals") {
      want(3);
      need_section(lower(words[0]));
      add_array(words[1], words[2], 3, false);
    } else if (keyword == "tensors" || keyword == "tensors6") {
      want(3);
      need_section(lower(words[0]));
      add_array(words[1], words[2], keyword == "tensors" ? 9 : 6, false);
    } else if (keyword == "texture_coordinates") {
      want(4);
      need_section("TEXTURE_COORDINATES");
      add_array(words[1], words[3], count_of(words[2], "TEXTURE_COORDINATES dimension"), false);
    } else if (keyword == "lookup_table") {
      // A colour table (size RGBA entries), not data: skipped.
      want(3);
      take_values(count_of(words[2], "LOOKUP_TABLE size"), 4, 1, std::string(words[1]));
    } else if (keyword == "field") {
      want(3);
      const uint64_t count = count_of(words[2], "FIELD arrays");
      for (uint64_t n = 0; n < count; ++n) {
        const std::string_view header = cursor.next_content_line();
        const std::vector<std::string_view> a = split_words(header);
        if (a.size() == 1 && lower(a[0]) == "null_array") continue;
        if (a.size() < 4) line_error("FIELD array line " + quote(header) + " is not NAME COMPONENTS TUPLES TYPE");
        const uint64_t components = count_of(a[1], "FIELD array components");
        const uint64_t field_tuples = count_of(a[2], "FIELD array tuples");
        // Field data of the dataset, or of a section with another length, is not a sample array.
        const uint64_t saved = tuples;
        const std::string saved_centering = centering;
        if (centering.empty() || field_tuples != tuples) {
          tuples = field_tuples;
          centering = "field";
        }
        const size_t before = arrays.size();
        add_array(a[0], a[3], components, false);
        if (centering == "field") arrays.resize(before);
        tuples = saved;
        centering = saved_centering;
      }
    } else if (keyword == "metadata") {
      // VTK 9's component names and information keys: up to a blank line.
      while (!cursor.at_end() && !trim(cursor.next_line()).empty()) {
      }
    } else {
      line_error("unknown keyword " + quote(words[0]));
    }
  }
  if (!structured_points) throw_bad_input(source, "no DATASET STRUCTURED_POINTS");
  if (!dims) throw_bad_input(source, "no DIMENSIONS");

  std::vector<ArrayEntry> entries;
  for (const LegacyArray& a : arrays) entries.push_back(a.entry);
  const size_t chosen = choose_array(entries, params, source);
  const LegacyArray& array = arrays[chosen];
  if (!array.type) throw_bad_input(source, "array " + quote(array.entry.info.name) + " has the unsupported type " +
                                               quote(array.entry.info.type));
  const bool cell = array.entry.info.centering == "cell";
  const FileType type = *array.type;
  const int components = array.entry.info.components;

  Volume volume;
  volume.source = source;
  const Extent extent{0, (*dims)[0] - 1, 0, (*dims)[1] - 1, 0, (*dims)[2] - 1};
  check_geometry(source, sample_dims(extent, cell), spacing, type.f64 ? VoxelType::f32 : type.type,
                 params.max_bytes / uint64_t(components));
  volume.dims = glm::ivec3(sample_dims(extent, cell));
  place(volume, Placement{origin, spacing, glm::dmat3(1.0)}, first_sample_index(extent, cell));
  for (const ArrayEntry& a : entries) volume.arrays.push_back(a.info);
  volume.array = array_label(array.entry.info, params.component);

  const size_t count = size_t(volume.voxel_count()) * size_t(components);
  if (binary) {
    store_tuples(volume, array.values, type, true, components, params.component);
  } else if (array.color) {
    // ASCII colour scalars are the bytes over 255, printed with 6 digits: rounding gives the byte back.
    const std::vector<double> values = parse_numbers(array.values, count, source, "COLOR_SCALARS");
    std::string data(count, '\0');
    for (size_t n = 0; n < count; ++n) {
      if (!(values[n] >= 0 && values[n] <= 1))
        throw_bad_input(source, "COLOR_SCALARS value " + std::to_string(values[n]) + " is not in [0, 1]");
      data[n] = char(uint8_t(std::lround(values[n] * 255.0)));
    }
    store_tuples(volume, data, type, false, components, params.component);
  } else {
    store_tuples(volume, encode_ascii(array.values, count, type, source), type, std::endian::native == std::endian::big,
                 components, params.component);
  }
  return volume;
}

Volume read_vtk_legacy(const std::string& path, const ReadParams& params) {
  return read_vtk_legacy_memory(read_file_bytes(path), path, params);
}

}  // namespace lamina
