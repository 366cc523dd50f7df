// NRRD (teem's "nearly raw raster data"), format versions 1 to 5, 3-D only.
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <glm/geometric.hpp>
#include <map>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/volume/reader_support.h"
#include "lamina/volume/voxel_cache.h"
#include "lamina/volume/readers.h"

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

// Two hex digits per byte, whitespace between them allowed; the first `need` bytes.
std::string decode_hex(std::string_view text, uint64_t need, const std::string& source) {
  std::string out;
  out.reserve(size_t(std::min<uint64_t>(need, text.size() / 2)));
  int high = -1;
  for (size_t pos = 0; pos < text.size() && out.size() < need; ++pos) {
    const char c = text[pos];
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
    int v = -1;
    if (c >= '0' && c <= '9') v = c - '0';
    else if (c >= 'a' && c <= 'f') v = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F') v = c - 'A' + 10;
    if (v < 0)
      throw_bad_input(source, "hex data: " + quote(std::string_view(&c, 1)) + " at offset " + std::to_string(pos) +
                                  " is not a hex digit");
    if (high < 0) {
      high = v;
    } else {
      out += char(high << 4 | v);
      high = -1;
    }
  }
  return out;
}

// `input`: the file `bytes` maps, for a path reader (detached data files are mapped too).
Volume read_nrrd_bytes(std::string_view bytes, const std::string& source, const ReadParams& params,
                       const MappedInput* input) {
  if (bytes.substr(0, 7) != "NRRD000") throw_bad_input(source, "not a NRRD file (no NRRD000x magic)");

  // The header: "key: value" lines up to the first blank line (or the end, in a detached header).
  std::map<std::string, std::string> fields;
  const size_t first_newline = bytes.find('\n');
  size_t pos = first_newline == std::string_view::npos ? bytes.size() : first_newline + 1;
  bool blank_line = false;
  int line_number = 1;
  // After "data file: LIST", the header's remaining lines name the data files.
  std::vector<std::string> listed_files;
  bool listing = false;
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
    if (listing) {
      listed_files.emplace_back(trim(line));
      continue;
    }
    if (line.front() == '#') continue;
    if (line.find(":=") != std::string_view::npos) continue;  // key/value pairs carry no geometry
    const size_t colon = line.find(": ");
    if (colon == std::string_view::npos)
      throw_bad_input(source, "malformed header line " + std::to_string(line_number) + ": " + quote(line));
    const std::string key = lower(trim(line.substr(0, colon)));
    fields[key] = std::string(trim(line.substr(colon + 2)));
    listing = (key == "data file" || key == "datafile") && fields[key].starts_with("LIST");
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
  check_geometry(source, dims, spacing, type.f64 ? VoxelType::f32 : type.type, geometry_cap(params, input));
  volume.dims = glm::ivec3(dims);
  set_axes(volume, axes);
  set_first_sample(volume, field({"space origin"}) ? parse_vector(*field({"space origin"}), source, "space origin")
                                                  : glm::dvec3(0.0));

  const std::string endian = field({"endian"}).value_or("little");
  if (endian != "little" && endian != "big") throw_bad_input(source, "endian " + quote(endian) + " is not little or big");
  const std::string encoding = lower(field({"encoding"}).value_or(""));
  const bool gzip = encoding == "gzip" || encoding == "gz";
  const bool bzip2 = encoding == "bzip2" || encoding == "bz2";
  const bool ascii = encoding == "ascii" || encoding == "text" || encoding == "txt";
  const bool hex = encoding == "hex";
  if (!gzip && !bzip2 && !ascii && !hex && encoding != "raw")
    throw_bad_input(source, "unsupported encoding " + quote(encoding) + " (raw, gzip, bzip2, ascii or hex)");
  int64_t line_skip = 0;
  if (const auto skip = field({"line skip", "lineskip"})) {
    const std::optional<int64_t> n = parse_int(*skip);
    if (!n || *n < 0) throw_bad_input(source, "line skip " + quote(*skip) + " is not an integer >= 0");
    line_skip = *n;
  }
  int64_t byte_skip = 0;
  if (const auto skip = field({"byte skip", "byteskip"})) {
    const std::optional<int64_t> n = parse_int(*skip);
    if (!n || *n < -1) throw_bad_input(source, "byte skip " + quote(*skip) + " is not an integer >= -1");
    if (*n == -1 && encoding != "raw") throw_bad_input(source, "byte skip -1 is only allowed with raw encoding");
    if (*n > 0 && uint64_t(*n) > params.max_bytes) throw_bad_input(source, "byte skip " + std::to_string(*n) + " is too large");
    byte_skip = *n;
  }
  const uint64_t need = uint64_t(volume.voxel_count()) * type.size();
  const uint64_t decoded_bytes = uint64_t(volume.voxel_count()) * voxel_size(type.f64 ? VoxelType::f32 : type.type);
  const bool big_endian = ascii ? std::endian::native == std::endian::big : endian == "big";
  // The cache key's reader part: the header's text, as a detached header's
  // data file is keyed by the data file itself.
  const std::string reader = "nrrd " + std::to_string(std::hash<std::string_view>()(bytes.substr(0, data_start)));

  // The data: after the header, or in the detached file(s) the header names.
  struct DataFile {
    std::string path;    // "" for the data after the header
    std::string holder;  // how messages name it
  };
  std::vector<DataFile> files;
  int64_t subdim = 3;
  if (const auto data_file = field({"data file", "datafile"})) {
    const std::vector<std::string_view> words = split_words(*data_file);
    // Each file holds `subdim`-dimensional slabs (default: slices along the slowest axis).
    subdim = 2;
    std::vector<std::string> names;
    if (words.size() >= 1 && words[0] == "LIST") {
      if (words.size() > 2) throw_bad_input(source, "data file: LIST takes at most a sub-dimension");
      if (words.size() == 2) subdim = parse_int(words[1]).value_or(0);
      names = listed_files;
    } else if (words.size() >= 4) {
      // A printf pattern with one integer: "slice%03d.raw <min> <max> <step> [<subdim>]".
      if (words.size() > 5) throw_bad_input(source, "data file: a pattern takes min, max, step and a sub-dimension");
      const std::optional<int64_t> min = parse_int(words[1]), max = parse_int(words[2]), step = parse_int(words[3]);
      const auto fits_int = [](std::optional<int64_t> v) { return v && *v > -(int64_t(1) << 31) && *v < (int64_t(1) << 31); };
      if (!fits_int(min) || !fits_int(max) || !fits_int(step) || *step == 0 || (*max - *min) / *step < 0)
        throw_bad_input(source, "data file: " + quote(*data_file) + " does not give min, max and a step towards max");
      if (words.size() == 5) subdim = parse_int(words[4]).value_or(0);
      const std::string_view pattern = words[0];
      const size_t percent = pattern.find('%');
      // One conversion: %d, %i or %u, with flags and a width, and "%%" elsewhere is not allowed.
      const size_t conversion = pattern.find_first_of("diu", percent);
      if (percent == std::string_view::npos || conversion == std::string_view::npos ||
          pattern.substr(percent + 1, conversion - percent - 1).find_first_not_of("0123456789-+ ") != std::string_view::npos ||
          pattern.find('%', conversion) != std::string_view::npos)
        throw_bad_input(source, "data file pattern " + quote(pattern) + " must hold one integer conversion like %03d");
      const int64_t count = (*max - *min) / *step + 1;
      if (count > dims.z * dims.y * dims.x) throw_bad_input(source, "data file pattern names more files than there are samples");
      for (int64_t n = 0; n < count; ++n) {
        const std::string format(pattern);
        char name[4096];
        const int length = std::snprintf(name, sizeof name, format.c_str(), int(*min + n * *step));
        if (length < 0 || size_t(length) >= sizeof name) throw_bad_input(source, "data file pattern gives too long a name");
        names.emplace_back(name, size_t(length));
      }
    } else if (words.size() == 1) {
      subdim = 3;
      names.emplace_back(words[0]);
    } else {
      throw_bad_input(source, "data file " + quote(*data_file) + " is not a name, LIST or a pattern with min max step");
    }
    if (subdim < 1 || subdim > 3) throw_bad_input(source, "data file: sub-dimension must be 1, 2 or 3");
    // The files split the slowest axes: their count is the product of the sizes above subdim.
    // The files split the slowest axes: their count is the product of the
    // sizes above subdim; with subdim 3, each holds as many whole slices (as teem has it).
    int64_t expected_files = 1;
    for (int a = int(subdim); a < 3; ++a) expected_files *= dims[a];
    if (subdim == 3 && dims.z % int64_t(names.size()) != 0)
      throw_bad_input(source, "data file: " + std::to_string(names.size()) + " files do not divide the " +
                                  std::to_string(dims.z) + " slices");
    if (subdim < 3 && int64_t(names.size()) != expected_files)
      throw_bad_input(source, "data file: " + std::to_string(names.size()) + " files named, the sizes need " +
                                  std::to_string(expected_files));
    if (!params.allow_data_files) throw_bad_input(source, "detached data files are not read here");
    for (const std::string& name : names) {
      std::filesystem::path path(name);
      if (path.is_relative()) path = std::filesystem::path(source).parent_path() / path;
      if (!std::filesystem::is_regular_file(path)) throw_bad_input(source, "data file " + quote(name) + " not found");
      files.push_back({path.string(), "data file " + quote(name)});
    }
  } else if (!blank_line) {
    throw_bad_input(source, "no blank line ends the header, so there is no data");
  } else {
    files.push_back({"", "file"});
  }

  // Each file holds its share of the data, with its own skips and encoding.
  const uint64_t share = need / files.size();
  std::string joined;
  if (files.size() > 1) joined.reserve(size_t(need));
  std::string decoded;
  // What is decoded in memory whatever the file: several data files joined, ascii, hex.
  if (files.size() > 1 || ascii || hex) check_in_core(source, decoded_bytes, params);
  for (const DataFile& file : files) {
    std::string detached;
    std::string_view data;
    int64_t skip = byte_skip;
    // The mapping `data` lies in, for a path reader reading one file.
    MappedInput mapped;
    const MappedInput* data_input = files.size() == 1 ? input : nullptr;
    if (file.path.empty()) {
      data = bytes.substr(std::min(data_start, bytes.size()));
    } else if (encoding == "raw" && line_skip == 0 && byte_skip >= 0) {
      // Only the bytes needed, not the whole file; its length is checked before it is mapped.
      if (input && files.size() == 1) {
        const uint64_t length = file_length(file.path);
        const uint64_t available = length > uint64_t(byte_skip) ? length - uint64_t(byte_skip) : 0;
        mapped = map_input_range(file.path, uint64_t(byte_skip), std::min(available, share), params);
        data = mapped.bytes();
        data_input = &mapped;
      } else {
        detached = read_file_range(file.path, uint64_t(byte_skip), share);
        data = detached;
      }
      skip = 0;
    } else if (input && files.size() == 1) {
      mapped = map_input(file.path, params);
      data = mapped.bytes();
      data_input = &mapped;
    } else {
      detached = read_file_bytes(file.path);
      data = detached;
    }
    for (int64_t n = 0; n < line_skip; ++n) {
      const size_t newline = data.find('\n');
      if (newline == std::string_view::npos)
        throw_bad_input(source, "line skip " + std::to_string(line_skip) + " passes the end of the " + file.holder);
      data.remove_prefix(newline + 1);
    }
    const auto short_data = [&](uint64_t holds) {
      throw_bad_input(source, "header promises " + std::to_string(share) + " bytes of voxels, " +
                                  (gzip ? std::string("gzip data") : bzip2 ? std::string("bzip2 data") : file.holder) +
                                  " holds " + std::to_string(holds));
    };
    if (gzip && data_input && wants_cache(decoded_bytes, params)) {
      // Streamed into the cache: never the whole volume in memory.
      const MappedInput& in = *data_input;
      uint64_t produced = 0;
      const bool cached = read_through_cache(volume, in.path, reader, type, big_endian, 1, -1, params,
                                             [&](const ByteSink& sink) {
                                               produced = inflate_stream(data, uint64_t(skip), share, source,
                                                                         "gzip data", sink, in.map.get());
                                               if (produced < share) short_data(produced);
                                             });
      if (cached) return volume;
    }
    if (gzip || bzip2) {
      if (files.size() == 1) check_in_core(source, decoded_bytes, params);
      const uint64_t wanted = uint64_t(skip) + share;
      decoded = gzip ? inflate_prefix(data, wanted, source, "gzip data") : bunzip2_prefix(data, wanted, source, "bzip2 data");
      if (decoded.size() < wanted) short_data(decoded.size() < uint64_t(skip) ? 0 : decoded.size() - skip);
      data = std::string_view(decoded).substr(size_t(skip));
    } else if (skip == -1) {
      if (data.size() < share) short_data(data.size());
      data = data.substr(data.size() - share);
    } else {
      data = data.substr(std::min<size_t>(size_t(skip), data.size()));
      if (ascii) {
        decoded = encode_ascii(data, size_t(share / type.size()), type, source, "ascii data");
        data = decoded;
      } else if (hex) {
        decoded = decode_hex(data, share, source);
        data = decoded;
      }
      if (data.size() < share) short_data(data.size());
    }
    if (files.size() == 1) {
      if (ascii || hex) {
        store_voxels(volume, data, type, big_endian);
      } else {
        // Decompressed data is in memory already: it is stored, not cached.
        store_file_voxels(volume, data.substr(0, size_t(share)), type, big_endian, 1, -1, params,
                          gzip || bzip2 ? nullptr : data_input, reader);
      }
      return volume;
    }
    joined.append(data.substr(0, size_t(share)));
  }
  store_voxels(volume, joined, type, big_endian);
  return volume;
}

}  // namespace

Volume read_nrrd_memory(std::string_view bytes, const std::string& source, const ReadParams& params) {
  return read_nrrd_bytes(bytes, source, params, nullptr);
}

Volume read_nrrd(const std::string& path, const ReadParams& params) {
  const MappedInput input = map_input(path, params);
  return read_nrrd_bytes(input.bytes(), path, params, &input);
}

}  // namespace lamina
