// Zarr v2 and OME-Zarr: the metadata, the chunk codecs and the chunk source.
#include "lamina/volume/zarr.h"

#include <blosc.h>
#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "lamina/common/error.h"
#include "lamina/volume/chunked_volume.h"

namespace lamina {

namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace detail;

namespace detail {

namespace {

json parse_json(std::string_view text, const std::string& source) {
  json j = json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_discarded()) throw_bad_input(source, "malformed JSON");
  if (!j.is_object()) throw_bad_input(source, "the metadata is not a JSON object");
  return j;
}

// A list of positive integers (shape: >= 0) under `key`.
std::vector<int64_t> int_list(const json& j, const char* key, int64_t least, const std::string& source) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_array() || it->empty() || it->size() > 8)
    throw_bad_input(source, std::string("\"") + key + "\" is missing or not a list of 1 to 8 integers");
  std::vector<int64_t> out;
  for (const json& v : *it) {
    if (!v.is_number_integer() || v.get<int64_t>() < least || v.get<int64_t>() > (int64_t(1) << 40))
      throw_bad_input(source, std::string("\"") + key + "\" holds " + quote(v.dump()) + ", not an integer >= " +
                                  std::to_string(least));
    out.push_back(v.get<int64_t>());
  }
  return out;
}

// A Zarr v2 dtype: byte order, kind, size ("<u2", "|u1", ">f8", "|b1").
void parse_dtype(const json& j, ZarrArray& a, const std::string& source) {
  if (!j.is_string()) throw_bad_input(source, "\"dtype\" " + quote(j.dump()) + " is not a simple type (structured dtypes are not read)");
  const std::string d = j.get<std::string>();
  if (d.size() != 3 || (d[0] != '<' && d[0] != '>' && d[0] != '|'))
    throw_bad_input(source, "unsupported dtype " + quote(d));
  a.big_endian = d[0] == '>';
  const std::string kind = d.substr(1);
  if (kind == "u1" || kind == "b1") a.type = {VoxelType::u8};
  else if (kind == "i1") a.type = {VoxelType::i8};
  else if (kind == "u2") a.type = {VoxelType::u16};
  else if (kind == "i2") a.type = {VoxelType::i16};
  else if (kind == "u4") a.type = {VoxelType::u32};
  else if (kind == "i4") a.type = {VoxelType::i32};
  else if (kind == "f4") a.type = {VoxelType::f32};
  else if (kind == "f8") a.type = {VoxelType::f32, true};
  else
    throw_bad_input(source, "unsupported dtype " + quote(d) + " (lamina reads u1, i1, u2, i2, u4, i4, f4, f8 and b1)");
}

// The string under `key`, `otherwise` when there is none.
std::string string_field(const json& j, const char* key, const std::string& otherwise, const std::string& source) {
  const auto it = j.find(key);
  if (it == j.end()) return otherwise;
  if (!it->is_string()) throw_bad_input(source, std::string("\"") + key + "\" is not a string");
  return it->get<std::string>();
}

double parse_fill_value(const json& j, const std::string& source) {
  if (j.is_null()) return 0;
  if (j.is_boolean()) return j.get<bool>() ? 1 : 0;
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "NaN") return NAN;
    if (s == "Infinity") return INFINITY;
    if (s == "-Infinity") return -INFINITY;
  }
  throw_bad_input(source, "fill_value " + quote(j.dump()) + " is not a number");
}

const char* const kCompressors[] = {"blosc", "zlib", "gzip", "zstd", "lz4", "bz2", "lzma"};

}  // namespace

uint64_t ZarrArray::chunk_bytes() const {
  uint64_t n = type.size();
  for (const int64_t c : chunks) n *= uint64_t(c);
  return n;
}

