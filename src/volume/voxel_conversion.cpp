// File values to lamina's stored voxels: byte order, f64 to f32, one
// component or the magnitude of a tuple, with the stored range.
#include "lamina/volume/voxel_conversion.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "lamina/common/error.h"
#include "lamina/volume/reader_support.h"

namespace lamina::detail {

namespace {

void reverse_each(uint8_t* data, size_t count, size_t size) {
  for (size_t i = 0; i < count; ++i) std::reverse(data + i * size, data + (i + 1) * size);
}

}  // namespace

void store_voxels(Volume& volume, std::string_view bytes, FileType file_type, bool big_endian) {
  const size_t count = size_t(volume.voxel_count());
  const bool swap = big_endian != (std::endian::native == std::endian::big);
  volume.type = file_type.f64 ? VoxelType::f32 : file_type.type;
  volume.voxels.assign(count * voxel_size(volume.type), 0);
  if (!file_type.f64) {
    std::memcpy(volume.voxels.data(), bytes.data(), volume.voxels.size());
    if (swap && file_type.size() > 1) reverse_each(volume.voxels.data(), count, file_type.size());
  } else {
    for (size_t i = 0; i < count; ++i) {
      uint8_t raw[8];
      std::memcpy(raw, bytes.data() + 8 * i, 8);
      if (swap) std::reverse(raw, raw + 8);
      double d;
      std::memcpy(&d, raw, 8);
      if (!std::isfinite(d))
        throw_bad_input(volume.source, "voxel " + std::to_string(i) + " is " + (std::isnan(d) ? "NaN" : "infinite") +
                                           " (non-finite values are rejected)");
      if (std::abs(d) > double(std::numeric_limits<float>::max()))
        throw_bad_input(volume.source, "f64 voxel " + std::to_string(i) + " does not fit f32");
      const float f = float(d);
      std::memcpy(volume.voxels.data() + 4 * i, &f, 4);
    }
    volume.notes.push_back("f64 voxels converted to f32");
  }
  update_stored_range(volume);
}

namespace {

// Value `n` of `bytes` (file order) as double.
double file_value(std::string_view bytes, size_t n, FileType type, bool swap) {
  uint8_t raw[8];
  const size_t size = type.size();
  std::memcpy(raw, bytes.data() + n * size, size);
  if (swap) std::reverse(raw, raw + size);
  const auto as = [&](auto x) {
    std::memcpy(&x, raw, sizeof(x));
    return double(x);
  };
  if (type.f64) return as(double());
  switch (type.type) {
    case VoxelType::u8: return as(uint8_t());
    case VoxelType::i8: return as(int8_t());
    case VoxelType::u16: return as(uint16_t());
    case VoxelType::i16: return as(int16_t());
    case VoxelType::u32: return as(uint32_t());
    case VoxelType::i32: return as(int32_t());
    case VoxelType::f32: return as(float());
  }
  return 0;
}

}  // namespace

void store_tuples(Volume& volume, std::string_view bytes, FileType file_type, bool big_endian, int components,
                  int component) {
  const size_t count = size_t(volume.voxel_count());
  const size_t size = file_type.size();
  // Every caller's length check, once more where the bytes are read.
  if (bytes.size() / size / size_t(std::max(components, 1)) < count)
    throw_bad_input(volume.source, "the data holds " + std::to_string(bytes.size()) + " bytes, " +
                                       std::to_string(count) + " tuples of " + std::to_string(components) +
                                       " components need more");
  if (components == 1) return store_voxels(volume, bytes, file_type, big_endian);
  if (component >= 0) {
    std::string picked(count * size, '\0');
    for (size_t n = 0; n < count; ++n)
      std::memcpy(picked.data() + n * size, bytes.data() + (n * size_t(components) + size_t(component)) * size, size);
    return store_voxels(volume, picked, file_type, big_endian);
  }
  const bool swap = big_endian != (std::endian::native == std::endian::big);
  volume.type = VoxelType::f32;
  volume.voxels.assign(count * 4, 0);
  for (size_t n = 0; n < count; ++n) {
    double sum = 0;
    for (size_t c = 0; c < size_t(components); ++c) {
      const double v = file_value(bytes, n * size_t(components) + c, file_type, swap);
      sum += v * v;
    }
    const double magnitude = std::sqrt(sum);
    if (!std::isfinite(magnitude) || magnitude > double(std::numeric_limits<float>::max()))
      throw_bad_input(volume.source, "the magnitude of tuple " + std::to_string(n) + " is not a finite f32");
    const float f = float(magnitude);
    std::memcpy(volume.voxels.data() + 4 * n, &f, 4);
  }
  update_stored_range(volume);
}

VoxelConverter::VoxelConverter(std::string source, FileType type, bool big_endian, int components, int component)
    : source_(std::move(source)),
      type_(type),
      swap_(big_endian != (std::endian::native == std::endian::big)),
      components_(std::max(components, 1)),
      component_(component) {
  stored_ = type.f64 || (components_ > 1 && component_ < 0) ? VoxelType::f32 : type.type;
}

void VoxelConverter::convert(const uint8_t* tuple, uint8_t* out) {
  const std::string_view bytes(reinterpret_cast<const char*>(tuple), type_.size() * size_t(components_));
  const uint64_t n = count_;
  double value = 0;
  if (components_ > 1 && component_ < 0) {
    double sum = 0;
    for (size_t c = 0; c < size_t(components_); ++c) {
      const double v = file_value(bytes, c, type_, swap_);
      sum += v * v;
    }
    const double magnitude = std::sqrt(sum);
    if (!std::isfinite(magnitude) || magnitude > double(std::numeric_limits<float>::max()))
      throw_bad_input(source_, "the magnitude of tuple " + std::to_string(n) + " is not a finite f32");
    const float f = float(magnitude);
    std::memcpy(out, &f, 4);
    value = f;
  } else {
    const size_t size = type_.size();
    uint8_t raw[8];
    std::memcpy(raw, tuple + (components_ > 1 ? size_t(component_) * size : 0), size);
    if (swap_) std::reverse(raw, raw + size);
    if (type_.f64) {
      double d;
      std::memcpy(&d, raw, 8);
      if (!std::isfinite(d))
        throw_bad_input(source_, "voxel " + std::to_string(n) + " is " + (std::isnan(d) ? "NaN" : "infinite") +
                                     " (non-finite values are rejected)");
      if (std::abs(d) > double(std::numeric_limits<float>::max()))
        throw_bad_input(source_, "f64 voxel " + std::to_string(n) + " does not fit f32");
      const float f = float(d);
      std::memcpy(out, &f, 4);
      value = f;
    } else {
      std::memcpy(out, raw, size);
      value = file_value(std::string_view(reinterpret_cast<const char*>(raw), size), 0, type_, false);
      if (stored_ == VoxelType::f32 && !std::isfinite(value))
        throw_bad_input(source_, "voxel " + std::to_string(n) + " is " + (std::isnan(value) ? "NaN" : "infinite") +
                                     " (non-finite values are rejected)");
    }
  }
  lo_ = std::min(lo_, value);
  hi_ = std::max(hi_, value);
  ++count_;
}

namespace {

template <typename T>
void range_of_batch(const uint8_t* data, size_t n, uint64_t first, const std::string& source, double& lo, double& hi) {
  T l = std::numeric_limits<T>::max(), h = std::numeric_limits<T>::lowest();
  for (size_t i = 0; i < n; ++i) {
    T v;
    std::memcpy(&v, data + i * sizeof(T), sizeof(T));
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(v))
        throw_bad_input(source, "voxel " + std::to_string(first + i) + " is " + (std::isnan(v) ? "NaN" : "infinite") +
                                    " (non-finite values are rejected)");
    }
    l = std::min(l, v);
    h = std::max(h, v);
  }
  lo = std::min(lo, double(l));
  hi = std::max(hi, double(h));
}

}  // namespace

