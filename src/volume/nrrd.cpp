// NRRD (teem's "nearly raw raster data"), format versions 1 to 5, 3-D only.
#include <cmath>
#include <filesystem>
#include <glm/geometric.hpp>
#include <map>
#include <vector>

#include "common/error.h"
#include "volume/reader_support.h"
#include "volume/readers.h"

namespace lamina {

using namespace detail;

namespace {

FileType nrrd_type(const std::string& name, const std::string& source) {
  static const std::map<std::string, FileType> kTypes = {
      {"signed char", {VoxelType::i8}},      {"int8", {VoxelType::i8}},
      {"int8_t", {VoxelType::i8}},           {"uchar", {VoxelType::u8}},
      {"unsigned char", {VoxelType::u8}},    {"uint8", {VoxelType::u8}},
      {"uint8_t", {VoxelType::u8}},          {"short", {VoxelType::i16}},
      {"short int", {VoxelType::i16}},       {"signed short", {VoxelType::i16}},
      {"signed short int", {VoxelType::i16}}, {"int16", {VoxelType::i16}},
      {"int16_t", {VoxelType::i16}},         {"ushort", {VoxelType::u16}},
      {"unsigned short", {VoxelType::u16}},  {"unsigned short int", {VoxelType::u16}},
      {"uint16", {VoxelType::u16}},          {"uint16_t", {VoxelType::u16}},
      {"int", {VoxelType::i32}},             {"signed int", {VoxelType::i32}},
      {"int32", {VoxelType::i32}},           {"int32_t", {VoxelType::i32}},
      {"uint", {VoxelType::u32}},            {"unsigned int", {VoxelType::u32}},
      {"uint32", {VoxelType::u32}},          {"uint32_t", {VoxelType::u32}},
      {"float", {VoxelType::f32}},           {"double", {VoxelType::f32, true}},
  };
  const auto it = kTypes.find(name);
  if (it == kTypes.end()) throw_bad_input(source, "unsupported NRRD type " + quote(name));
  return it->second;
}

std::vector<std::string_view> split_words(std::string_view text) {
  std::vector<std::string_view> words;
  size_t pos = 0;
  while (pos < text.size()) {
    while (pos < text.size() && (text[pos] == ' ' || text[pos] == '\t')) ++pos;
    const size_t start = pos;
    while (pos < text.size() && text[pos] != ' ' && text[pos] != '\t') ++pos;
    if (pos > start) words.push_back(text.substr(start, pos - start));
  }
  return words;
}

// "(x,y,z)": a vector of NRRD's space; throws unless it has 3 finite components.
glm::dvec3 parse_vector(std::string_view text, const std::string& source, const std::string& field) {
  text = trim(text);
  if (text.size() < 2 || text.front() != '(' || text.back() != ')')
    throw_bad_input(source, field + ": expected a vector like (x,y,z), got " + quote(text));
  text = text.substr(1, text.size() - 2);
  glm::dvec3 v(0.0);
  for (int a = 0; a < 3; ++a) {
    const size_t comma = text.find(',');
    if ((a < 2) != (comma != std::string_view::npos))
      throw_bad_input(source, field + ": expected 3 components in " + quote(text));
    const std::optional<double> x = parse_double(text.substr(0, comma));
    if (!x || !std::isfinite(*x)) throw_bad_input(source, field + ": bad number in " + quote(text));
    v[a] = *x;
    text = comma == std::string_view::npos ? std::string_view() : text.substr(comma + 1);
  }
  return v;
}

// Space directions: "(..) (..) (..)", one vector per axis.
glm::dmat3 parse_directions(std::string_view text, const std::string& source) {
  glm::dmat3 axes(1.0);
  int count = 0;
  size_t pos = 0;
  while (true) {
    const size_t open = text.find_first_not_of(" \t", pos);
    if (open == std::string_view::npos) break;
    if (count == 3) throw_bad_input(source, "space directions: more than 3 vectors");
    if (text.substr(open, 4) == "none") throw_bad_input(source, "space directions: a non-spatial axis ('none')");
    const size_t close = text.find(')', open);
    if (close == std::string_view::npos) throw_bad_input(source, "space directions: unterminated vector");
    axes[count++] = parse_vector(text.substr(open, close - open + 1), source, "space directions");
    pos = close + 1;
  }
  if (count != 3) throw_bad_input(source, "space directions: expected 3 vectors, got " + std::to_string(count));
  return axes;
}

}  // namespace

Volume read_nrrd_memory(std::string_view bytes, const std::string& source, const ReadParams& params) {
  if (bytes.substr(0, 7) != "NRRD000") throw_bad_input(source, "not a NRRD file (no NRRD000x magic)");

  // The header: "key: value" lines up to the first blank line (or the end, in a detached header).
  std::map<std::string, std::string> fields;
  const size_t first_newline = bytes.find('\n');
  size_t pos = first_newline == std::string_view::npos ? bytes.size() : first_newline + 1;
  bool blank_line = false;
  int line_number = 1;
  while (pos < bytes.size()) {
    const size_t newline = bytes.find('\n', pos);
    const size_t end = newline == std::string_view::npos ? bytes.size() : newline;
    std::string_view line = bytes.substr(pos, end - pos);
    pos = newline == std::string_view::npos ? end : end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) {
      blank_line = true;
      break;
    }
    if (line.front() == '#') continue;
    if (line.find(":=") != std::string_view::npos) continue;  // key/value pairs carry no geometry
    const size_t colon = line.find(": ");
    if (colon == std::string_view::npos)
      throw_bad_input(source, "malformed header line " + std::to_string(line_number) + ": " + quote(line));
    fields[lower(trim(line.substr(0, colon)))] = std::string(trim(line.substr(colon + 2)));
  }
  const size_t data_start = pos;