ZarrArray parse_zarray(std::string_view text, const std::string& source) {
  const json j = parse_json(text, source);
  if (!j.contains("zarr_format") || j["zarr_format"] != 2)
    throw_bad_input(source, "zarr_format is not 2 (lamina reads Zarr v2)");
  ZarrArray a;
  a.shape = int_list(j, "shape", 0, source);
  a.chunks = int_list(j, "chunks", 1, source);
  if (a.chunks.size() != a.shape.size())
    throw_bad_input(source, "\"chunks\" has " + std::to_string(a.chunks.size()) + " dimensions, \"shape\" " +
                                std::to_string(a.shape.size()));
  if (!j.contains("dtype")) throw_bad_input(source, "no \"dtype\"");
  parse_dtype(j["dtype"], a, source);
  // A chunk is held whole in memory once decoded: 2 GiB is far beyond any real one.
  double chunk_bytes = double(a.type.size());
  for (const int64_t c : a.chunks) chunk_bytes *= double(c);
  if (chunk_bytes > double(uint64_t(1) << 31))
    throw_bad_input(source, "a chunk of " + std::to_string(uint64_t(std::min(chunk_bytes, 1e19))) +
                                " bytes is too large to decode");
  const std::string order = string_field(j, "order", "C", source);
  if (order != "C" && order != "F") throw_bad_input(source, "order " + quote(order) + " is neither C nor F");
  a.fortran_order = order == "F";
  a.fill_value = parse_fill_value(j.contains("fill_value") ? j["fill_value"] : json(), source);
  if (a.type.type != VoxelType::f32) {
    // An integer fill value must be one of the type's values.
    const size_t bits = 8 * a.type.size();
    const bool sign = a.type.type == VoxelType::i8 || a.type.type == VoxelType::i16 || a.type.type == VoxelType::i32;
    const double lo = sign ? -std::ldexp(1.0, int(bits) - 1) : 0, hi = std::ldexp(1.0, int(bits) - int(sign)) - 1;
    if (!(a.fill_value >= lo && a.fill_value <= hi) || a.fill_value != std::floor(a.fill_value))
      throw_bad_input(source, "fill_value " + quote(j["fill_value"].dump()) + " is not a value of its dtype");
  }
  const std::string separator = string_field(j, "dimension_separator", ".", source);
  if (separator != "." && separator != "/")
    throw_bad_input(source, "dimension_separator " + quote(separator) + " is neither . nor /");
  a.separator = separator[0];
  const json filters = j.contains("filters") ? j["filters"] : json();
  if (!filters.is_null() && !(filters.is_array() && filters.empty())) {
    const std::string id = filters.is_array() && filters[0].is_object() ? string_field(filters[0], "id", "?", source) : "?";
    throw_bad_input(source, "filter " + quote(id) + " is not supported (lamina reads arrays without filters)");
  }
  const json compressor = j.contains("compressor") ? j["compressor"] : json();
  if (!compressor.is_null()) {
    if (!compressor.is_object() || !compressor.contains("id") || !compressor["id"].is_string())
      throw_bad_input(source, "\"compressor\" has no \"id\"");
    a.compressor = compressor["id"].get<std::string>();
    if (std::find(std::begin(kCompressors), std::end(kCompressors), a.compressor) == std::end(kCompressors))
      throw_bad_input(source, "unknown compressor " + quote(a.compressor) +
                                  " (lamina reads blosc, zlib, gzip, zstd, lz4, bz2, lzma or none)");
    if (a.compressor == "lzma" && compressor.contains("format") && compressor["format"] != 1)
      throw_bad_input(source, "lzma format " + compressor["format"].dump() + " is not read (only the xz container, 1)");
  }
  return a;
}

