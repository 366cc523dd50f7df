#include "lamina/volume/zarr_writer.h"

#include <blosc.h>
#include <lz4.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "lamina/common/error.h"
#include "lamina/common/parallel.h"
#include "lamina/volume/chunked_volume.h"
#include "lamina/volume/mapped_file.h"

namespace lamina {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// The Zarr dtype of a voxel type, little-endian.
const char* zarr_dtype(VoxelType type) {
  switch (type) {
    case VoxelType::u8: return "|u1";
    case VoxelType::i8: return "|i1";
    case VoxelType::u16: return "<u2";
    case VoxelType::i16: return "<i2";
    case VoxelType::u32: return "<u4";
    case VoxelType::i32: return "<i4";
    case VoxelType::f32: return "<f4";
  }
  return "|u1";
}

json compressor_json(const ConvertParams& p, VoxelType type) {
  switch (p.compressor) {
    case ZarrCompressor::blosc_lz4:
    case ZarrCompressor::blosc_zstd:
      return {{"id", "blosc"}, {"cname", p.compressor == ZarrCompressor::blosc_lz4 ? "lz4" : "zstd"},
              {"clevel", p.clevel}, {"shuffle", voxel_size(type) > 1 ? 1 : 0}, {"blocksize", 0}};
    case ZarrCompressor::zstd: return {{"id", "zstd"}, {"level", p.clevel}};
    case ZarrCompressor::zlib: return {{"id", "zlib"}, {"level", p.clevel}};
    case ZarrCompressor::gzip: return {{"id", "gzip"}, {"level", p.clevel}};
    case ZarrCompressor::lz4: return {{"id", "lz4"}, {"acceleration", 1}};
    case ZarrCompressor::none: return nullptr;
  }
  return nullptr;
}

// One chunk's bytes compressed as `compressor_json` says.
std::string compress_chunk(const std::vector<uint8_t>& raw, const ConvertParams& p, VoxelType type,
                           const std::string& path) {
  const auto fail = [&](const char* what) -> std::string { throw_bad_input(path, std::string("cannot compress a chunk (") + what + ")"); };
  std::string out;
  switch (p.compressor) {
    case ZarrCompressor::blosc_lz4:
    case ZarrCompressor::blosc_zstd: {
      out.resize(raw.size() + BLOSC_MAX_OVERHEAD);
      const int n = blosc_compress_ctx(p.clevel, voxel_size(type) > 1 ? BLOSC_SHUFFLE : BLOSC_NOSHUFFLE,
                                       voxel_size(type), raw.size(), raw.data(), out.data(), out.size(),
                                       p.compressor == ZarrCompressor::blosc_lz4 ? "lz4" : "zstd", 0, 1);
      if (n <= 0) return fail("blosc");
      out.resize(size_t(n));
      return out;
    }
    case ZarrCompressor::zstd: {
      out.resize(ZSTD_compressBound(raw.size()));
      const size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), p.clevel);
      if (ZSTD_isError(n)) return fail("zstd");
      out.resize(n);
      return out;
    }
    case ZarrCompressor::zlib:
    case ZarrCompressor::gzip: {
      // 15: a zlib stream; 15 + 16: a gzip member (what numcodecs' Zlib and GZip write).
      z_stream z{};
      if (deflateInit2(&z, p.clevel, Z_DEFLATED, p.compressor == ZarrCompressor::gzip ? 31 : 15, 8,
                       Z_DEFAULT_STRATEGY) != Z_OK)
        return fail("zlib");
      out.resize(deflateBound(&z, uLong(raw.size())) + 32);
      z.next_in = const_cast<Bytef*>(raw.data());
      z.avail_in = uInt(raw.size());
      z.next_out = reinterpret_cast<Bytef*>(out.data());
      z.avail_out = uInt(out.size());
      const int status = deflate(&z, Z_FINISH);
      deflateEnd(&z);
      if (status != Z_STREAM_END) return fail("zlib");
      out.resize(z.total_out);
      return out;
    }
    case ZarrCompressor::lz4: {
      // numcodecs' LZ4: the decoded size, 4 bytes little-endian, then one block.
      out.resize(4 + size_t(LZ4_compressBound(int(raw.size()))));
      const uint32_t size = uint32_t(raw.size());
      for (int b = 0; b < 4; ++b) out[size_t(b)] = char((size >> (8 * b)) & 0xff);
      const int n = LZ4_compress_default(reinterpret_cast<const char*>(raw.data()), out.data() + 4, int(raw.size()),
                                         int(out.size() - 4));
      if (n <= 0) return fail("lz4");
      out.resize(4 + size_t(n));
      return out;
    }
    case ZarrCompressor::none: return std::string(raw.begin(), raw.end());
  }
  return out;
}