  const auto field = [&](std::initializer_list<const char*> names) -> std::optional<std::string> {
    for (const char* name : names) {
      const auto it = fields.find(name);
      if (it != fields.end()) return it->second;
    }
    return std::nullopt;
  };
  const auto require = [&](const char* name) {
    const std::optional<std::string> value = field({name});
    if (!value) throw_bad_input(source, "header has no '" + std::string(name) + "' field");
    return *value;
  };

  Volume volume;
  volume.source = source;
  const FileType type = nrrd_type(require("type"), source);
  const std::optional<int64_t> dimension = parse_int(require("dimension"));
  if (!dimension || *dimension != 3)
    throw_bad_input(source, "dimension " + quote(require("dimension")) + " is not 3 (lamina reads 3-D volumes)");
  const std::string sizes_text = require("sizes");
  const std::vector<std::string_view> sizes = split_words(sizes_text);
  if (sizes.size() != 3) throw_bad_input(source, "sizes must list 3 values");
  glm::i64vec3 dims(0);
  for (int a = 0; a < 3; ++a) {
    const std::optional<int64_t> n = parse_int(sizes[a]);
    if (!n) throw_bad_input(source, "sizes: bad number " + quote(sizes[a]));
    dims[a] = *n;
  }

  // Space directions give each axis's step as a vector (its length is the
  // spacing); plain spacings must be positive numbers.
  glm::dmat3 axes(1.0);
  glm::dvec3 spacing(1.0);
  if (const auto directions = field({"space directions"})) {
    axes = parse_directions(*directions, source);
    spacing = glm::dvec3(glm::length(axes[0]), glm::length(axes[1]), glm::length(axes[2]));
  } else if (const auto spacings = field({"spacings"})) {
    const std::vector<std::string_view> words = split_words(*spacings);
    if (words.size() != 3) throw_bad_input(source, "spacings must list 3 values");
    for (int a = 0; a < 3; ++a) {
      const std::optional<double> s = parse_double(words[a]);
      if (!s) throw_bad_input(source, "spacings: bad number " + quote(words[a]));
      spacing[a] = *s;
      axes[a][a] = *s;
    }
  }
  check_geometry(source, dims, spacing, type.f64 ? VoxelType::f32 : type.type, params.max_bytes);
  volume.dims = glm::ivec3(dims);
  set_axes(volume, axes);
  set_first_sample(volume, field({"space origin"}) ? parse_vector(*field({"space origin"}), source, "space origin")
                                                  : glm::dvec3(0.0));