std::vector<uint8_t> decode_zarr_chunk(std::string_view stored, const ZarrArray& array, const std::string& source,
                                       const std::string& what) {
  const uint64_t expected = array.chunk_bytes();
  const auto wrong_size = [&](uint64_t got) {
    throw_bad_input(source, "chunk " + quote(what) + " decodes to " + std::to_string(got) + " bytes, a chunk is " +
                                std::to_string(expected));
  };
  const auto to_bytes = [](const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); };
  const std::string& c = array.compressor;
  if (c.empty()) {
    if (stored.size() != expected) wrong_size(stored.size());
    return std::vector<uint8_t>(stored.begin(), stored.end());
  }
  if (c == "blosc") {
    size_t nbytes = 0;
    if (blosc_cbuffer_validate(stored.data(), stored.size(), &nbytes) < 0)
      throw_bad_input(source, "chunk " + quote(what) + " is not a whole blosc buffer");
    if (nbytes != expected) wrong_size(nbytes);
    std::vector<uint8_t> out(expected);
    if (expected > 0 && blosc_decompress_ctx(stored.data(), out.data(), out.size(), 1) != int(expected))
      throw_bad_input(source, "chunk " + quote(what) + " holds corrupt blosc data");
    return out;
  }
  if (c == "zlib" || c == "gzip") {
    const std::string out = inflate_prefix(stored, expected + 1, source, "chunk " + quote(what));
    if (out.size() != expected) wrong_size(out.size());
    return to_bytes(out);
  }
  if (c == "zstd") {
    const unsigned long long size = ZSTD_getFrameContentSize(stored.data(), stored.size());
    if (size == ZSTD_CONTENTSIZE_ERROR) throw_bad_input(source, "chunk " + quote(what) + " is not a zstd frame");
    if (size != ZSTD_CONTENTSIZE_UNKNOWN && size != expected) wrong_size(size);
    std::vector<uint8_t> out(expected);
    const size_t n = ZSTD_decompress(out.data(), out.size(), stored.data(), stored.size());
    if (ZSTD_isError(n))
      throw_bad_input(source, "chunk " + quote(what) + " holds corrupt zstd data (" + ZSTD_getErrorName(n) + ")");
    if (n != expected) wrong_size(n);
    return out;
  }
  if (c == "lz4") {
    // numcodecs' LZ4: the decoded size, 4 bytes little-endian, then one LZ4 block.
    if (stored.size() < 4) throw_bad_input(source, "chunk " + quote(what) + " is too short for an LZ4 chunk");
    const uint32_t size = uint32_t(uint8_t(stored[0])) | uint32_t(uint8_t(stored[1])) << 8 |
                          uint32_t(uint8_t(stored[2])) << 16 | uint32_t(uint8_t(stored[3])) << 24;
    if (size != expected) wrong_size(size);
    return to_bytes(lz4_block(stored.substr(4), expected, source, "chunk " + quote(what)));
  }
  const std::string out = c == "bz2" ? bunzip2_prefix(stored, expected + 1, source, "chunk " + quote(what))
                                     : unxz_prefix(stored, expected + 1, source, "chunk " + quote(what));
  if (out.size() != expected) wrong_size(out.size());
  return to_bytes(out);
}

namespace {

// The channels' windows of .zattrs "omero" (OmeWindow); anything malformed is an unknown window.
std::vector<OmeWindow> parse_omero_windows(const json& attrs) {
  std::vector<OmeWindow> out;
  if (!attrs.contains("omero") || !attrs["omero"].is_object()) return out;
  const json& omero = attrs["omero"];
  if (!omero.contains("channels") || !omero["channels"].is_array()) return out;
  for (const json& channel : omero["channels"]) {
    OmeWindow w;
    const json* window = channel.is_object() && channel.contains("window") ? &channel["window"] : nullptr;
    const auto pair = [&](const char* lo, const char* hi) {
      if (!window || !window->is_object() || !window->contains(lo) || !window->contains(hi)) return false;
      const json &a = (*window)[lo], &b = (*window)[hi];
      if (!a.is_number() || !b.is_number()) return false;
      const double x = a.get<double>(), y = b.get<double>();
      if (!std::isfinite(x) || !std::isfinite(y) || x > y) return false;
      w = {true, x, y, std::string(lo) + "/" + hi};
      return true;
    };
    if (!pair("min", "max")) pair("start", "end");
    out.push_back(w);
  }
  return out;
}

}  // namespace

