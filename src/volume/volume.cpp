#include "lamina/volume/volume.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <limits>
#include <type_traits>

#include "lamina/common/error.h"
#include "lamina/volume/mapped_file.h"
#include "lamina/volume/sha256.h"

namespace lamina {

size_t voxel_size(VoxelType type) {
  switch (type) {
    case VoxelType::u8:
    case VoxelType::i8: return 1;
    case VoxelType::u16:
    case VoxelType::i16: return 2;
    case VoxelType::u32:
    case VoxelType::i32:
    case VoxelType::f32: return 4;
  }
  return 1;
}

std::string_view to_string(VoxelType type) {
  switch (type) {
    case VoxelType::u8: return "u8";
    case VoxelType::i8: return "i8";
    case VoxelType::u16: return "u16";
    case VoxelType::i16: return "i16";
    case VoxelType::u32: return "u32";
    case VoxelType::i32: return "i32";
    case VoxelType::f32: return "f32";
  }
  return "u8";
}

VoxelType parse_voxel_type(std::string_view text, const std::string& flag) {
  struct Name {
    std::string_view name;
    VoxelType type;
  };
  static constexpr Name kNames[] = {
      {"u8", VoxelType::u8},     {"uint8", VoxelType::u8},    {"uchar", VoxelType::u8},
      {"i8", VoxelType::i8},     {"int8", VoxelType::i8},     {"char", VoxelType::i8},
      {"u16", VoxelType::u16},   {"uint16", VoxelType::u16},  {"ushort", VoxelType::u16},
      {"i16", VoxelType::i16},   {"int16", VoxelType::i16},   {"short", VoxelType::i16},
      {"u32", VoxelType::u32},   {"uint32", VoxelType::u32},  {"uint", VoxelType::u32},
      {"i32", VoxelType::i32},   {"int32", VoxelType::i32},   {"int", VoxelType::i32},
      {"f32", VoxelType::f32},   {"float32", VoxelType::f32}, {"float", VoxelType::f32},
  };
  for (const Name& n : kNames)
    if (n.name == text) return n.type;
  throw_usage(flag, "unknown voxel type '" + std::string(text) + "' (use u8, i8, u16, i16, u32, i32 or f32)");
}

namespace {

template <typename T>
T load(const Volume& volume, size_t index) {
  T value;
  std::memcpy(&value, volume.voxels.data() + index * sizeof(T), sizeof(T));
  return value;
}

double stored_at(const Volume& volume, size_t index) {
  switch (volume.type) {
    case VoxelType::u8: return volume.voxels[index];
    case VoxelType::i8: return load<int8_t>(volume, index);
    case VoxelType::u16: return load<uint16_t>(volume, index);
    case VoxelType::i16: return load<int16_t>(volume, index);
    case VoxelType::u32: return load<uint32_t>(volume, index);
    case VoxelType::i32: return load<int32_t>(volume, index);
    case VoxelType::f32: return load<float>(volume, index);
  }
  return 0;
}

template <typename T>
ValueRange range_of(const Volume& volume, const ProgressFn& progress) {
  const size_t count = volume.voxels.size() / sizeof(T);
  if (count == 0) return {};
  ProgressCounter counter(progress, "reading", int64_t(count));
  counter.start();
  T lo = load<T>(volume, 0), hi = lo;
  constexpr size_t kWindow = (size_t(16) << 20) / sizeof(T);  // what a mapped volume reports read at a time
  for (size_t start = 0; start < count; start += kWindow) {
    const size_t end = std::min(count, start + kWindow);
    for (size_t i = start; i < end; ++i) {
      const T v = load<T>(volume, i);
      if constexpr (std::is_floating_point_v<T>) {
        if (!std::isfinite(v))
          throw_bad_input(volume.source, "voxel " + std::to_string(i) + " is " + (std::isnan(v) ? "NaN" : "infinite") +
                                             " (non-finite values are rejected)");
      }
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    note_voxels_read(volume.voxels, (end - start) * sizeof(T));
    counter.add(int64_t(end - start));
  }
  return {double(lo), double(hi)};
}

}  // namespace

double load_stored(const uint8_t* p, VoxelType type) {
  const auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return double(v);
  };
  switch (type) {
    case VoxelType::u8: return *p;
    case VoxelType::i8: return get(int8_t());
    case VoxelType::u16: return get(uint16_t());
    case VoxelType::i16: return get(int16_t());
    case VoxelType::u32: return get(uint32_t());
    case VoxelType::i32: return get(int32_t());
    case VoxelType::f32: return get(float());
  }
  return 0;
}

double stored_value(const Volume& volume, int64_t i, int64_t j, int64_t k) {
  return stored_at(volume, volume.index(i, j, k));
}

double data_value(const Volume& volume, int64_t i, int64_t j, int64_t k) {
  return volume.rescale_slope * stored_value(volume, i, j, k) + volume.rescale_intercept;
}

ValueRange data_range(const Volume& volume) {
  const double a = volume.rescale_slope * volume.stored_range.min + volume.rescale_intercept;
  const double b = volume.rescale_slope * volume.stored_range.max + volume.rescale_intercept;
  return {std::min(a, b), std::max(a, b)};
}

std::vector<float> data_values(const Volume& volume) {
  require_voxels_in_memory(volume, "a float copy of the samples");
  const size_t count = volume.voxels.size() / voxel_size(volume.type);
  std::vector<float> values(count);
  const bool identity = volume.rescale_slope == 1.0 && volume.rescale_intercept == 0.0;
  for (size_t i = 0; i < count; ++i) {
    const double s = stored_at(volume, i);
    values[i] = float(identity ? s : volume.rescale_slope * s + volume.rescale_intercept);
  }
  return values;
}

void update_stored_range(Volume& volume, const ProgressFn& progress) {
  switch (volume.type) {
    case VoxelType::u8: volume.stored_range = range_of<uint8_t>(volume, progress); break;
    case VoxelType::i8: volume.stored_range = range_of<int8_t>(volume, progress); break;
    case VoxelType::u16: volume.stored_range = range_of<uint16_t>(volume, progress); break;
    case VoxelType::i16: volume.stored_range = range_of<int16_t>(volume, progress); break;
    case VoxelType::u32: volume.stored_range = range_of<uint32_t>(volume, progress); break;
    case VoxelType::i32: volume.stored_range = range_of<int32_t>(volume, progress); break;
    case VoxelType::f32: volume.stored_range = range_of<float>(volume, progress); break;
  }
}

void check_geometry(const std::string& source, const glm::i64vec3& dims, const glm::dvec3& spacing,
                    VoxelType type, uint64_t max_bytes) {
  const auto dims_text = [&] {
    return std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z);
  };
  for (int a = 0; a < 3; ++a) {
    if (dims[a] <= 0) throw_bad_input(source, "dimensions " + dims_text() + " must all be positive");
    if (dims[a] > std::numeric_limits<int>::max())
      throw_bad_input(source, "dimension " + std::to_string(dims[a]) + " is too large");
  }
  // count = nx ny nz and bytes = count * size, each checked against overflow by division.
  const uint64_t limit = std::numeric_limits<uint64_t>::max();
  const uint64_t nx = uint64_t(dims.x), ny = uint64_t(dims.y), nz = uint64_t(dims.z), size = voxel_size(type);
  if (ny > limit / nx || nz > limit / (nx * ny) || size > limit / (nx * ny * nz))
    throw_bad_input(source, "dimensions " + dims_text() + " overflow a 64-bit byte count");
  const uint64_t bytes = nx * ny * nz * size;
  if (bytes > max_bytes)
    throw_bad_input(source, "dimensions " + dims_text() + " need " + std::to_string(bytes) +
                                " bytes, more than the limit of " + std::to_string(max_bytes));
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(spacing[a]) || spacing[a] <= 0)
      throw_bad_input(source, "spacing " + std::to_string(spacing.x) + " " + std::to_string(spacing.y) + " " +
                                  std::to_string(spacing.z) + " must be finite and positive");
}