void write_text(const fs::path& file, const std::string& text, const std::string& path) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  if (!out.flush()) throw_bad_input(path, "cannot write " + quote(file.string()));
}

// The mean of integer voxels rounds to the nearest value (a mean of a type's values fits it).
void store_voxel(uint8_t* p, VoxelType type, double v) {
  const auto put = [&](auto x) { std::memcpy(p, &x, sizeof x); };
  switch (type) {
    case VoxelType::u8: put(uint8_t(std::floor(v + 0.5))); break;
    case VoxelType::i8: put(int8_t(std::floor(v + 0.5))); break;
    case VoxelType::u16: put(uint16_t(std::floor(v + 0.5))); break;
    case VoxelType::i16: put(int16_t(std::floor(v + 0.5))); break;
    case VoxelType::u32: put(uint32_t(std::floor(v + 0.5))); break;
    case VoxelType::i32: put(int32_t(std::floor(v + 0.5))); break;
    case VoxelType::f32: put(float(v)); break;
  }
}

// One level of the pyramid being written: its planes arrive in order, and
// each chunk-thick slab of them is written once whole (or at the end).
class LevelWriter {
 public:
  LevelWriter(fs::path folder, glm::ivec3 dims, VoxelType type, const ConvertParams& params, std::string path,
              ConvertStats& stats)
      : folder_(std::move(folder)), dims_(dims), type_(type), params_(params), path_(std::move(path)), stats_(stats) {
    plane_bytes_ = size_t(dims.x) * size_t(dims.y) * voxel_size(type);
  }
  const glm::ivec3& dims() const { return dims_; }
  size_t plane_bytes() const { return plane_bytes_; }

  // Appends `n` planes; writes every chunk row now complete.
  void push(const uint8_t* planes, int n) {
    buffer_.insert(buffer_.end(), planes, planes + size_t(n) * plane_bytes_);
    const int c = params_.chunk;
    while (int(buffer_.size() / plane_bytes_) >= std::min(c, dims_.z - first_)) {
      const int rows = std::min(c, dims_.z - first_);
      if (rows <= 0) break;
      write_chunk_row(rows);
      buffer_.erase(buffer_.begin(), buffer_.begin() + std::ptrdiff_t(size_t(rows) * plane_bytes_));
      first_ += rows;
    }
  }
  bool done() const { return first_ >= dims_.z; }

 private:
  // The chunks of planes [first_, first_ + rows): padded to whole chunks with 0, as Zarr stores edge chunks.
  void write_chunk_row(int rows) {
    const int c = params_.chunk;
    const glm::ivec3 n = (dims_ + c - 1) / c;
    const size_t vs = voxel_size(type_);
    const int cz = first_ / c;
    std::atomic<int64_t> written{0};
    parallel_for(0, int64_t(n.x) * n.y, [&](int64_t cell) {
      const int cx = int(cell % n.x), cy = int(cell / n.x);
      std::vector<uint8_t> raw(size_t(c) * size_t(c) * size_t(c) * vs, 0);
      const int w = std::min(c, dims_.x - cx * c), h = std::min(c, dims_.y - cy * c);
      for (int k = 0; k < rows; ++k)
        for (int j = 0; j < h; ++j)
          std::memcpy(raw.data() + ((size_t(k) * c + size_t(j)) * c) * vs,
                      buffer_.data() + size_t(k) * plane_bytes_ + ((size_t(cy) * c + size_t(j)) * size_t(dims_.x) + size_t(cx) * c) * vs,
                      size_t(w) * vs);
      const std::string stored = compress_chunk(raw, params_, type_, path_);
      const fs::path file = folder_ / (std::to_string(cz) + "." + std::to_string(cy) + "." + std::to_string(cx));
      write_text(file, stored, path_);
      written += int64_t(stored.size());
    });
    stats_.chunks_written += int64_t(n.x) * n.y;
    stats_.bytes_written += written.load();
  }