OmeMultiscale parse_ome_multiscale(std::string_view text, const std::string& source) {
  const json j = parse_json(text, source);
  const json* list = j.contains("multiscales") ? &j["multiscales"] : nullptr;
  if (!list) throw_bad_input(source, "no OME-Zarr \"multiscales\" (and no .zarray: not a Zarr array)");
  if (!list->is_array() || list->empty() || !(*list)[0].is_object())
    throw_bad_input(source, "\"multiscales\" is not a list of multiscale objects");
  const json& m = (*list)[0];
  OmeMultiscale out;
  out.version = string_field(m, "version", "", source);
  // Axes: 0.4 objects {name, type, unit}, 0.3 names; none before 0.3.
  if (m.contains("axes")) {
    if (!m["axes"].is_array() || m["axes"].empty() || m["axes"].size() > 8)
      throw_bad_input(source, "\"axes\" is not a list of 1 to 8 axes");
    for (const json& a : m["axes"]) {
      OmeAxis axis;
      if (a.is_string()) {
        axis.name = a.get<std::string>();
      } else if (a.is_object() && a.contains("name") && a["name"].is_string()) {
        axis.name = a["name"].get<std::string>();
        if (a.contains("type") && a["type"].is_string()) axis.type = a["type"].get<std::string>();
        if (a.contains("unit") && a["unit"].is_string()) axis.unit = a["unit"].get<std::string>();
      } else {
        throw_bad_input(source, "axis " + quote(a.dump()) + " has no name");
      }
      out.axes.push_back(axis);
    }
  }
  // Transforms: a list of {type: scale | translation | identity}, per axis.
  const auto transforms = [&](const json& owner, std::vector<double>& scale, std::vector<double>& translation) {
    if (!owner.contains("coordinateTransformations")) return;
    const json& t = owner["coordinateTransformations"];
    if (!t.is_array()) throw_bad_input(source, "\"coordinateTransformations\" is not a list");
    for (const json& x : t) {
      const std::string type = x.is_object() ? string_field(x, "type", "", source) : "";
      if (type == "identity") continue;
      if (type != "scale" && type != "translation")
        throw_bad_input(source, "coordinate transformation " + quote(x.dump()) + " is not a scale or translation");
      if (!x.contains(type)) throw_bad_input(source, "a " + type + " transformation without values (a path is not read)");
      const json& values = x[type];
      if (!values.is_array() || values.empty() || values.size() > 8)
        throw_bad_input(source, "the " + type + " values are not a list of 1 to 8 numbers");
      std::vector<double>& to = type == "scale" ? scale : translation;
      to.clear();
      for (const json& v : values) {
        if (!v.is_number() || !std::isfinite(v.get<double>()))
          throw_bad_input(source, "the " + type + " holds " + quote(v.dump()) + ", not a finite number");
        to.push_back(v.get<double>());
      }
    }
  };
  std::vector<double> global_scale, global_translation;
  transforms(m, global_scale, global_translation);
  if (!m.contains("datasets") || !m["datasets"].is_array() || m["datasets"].empty())
    throw_bad_input(source, "the multiscale has no \"datasets\"");
  for (const json& d : m["datasets"]) {
    if (!d.is_object() || !d.contains("path") || !d["path"].is_string())
      throw_bad_input(source, "a dataset of the multiscale has no \"path\"");
    OmeLevel level;
    level.path = d["path"].get<std::string>();
    if (level.path.empty() || level.path.find("..") != std::string::npos || level.path[0] == '/')
      throw_bad_input(source, "dataset path " + quote(level.path) + " is not a folder inside the group");
    transforms(d, level.scale, level.translation);
    // world = (index * s + t) * S + T, axis by axis.
    const size_t n = std::max({level.scale.size(), level.translation.size(), global_scale.size(),
                               global_translation.size()});
    const auto at = [](const std::vector<double>& v, size_t i, double none) { return i < v.size() ? v[i] : none; };
    std::vector<double> scale(n), translation(n);
    for (size_t i = 0; i < n; ++i) {
      scale[i] = at(level.scale, i, 1) * at(global_scale, i, 1);
      translation[i] = at(level.translation, i, 0) * at(global_scale, i, 1) + at(global_translation, i, 0);
    }
    level.scale = scale;
    level.translation = translation;
    out.levels.push_back(level);
  }
  out.windows = parse_omero_windows(j);
  return out;
}

}  // namespace detail