glm::dvec3 volume_to_world(const Volume& volume, const glm::dvec3& local) {
  return volume.origin + volume.direction * local;
}

glm::dvec3 world_to_volume(const Volume& volume, const glm::dvec3& world) {
  // direction is orthonormal, so its inverse is its transpose.
  return glm::transpose(volume.direction) * (world - volume.origin);
}

Box world_bounds(const Volume& volume) {
  const glm::dvec3 e = volume.extent();
  Box box{glm::dvec3(std::numeric_limits<double>::infinity()), glm::dvec3(-std::numeric_limits<double>::infinity())};
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 corner((c & 1) ? e.x : 0.0, (c & 2) ? e.y : 0.0, (c & 4) ? e.z : 0.0);
    const glm::dvec3 p = volume_to_world(volume, corner);
    box.min = glm::min(box.min, p);
    box.max = glm::max(box.max, p);
  }
  return box;
}

std::string voxel_sha256(const Volume& volume) {
  return sha256_hex(std::string_view(reinterpret_cast<const char*>(volume.voxels.data()), volume.voxels.size()));
}

void require_voxels_in_memory(const Volume& volume, std::string_view what) {
  if (volume.chunks && volume.voxels.empty())
    throw_bad_input(volume.source, std::string(what) + " needs the samples in memory, and this volume is read from its "
                                   "chunks (larger than the memory or texture budget; --mode slice3d pages it)");
}

Volume volume_geometry(const Volume& v) {
  Volume g;
  g.dims = v.dims;
  g.spacing = v.spacing;
  g.origin = v.origin;
  g.direction = v.direction;
  g.type = v.type;
  g.rescale_slope = v.rescale_slope;
  g.rescale_intercept = v.rescale_intercept;
  g.stored_range = v.stored_range;
  g.stored_range_estimated = v.stored_range_estimated;
  g.source = v.source;
  g.notes = v.notes;
  g.arrays = v.arrays;
  g.array = v.array;
  g.chunks = v.chunks;
  return g;
}

}  // namespace lamina