  fs::path folder_;
  glm::ivec3 dims_;
  VoxelType type_;
  const ConvertParams& params_;
  std::string path_;
  ConvertStats& stats_;
  size_t plane_bytes_ = 0;
  std::vector<uint8_t> buffer_;
  int first_ = 0;  // the first plane of the buffer
};

// Averages plane pairs of a level into the planes of the next: each coarse
// sample is the mean of the up to 2 x 2 x 2 fine samples it covers.
class Halver {
 public:
  Halver(glm::ivec3 fine, VoxelType type) : fine_(fine), type_(type) {}
  // `b` null: `a` is the last plane of an odd count. Returns one coarse plane.
  std::vector<uint8_t> halve(const uint8_t* a, const uint8_t* b) const {
    const glm::ivec3 coarse = (fine_ + 1) / 2;
    const size_t vs = voxel_size(type_);
    std::vector<uint8_t> out(size_t(coarse.x) * size_t(coarse.y) * vs);
    parallel_for(0, coarse.y, [&](int64_t J) {
      for (int I = 0; I < coarse.x; ++I) {
        double sum = 0;
        int count = 0;
        for (const uint8_t* plane : {a, b}) {
          if (!plane) continue;
          for (int j = int(2 * J); j < std::min(int(2 * J) + 2, fine_.y); ++j)
            for (int i = 2 * I; i < std::min(2 * I + 2, fine_.x); ++i, ++count)
              sum += load_stored(plane + (size_t(j) * size_t(fine_.x) + size_t(i)) * vs, type_);
        }
        store_voxel(out.data() + (size_t(J) * size_t(coarse.x) + size_t(I)) * vs, type_, sum / count);
      }
    }, coarse.y * coarse.x >= (1 << 16) ? 0 : 1);
    return out;
  }

 private:
  glm::ivec3 fine_;
  VoxelType type_;
};

}  // namespace

ZarrCompressor parse_zarr_compressor(const std::string& text, const std::string& flag) {
  if (text == "blosc-lz4") return ZarrCompressor::blosc_lz4;
  if (text == "blosc-zstd" || text == "blosc") return ZarrCompressor::blosc_zstd;
  if (text == "zstd") return ZarrCompressor::zstd;
  if (text == "zlib") return ZarrCompressor::zlib;
  if (text == "gzip") return ZarrCompressor::gzip;
  if (text == "lz4") return ZarrCompressor::lz4;
  if (text == "none") return ZarrCompressor::none;
  throw_usage(flag, "expected blosc-lz4, blosc-zstd, zstd, zlib, gzip, lz4 or none, not " + quote(text));
}

int default_pyramid_levels(const glm::ivec3& dims) {
  int levels = 1;
  for (glm::ivec3 d = dims; std::max({d.x, d.y, d.z}) > 64; d = (d + 1) / 2) ++levels;
  return levels;
}