  const std::string endian = field({"endian"}).value_or("little");
  if (endian != "little" && endian != "big") throw_bad_input(source, "endian " + quote(endian) + " is not little or big");
  const std::string encoding = field({"encoding"}).value_or("");
  const bool gzip = encoding == "gzip" || encoding == "gz";
  if (!gzip && encoding != "raw") throw_bad_input(source, "unsupported encoding " + quote(encoding) + " (raw or gzip)");
  if (const auto line_skip = field({"line skip", "lineskip"}); line_skip && parse_int(*line_skip) != 0)
    throw_bad_input(source, "line skip is not supported");
  int64_t byte_skip = 0;
  if (const auto skip = field({"byte skip", "byteskip"})) {
    const std::optional<int64_t> n = parse_int(*skip);
    if (!n || *n < -1) throw_bad_input(source, "byte skip " + quote(*skip) + " is not an integer >= -1");
    if (*n == -1 && gzip) throw_bad_input(source, "byte skip -1 is only allowed with raw encoding");
    if (*n > 0 && uint64_t(*n) > params.max_bytes) throw_bad_input(source, "byte skip " + std::to_string(*n) + " is too large");
    byte_skip = *n;
  }
  const uint64_t need = uint64_t(volume.voxel_count()) * type.size();

  // The data: after the header, or in the detached file the header names.
  std::string detached;
  std::string data_source = source;
  std::string holder = "file";
  std::string_view data = bytes.substr(std::min(data_start, bytes.size()));
  if (const auto data_file = field({"data file", "datafile"})) {
    if (*data_file == "LIST" || data_file->find(' ') != std::string::npos)
      throw_bad_input(source, "multi-file data (" + quote(*data_file) + ") is not supported");
    if (!params.allow_data_files) throw_bad_input(source, "detached data files are not read here");
    std::filesystem::path path(*data_file);
    if (path.is_relative()) path = std::filesystem::path(source).parent_path() / path;
    data_source = path.string();
    holder = "data file " + quote(*data_file);
    if (!std::filesystem::is_regular_file(path)) throw_bad_input(source, "data file " + quote(*data_file) + " not found");
    detached = (gzip || byte_skip == -1) ? read_file_bytes(data_source)
                                         : read_file_range(data_source, uint64_t(byte_skip), need);
    data = detached;
    if (!gzip && byte_skip > 0) byte_skip = 0;  // already skipped while reading
  } else if (!blank_line) {
    throw_bad_input(source, "no blank line ends the header, so there is no data");
  }

  std::string inflated;
  if (gzip) {
    const uint64_t wanted = uint64_t(byte_skip) + need;
    inflated = inflate_prefix(data, wanted, source, "gzip data");
    if (inflated.size() < wanted)
      throw_bad_input(source, "header promises " + std::to_string(need) + " bytes of voxels, gzip data holds " +
                                  std::to_string(inflated.size() < uint64_t(byte_skip) ? 0 : inflated.size() - byte_skip));
    data = std::string_view(inflated).substr(size_t(byte_skip));
  } else if (byte_skip == -1) {
    if (data.size() < need)
      throw_bad_input(source, "header promises " + std::to_string(need) + " bytes of voxels, " + holder + " holds " +
                                  std::to_string(data.size()));
    data = data.substr(data.size() - need);
  } else {
    data = data.substr(std::min<size_t>(size_t(byte_skip), data.size()));
    if (data.size() < need)
      throw_bad_input(source, "header promises " + std::to_string(need) + " bytes of voxels, " + holder + " holds " +
                                  std::to_string(data.size()));
  }
  store_voxels(volume, data, type, endian == "big");
  return volume;
}

Volume read_nrrd(const std::string& path, const ReadParams& params) {
  return read_nrrd_memory(read_file_bytes(path), path, params);
}

}  // namespace lamina