namespace {

// Which array dimension is x, y, z, c and t (-1: absent).
struct AxisMap {
  int x = -1, y = -1, z = -1, c = -1, t = -1;
};

AxisMap map_axes(const std::vector<OmeAxis>& axes, size_t ndim, const std::string& source) {
  AxisMap m;
  std::vector<OmeAxis> named = axes;
  if (named.empty()) {
    // Unnamed (bare arrays, OME-Zarr before 0.3): t, c, z, y, x from the end.
    static const char* const order[] = {"t", "c", "z", "y", "x"};
    if (ndim < 2 || ndim > 5) throw_bad_input(source, "an array of " + std::to_string(ndim) + " dimensions without named axes (2 to 5 are read)");
    for (size_t i = 0; i < ndim; ++i) named.push_back({order[5 - ndim + i], "", ""});
  }
  if (named.size() != ndim)
    throw_bad_input(source, "the multiscale names " + std::to_string(named.size()) + " axes, the array has " +
                                std::to_string(ndim) + " dimensions");
  for (size_t i = 0; i < named.size(); ++i) {
    const std::string name = lower(named[i].name), type = lower(named[i].type);
    int* slot = name == "x" ? &m.x : name == "y" ? &m.y : name == "z" ? &m.z
              : (name == "c" || type == "channel") ? &m.c : (name == "t" || type == "time") ? &m.t : nullptr;
    if (!slot) throw_bad_input(source, "axis " + quote(named[i].name) + " is none of t, c, z, y, x");
    if (*slot >= 0) throw_bad_input(source, "axis " + quote(named[i].name) + " is named twice");
    *slot = int(i);
  }
  if (m.x < 0 || m.y < 0) throw_bad_input(source, "the axes have no x and y");
  return m;
}

// Chunks of one array: the 3D part at the chosen channel and time.
class ZarrChunks : public ChunkSource {
 public:
  ZarrChunks(std::string folder, ZarrArray array, AxisMap axes, int channel, int time, VoxelType stored,
             std::string source)
      : folder_(std::move(folder)), array_(std::move(array)), axes_(axes), fixed_(array_.shape.size(), 0),
        stored_(stored), source_(std::move(source)) {
    if (axes_.c >= 0) fixed_[size_t(axes_.c)] = channel;
    if (axes_.t >= 0) fixed_[size_t(axes_.t)] = time;
    // Element strides within a decoded chunk: C order, the last dimension
    // fastest; F order, the first.
    const size_t n = array_.chunks.size();
    stride_.assign(n, 1);
    if (array_.fortran_order)
      for (size_t d = 1; d < n; ++d) stride_[d] = stride_[d - 1] * array_.chunks[d - 1];
    else
      for (size_t d = n - 1; d-- > 0;) stride_[d] = stride_[d + 1] * array_.chunks[d + 1];
  }

  std::vector<uint8_t> decode_chunk(const glm::ivec3& index, int64_t& bytes_read, bool& missing) override {
    // Step 1: the chunk's key and its samples in the 3D volume.
    const size_t n = array_.shape.size();
    std::vector<int64_t> chunk(n), offset(n, 0);  // chunk index, and the 3D part's first element in it
    const int dim[3] = {axes_.x, axes_.y, axes_.z};
    glm::ivec3 size(1);
    for (size_t d = 0; d < n; ++d) {
      chunk[d] = fixed_[d] / array_.chunks[d];
      offset[d] = fixed_[d] % array_.chunks[d];
    }
    for (int a = 0; a < 3; ++a) {
      if (dim[a] < 0) continue;
      const size_t d = size_t(dim[a]);
      chunk[d] = index[a];
      const int64_t lo = int64_t(index[a]) * array_.chunks[d];
      size[a] = int(std::min(array_.chunks[d], array_.shape[d] - lo));
    }
    std::string key;
    for (size_t d = 0; d < n; ++d) key += (d ? std::string(1, array_.separator) : "") + std::to_string(chunk[d]);
    const VoxelType stored = stored_;
    const size_t count = size_t(size.x) * size_t(size.y) * size_t(size.z);

    // Step 2: the stored chunk, or the fill value where the store has none.
    const fs::path file = fs::path(folder_) / key;
    std::error_code ec;
    if (!fs::exists(file, ec)) {
      missing = true;
      return filled(count, stored);
    }
    const std::string bytes = read_file_bytes(file.string());
    bytes_read += int64_t(bytes.size());
    const std::vector<uint8_t> decoded = decode_zarr_chunk(bytes, array_, source_, key);

    // Step 3: the 3D part's elements, x fastest, then lamina's stored voxels.
    const size_t es = array_.type.size();
    std::vector<uint8_t> gathered(count * es);
    int64_t base = 0;
    for (size_t d = 0; d < n; ++d) base += offset[d] * stride_[d];
    const int64_t sx = axes_.x >= 0 ? stride_[size_t(axes_.x)] : 0, sy = axes_.y >= 0 ? stride_[size_t(axes_.y)] : 0,
                  sz = axes_.z >= 0 ? stride_[size_t(axes_.z)] : 0;
    uint8_t* out = gathered.data();
    for (int k = 0; k < size.z; ++k)
      for (int j = 0; j < size.y; ++j) {
        const int64_t row = base + k * sz + j * sy;
        if (sx == 1) {
          std::memcpy(out, decoded.data() + size_t(row) * es, size_t(size.x) * es);
          out += size_t(size.x) * es;
        } else {
          for (int i = 0; i < size.x; ++i, out += es) std::memcpy(out, decoded.data() + size_t(row + i * sx) * es, es);
        }
      }
    VoxelConverter converter(source_, array_.type, array_.big_endian, 1, 0);
    std::vector<uint8_t> voxels;
    voxels.reserve(count * voxel_size(stored));
    converter.push(std::string_view(reinterpret_cast<const char*>(gathered.data()), gathered.size()),
                   [&](const uint8_t* v, size_t b) { voxels.insert(voxels.end(), v, v + b); });
    return voxels;
  }