ConvertStats write_ome_zarr(const Volume& geometry, const SlabReader& read_slab, const std::string& path,
                            const ConvertParams& params) {
  // Step 1: the parameters and the folder.
  if (params.chunk < 1 || params.chunk > 1024) throw_usage("--chunk", "expected 1 to 1024 samples per chunk side");
  if (params.clevel < 1 || params.clevel > 9) throw_usage("--clevel", "expected 1 to 9");
  const int levels = params.levels > 0 ? params.levels : default_pyramid_levels(geometry.dims);
  if (levels > 16) throw_usage("--levels", "expected 1 to 16 levels");
  const bool rescaled = geometry.rescale_slope != 1.0 || geometry.rescale_intercept != 0.0;
  const VoxelType type = rescaled ? VoxelType::f32 : geometry.type;
  const int64_t slab_bytes = int64_t(geometry.dims.x) * geometry.dims.y * params.chunk * int64_t(voxel_size(type));
  // Held at once: the input slab, level 0's chunk-thick buffer, and the coarser levels' (each a quarter of the one above).
  if (params.memory_mb > 0 && double(slab_bytes) * 2.4 > double(params.memory_mb) * (1 << 20))
    throw_usage("--memory", "a slab of " + std::to_string(params.chunk) + " planes takes " +
                                std::to_string((slab_bytes >> 20) + 1) + " MB twice; give more memory or a smaller --chunk");
  std::error_code ec;
  if (fs::exists(path, ec) && !(fs::is_directory(path, ec) && fs::is_empty(path, ec)))
    throw_bad_input(path, "exists and is not an empty folder (lamina convert does not overwrite)");
  fs::create_directories(path, ec);
  if (ec) throw_bad_input(path, "cannot create the folder (" + ec.message() + ")");

  // Step 2: the metadata: a group, one array per level, the multiscale.
  ConvertStats stats;
  stats.levels = levels;
  std::vector<glm::ivec3> dims{geometry.dims};
  for (int l = 1; l < levels; ++l) dims.push_back((dims.back() + 1) / 2);
  write_text(fs::path(path) / ".zgroup", json{{"zarr_format", 2}}.dump(), path);
  json datasets = json::array();
  const glm::dvec3 first_sample = geometry.origin + 0.5 * geometry.spacing;
  for (int l = 0; l < levels; ++l) {
    const fs::path folder = fs::path(path) / std::to_string(l);
    fs::create_directories(folder, ec);
    if (ec) throw_bad_input(path, "cannot create " + quote(folder.string()));
    const glm::ivec3 d = dims[size_t(l)];
    const json zarray = {{"zarr_format", 2},
                         {"shape", {d.z, d.y, d.x}},
                         {"chunks", {params.chunk, params.chunk, params.chunk}},
                         {"dtype", zarr_dtype(type)},
                         {"compressor", compressor_json(params, type)},
                         {"fill_value", 0},
                         {"order", "C"},
                         {"filters", nullptr},
                         {"dimension_separator", "."}};
    write_text(folder / ".zarray", zarray.dump(1), path);
    // A level-l sample averages 2^l fine samples per axis: its spacing is 2^l
    // times theirs and its centre sits (2^l - 1) / 2 fine samples past the first's.
    const double f = std::ldexp(1.0, l);
    const glm::dvec3 spacing = geometry.spacing * f, translation = first_sample + 0.5 * (f - 1) * geometry.spacing;
    datasets.push_back({{"path", std::to_string(l)},
                        {"coordinateTransformations",
                         {{{"type", "scale"}, {"scale", {spacing.z, spacing.y, spacing.x}}},
                          {{"type", "translation"}, {"translation", {translation.z, translation.y, translation.x}}}}}});
  }
  const json axes = {{{"name", "z"}, {"type", "space"}}, {{"name", "y"}, {"type", "space"}}, {{"name", "x"}, {"type", "space"}}};
  const json attrs = {{"multiscales",
                       {{{"version", "0.4"},
                         {"name", fs::path(geometry.source).filename().string()},
                         {"axes", axes},
                         {"datasets", datasets},
                         {"type", "mean of 2x2x2"},
                         {"metadata", {{"method", "lamina convert"}, {"source", geometry.source}}}}}}};
  write_text(fs::path(path) / ".zattrs", attrs.dump(1), path);

  // Step 3: the voxels, slab by slab of chunk thickness, each level fed from
  // the one above by plane pairs.
  std::vector<LevelWriter> writers;
  std::vector<Halver> halvers;
  for (int l = 0; l < levels; ++l) {
    writers.emplace_back(fs::path(path) / std::to_string(l), dims[size_t(l)], type, params, path, stats);
    halvers.emplace_back(dims[size_t(l)], type);
  }
  std::vector<std::vector<uint8_t>> pending(static_cast<size_t>(levels));  // a plane of level l waiting for its pair
  std::vector<int> seen(size_t(levels), 0);                   // planes of level l pushed so far
  const std::function<void(int, const uint8_t*, int)> feed = [&](int l, const uint8_t* planes, int n) {
    writers[size_t(l)].push(planes, n);
    if (l + 1 >= levels) return;
    const size_t bytes = writers[size_t(l)].plane_bytes();
    for (int p = 0; p < n; ++p) {
      const uint8_t* plane = planes + size_t(p) * bytes;
      const bool last = ++seen[size_t(l)] == dims[size_t(l)].z;
      if (pending[size_t(l)].empty() && !last) {
        pending[size_t(l)].assign(plane, plane + bytes);
        continue;
      }
      const std::vector<uint8_t> coarse = pending[size_t(l)].empty()
                                              ? halvers[size_t(l)].halve(plane, nullptr)
                                              : halvers[size_t(l)].halve(pending[size_t(l)].data(), plane);
      pending[size_t(l)].clear();
      feed(l + 1, coarse.data(), 1);
    }
  };
  ProgressCounter counter(params.progress, "converting", geometry.dims.z);
  counter.start();
  for (int z = 0; z < geometry.dims.z; z += params.chunk) {
    const int n = std::min(params.chunk, geometry.dims.z - z);
    const Volume slab = read_slab(z, n);
    if (slab.dims != glm::ivec3(geometry.dims.x, geometry.dims.y, n) ||
        slab.voxels.size() != size_t(slab.voxel_count()) * voxel_size(slab.type))
      throw_bad_input(geometry.source, "a slab of the input is not the size asked for");
    stats.max_slab_bytes = std::max<int64_t>(stats.max_slab_bytes, int64_t(slab.voxels.size()));
    if (rescaled) {
      std::vector<uint8_t> values(size_t(slab.voxel_count()) * 4);
      const size_t vs = voxel_size(slab.type);
      for (size_t i = 0; i < size_t(slab.voxel_count()); ++i) {
        const float v = float(slab.rescale_slope * load_stored(slab.voxels.data() + i * vs, slab.type) + slab.rescale_intercept);
        std::memcpy(values.data() + 4 * i, &v, 4);
      }
      feed(0, values.data(), n);
    } else {
      feed(0, slab.voxels.data(), n);
    }
    counter.add(n);
  }
  for (const LevelWriter& w : writers)
    if (!w.done()) throw_bad_input(path, "a pyramid level was left unfinished");
  return stats;
}