void VoxelConverter::update_range(const uint8_t* voxels, size_t n) {
  switch (stored_) {
    case VoxelType::u8: range_of_batch<uint8_t>(voxels, n, count_, source_, lo_, hi_); break;
    case VoxelType::i8: range_of_batch<int8_t>(voxels, n, count_, source_, lo_, hi_); break;
    case VoxelType::u16: range_of_batch<uint16_t>(voxels, n, count_, source_, lo_, hi_); break;
    case VoxelType::i16: range_of_batch<int16_t>(voxels, n, count_, source_, lo_, hi_); break;
    case VoxelType::u32: range_of_batch<uint32_t>(voxels, n, count_, source_, lo_, hi_); break;
    case VoxelType::i32: range_of_batch<int32_t>(voxels, n, count_, source_, lo_, hi_); break;
    case VoxelType::f32: range_of_batch<float>(voxels, n, count_, source_, lo_, hi_); break;
  }
  count_ += n;
}

void VoxelConverter::push(std::string_view bytes, const VoxelSink& out) {
  const size_t tuple = type_.size() * size_t(components_), voxel = voxel_size(stored_);
  constexpr size_t kBatch = size_t(1) << 20;  // voxels converted before they are handed on
  batch_.resize(kBatch * voxel);
  size_t filled = 0;
  const auto flush = [&] {
    if (filled > 0) out(batch_.data(), filled * voxel);
    filled = 0;
  };
  if (!carry_.empty()) {
    const size_t take = std::min(tuple - carry_.size(), bytes.size());
    carry_.append(bytes.substr(0, take));
    bytes.remove_prefix(take);
    if (carry_.size() < tuple) return;
    convert(reinterpret_cast<const uint8_t*>(carry_.data()), batch_.data());
    filled = 1;
    carry_.clear();
  }
  const size_t whole = bytes.size() / tuple;
  if (components_ == 1 && !type_.f64) {
    // One value per voxel, stored as it is (perhaps byte-swapped): whole batches at a time.
    flush();
    for (size_t t = 0; t < whole; t += kBatch) {
      const size_t n = std::min(kBatch, whole - t);
      std::memcpy(batch_.data(), bytes.data() + t * tuple, n * voxel);
      if (swap_ && voxel > 1) reverse_each(batch_.data(), n, voxel);
      update_range(batch_.data(), n);
      out(batch_.data(), n * voxel);
    }
  } else {
    for (size_t t = 0; t < whole; ++t) {
      convert(reinterpret_cast<const uint8_t*>(bytes.data()) + t * tuple, batch_.data() + filled * voxel);
      if (++filled == kBatch) flush();
    }
    flush();
  }
  carry_.assign(bytes.substr(whole * tuple));
}

}  // namespace lamina::detail