 private:
  std::vector<uint8_t> filled(size_t count, VoxelType type) const {
    const double v = array_.fill_value;
    uint8_t one[4] = {};
    const auto put = [&](auto x) { std::memcpy(one, &x, sizeof x); };
    switch (type) {
      case VoxelType::u8: put(uint8_t(v)); break;
      case VoxelType::i8: put(int8_t(v)); break;
      case VoxelType::u16: put(uint16_t(v)); break;
      case VoxelType::i16: put(int16_t(v)); break;
      case VoxelType::u32: put(uint32_t(v)); break;
      case VoxelType::i32: put(int32_t(v)); break;
      case VoxelType::f32: put(float(v)); break;
    }
    const size_t size = voxel_size(type);
    std::vector<uint8_t> out(count * size);
    for (size_t i = 0; i < count; ++i) std::memcpy(out.data() + i * size, one, size);
    return out;
  }

  std::string folder_;
  ZarrArray array_;
  AxisMap axes_;
  std::vector<int64_t> fixed_;   // per dimension: the chosen index along c and t, 0 elsewhere
  std::vector<int64_t> stride_;  // per dimension: elements between neighbours within a chunk
  VoxelType stored_;
  std::string source_;
};

// The index chosen along an axis of `size` (-1: none given, 0 with a note when it holds several).
int choose_index(int asked, int64_t size, const char* flag, const char* what, const std::string& source,
                 std::vector<std::string>& notes) {
  if (asked >= 0 && asked >= size)
    throw_bad_input(source, std::string(flag) + " " + std::to_string(asked) + " is past the " + std::to_string(size) +
                                " " + what + " the data holds");
  if (asked < 0 && size > 1)
    notes.push_back(std::string(what) + " 0 of " + std::to_string(size) + " (" + flag + " N chooses another)");
  return std::max(asked, 0);
}

}  // namespace

int pyramid_levels(const std::string& path) {
  std::string root = path;
  while (root.size() > 1 && root.back() == '/') root.pop_back();
  std::error_code ec;
  const fs::path attrs = fs::path(root) / ".zattrs";
  if (!fs::is_directory(root, ec) || fs::exists(fs::path(root) / ".zarray", ec) || !fs::exists(attrs, ec)) return 1;
  return std::max(int(parse_ome_multiscale(read_file_bytes(attrs.string()), attrs.string()).levels.size()), 1);
}