ConvertStats convert_to_ome_zarr(const std::string& input, const std::optional<RawParams>& raw, ReadParams read,
                                 const std::string& output, const ConvertParams& params) {
  if (read.memory_mb == 0) read.memory_mb = params.memory_mb;
  if (!raw && is_chunked_path(input)) {
    const auto chunked = open_chunked_volume(input, read);
    return write_ome_zarr(chunked->geometry(), [&](int z, int n) {
      const glm::ivec3 d = chunked->geometry().dims;
      return chunked->read_region({0, 0, z}, {d.x, d.y, n});
    }, output, params);
  }
  // Its stored range is not needed: the pass over every voxel is the conversion's own.
  read.find_stored_range = false;
  const auto whole = std::make_shared<const Volume>(read_volume(input, raw, read));
  return write_ome_zarr(volume_geometry(*whole), [&](int z, int n) {
    // Whole planes are contiguous: a view of them, no copy.
    Volume slab = volume_geometry(*whole);
    slab.dims.z = n;
    const size_t plane = size_t(whole->dims.x) * size_t(whole->dims.y) * voxel_size(whole->type);
    slab.voxels = VoxelBuffer::view(whole->voxels.data() + size_t(z) * plane, size_t(n) * plane, whole);
    // Counted against a mapping's release window: the slabs before this one are done with.
    note_voxels_read(whole->voxels, uint64_t(n) * plane);
    return slab;
  }, output, params);
}

}  // namespace lamina