std::unique_ptr<ChunkedVolume> open_zarr(const std::string& path, const ReadParams& params) {
  std::string root = path;
  while (root.size() > 1 && root.back() == '/') root.pop_back();
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throw_bad_input(path, "is not a Zarr folder");

  // Step 1: the array, directly or through the OME-Zarr multiscale.
  std::string folder = root;
  OmeMultiscale multiscale;
  bool ome = false;
  std::vector<std::string> notes;
  if (!fs::exists(fs::path(root) / ".zarray", ec)) {
    const std::string attrs = (fs::path(root) / ".zattrs").string();
    if (!fs::exists(attrs, ec)) throw_bad_input(path, "holds neither .zarray nor .zattrs (not a Zarr array or OME-Zarr group)");
    multiscale = parse_ome_multiscale(read_file_bytes(attrs), attrs);
    ome = true;
    const int levels = int(multiscale.levels.size());
    if (params.level < 0 || params.level >= levels)
      throw_bad_input(path, "--level " + std::to_string(params.level) + " is past its " + std::to_string(levels) +
                                " levels (0 to " + std::to_string(levels - 1) + ")");
    folder = (fs::path(root) / multiscale.levels[size_t(params.level)].path).string();
    if (levels > 1)
      notes.push_back("level " + std::to_string(params.level) + " of " + std::to_string(levels) +
                      " (--level N chooses another)");
  } else if (params.level != 0) {
    throw_bad_input(path, "--level: a bare Zarr array has one level");
  }
  const std::string zarray = (fs::path(folder) / ".zarray").string();
  if (!fs::exists(zarray, ec)) throw_bad_input(path, "no array " + quote(zarray));
  const ZarrArray array = parse_zarray(read_file_bytes(zarray), zarray);
  const size_t ndim = array.shape.size();
  const AxisMap axes = map_axes(multiscale.axes, ndim, zarray);
  if (ome)
    for (const std::vector<double>* v :
         {&multiscale.levels[size_t(params.level)].scale, &multiscale.levels[size_t(params.level)].translation})
      if (!v->empty() && v->size() != ndim)
        throw_bad_input(path, "a coordinate transformation has " + std::to_string(v->size()) + " values for " +
                                  std::to_string(ndim) + " axes");

  // Step 2: the 3D part and its geometry.
  Volume g;
  g.source = path;
  const int dim[3] = {axes.x, axes.y, axes.z};
  glm::i64vec3 dims(1);
  glm::ivec3 chunk(1);
  glm::dvec3 scale(1.0), first(0.0);
  const OmeLevel* level = ome ? &multiscale.levels[size_t(params.level)] : nullptr;
  for (int a = 0; a < 3; ++a) {
    if (dim[a] < 0) continue;
    const size_t d = size_t(dim[a]);
    dims[a] = array.shape[d];
    chunk[a] = int(std::min<int64_t>(array.chunks[d], std::max<int64_t>(array.shape[d], 1)));
    if (level && !level->scale.empty()) scale[a] = level->scale[d];
    if (level && !level->translation.empty()) first[a] = level->translation[d];
  }
  const FileType type = array.type;
  check_geometry(path, dims, scale, type.f64 ? VoxelType::f32 : type.type, std::numeric_limits<uint64_t>::max());
  g.dims = glm::ivec3(dims);
  g.type = type.f64 ? VoxelType::f32 : type.type;
  g.spacing = scale;
  set_first_sample(g, first);
  const int channel = axes.c >= 0 ? choose_index(params.channel, array.shape[size_t(axes.c)], "--channel", "channel", path, notes) : 0;
  const int time = axes.t >= 0 ? choose_index(params.time, array.shape[size_t(axes.t)], "--time", "time point", path, notes) : 0;
  if (axes.c < 0 && params.channel > 0) throw_bad_input(path, "--channel: the data has no c axis");
  if (axes.t < 0 && params.time > 0) throw_bad_input(path, "--time: the data has no t axis");
  if (type.f64) notes.push_back("f64 voxels converted to f32");
  if (ome && !multiscale.axes.empty() && axes.x >= 0 && !multiscale.axes[size_t(axes.x)].unit.empty())
    notes.push_back("spacing in " + multiscale.axes[size_t(axes.x)].unit);
  if (!ome) notes.push_back("a bare Zarr array: spacing 1 and origin 0 (no OME-Zarr metadata)");
  g.notes = notes;
  g.array = ome ? "OME-Zarr " + (multiscale.version.empty() ? std::string("multiscale") : multiscale.version) +
                      " level " + std::to_string(params.level)
                : "Zarr array";
  const VoxelType stored = g.type;
  auto source = std::make_unique<ZarrChunks>(folder, array, axes, channel, time, stored, path);
  auto chunked = std::make_unique<ChunkedVolume>(std::move(g), chunk, std::move(source), chunk_cache_bytes(params.memory_mb));
  // The channel's omero window, the same at every level: a first range (read_chunked_in_place).
  if (ome && size_t(channel) < multiscale.windows.size() && multiscale.windows[size_t(channel)].known) {
    const OmeWindow& w = multiscale.windows[size_t(channel)];
    chunked->set_metadata_range({w.lo, w.hi}, "the omero window's " + w.from);
  }
  return chunked;
}

}  // namespace lamina
