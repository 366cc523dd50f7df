#include "lamina/volume/reader_support.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <limits>
#include <type_traits>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/volume/voxel_cache.h"

namespace fs = std::filesystem;

namespace lamina::detail {

namespace {

void check_regular_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw_bad_input(path, "no such file");
  if (!fs::is_regular_file(status)) throw_bad_input(path, "not a regular file");
}

thread_local const ProgressFn* read_progress = nullptr;

uint64_t file_size_of(const std::string& path) {
  std::error_code ec;
  const uint64_t size = fs::file_size(path, ec);
  if (ec) throw_bad_input(path, "cannot read the file size (" + ec.message() + ")");
  return size;
}

}  // namespace

const ProgressFn& current_read_progress() {
  static const ProgressFn none;
  return read_progress ? *read_progress : none;
}

ReadProgressScope::ReadProgressScope(const ProgressFn& progress) : previous_(read_progress) {
  read_progress = progress ? &progress : nullptr;
}

ReadProgressScope::~ReadProgressScope() { read_progress = previous_; }

std::string read_file_bytes(const std::string& path) {
  check_regular_file(path);
  return read_file_range(path, 0, file_size_of(path));
}

std::string read_file_range(const std::string& path, uint64_t offset, uint64_t length) {
  check_regular_file(path);
  const uint64_t size = file_size_of(path);
  const uint64_t available = offset < size ? size - offset : 0;
  std::string bytes(size_t(std::min(length, available)), '\0');
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_bad_input(path, "cannot open the file");
  in.seekg(std::streamoff(offset));
  // In chunks of 16 MiB when someone follows the progress.
  ProgressCounter progress(current_read_progress(), "reading", int64_t(bytes.size()));
  progress.start();
  const size_t chunk = current_read_progress() ? size_t(16) << 20 : std::max<size_t>(bytes.size(), 1);
  for (size_t at = 0; at < bytes.size(); at += chunk) {
    const size_t n = std::min(chunk, bytes.size() - at);
    in.read(bytes.data() + at, std::streamsize(n));
    if (size_t(in.gcount()) != n) throw_bad_input(path, "read error");
    progress.add(int64_t(n));
  }
  return bytes;
}


std::vector<double> parse_numbers(std::string_view rest, size_t expected, const std::string& source, const char* what) {
  std::vector<double> values;
  while (true) {
    const size_t start = rest.find_first_not_of(" \t\r\n");
    if (start == std::string_view::npos) break;
    size_t end = rest.find_first_of(" \t\r\n", start);
    if (end == std::string_view::npos) end = rest.size();
    const std::optional<double> v = parse_double(rest.substr(start, end - start));
    if (!v) throw_bad_input(source, std::string(what) + ": bad number " + quote(rest.substr(start, end - start)));
    if (values.size() == expected && expected != 0) throw_bad_input(source, std::string(what) + ": too many values");
    values.push_back(*v);
    rest = rest.substr(end);
  }
  if (expected != 0 && values.size() != expected)
    throw_bad_input(source, std::string(what) + ": expected " + std::to_string(expected) + " values, got " +
                                std::to_string(values.size()));
  return values;
}

// Ascii values written as the file's type, in native byte order.
std::string encode_ascii(std::string_view text, size_t count, FileType type, const std::string& source, const char* what) {
  const std::vector<double> values = parse_numbers(text, count, source, what);
  std::string out(count * type.size(), '\0');
  for (size_t i = 0; i < count; ++i) {
    const double v = values[i];
    const auto put = [&](auto x, double lo, double hi) {
      if (!(v >= lo && v <= hi) || (std::is_integral_v<decltype(x)> && v != std::floor(v)))
        throw_bad_input(source, "ascii value " + std::to_string(v) + " does not fit " + std::string(to_string(type.type)));
      x = decltype(x)(v);
      std::memcpy(out.data() + i * sizeof(x), &x, sizeof(x));
    };
    switch (type.f64 ? VoxelType::f32 : type.type) {
      case VoxelType::u8: put(uint8_t(), 0, 255); break;
      case VoxelType::i8: put(int8_t(), -128, 127); break;
      case VoxelType::u16: put(uint16_t(), 0, 65535); break;
      case VoxelType::i16: put(int16_t(), -32768, 32767); break;
      case VoxelType::u32: put(uint32_t(), 0, 4294967295.0); break;
      case VoxelType::i32: put(int32_t(), -2147483648.0, 2147483647.0); break;
      case VoxelType::f32:
        // Non-finite values pass here and are rejected by the NaN policy when stored.
        if (type.f64) {
          std::memcpy(out.data() + i * 8, &v, 8);
        } else {
          if (std::isfinite(v) && std::abs(v) > double(std::numeric_limits<float>::max()))
            throw_bad_input(source, "ascii value " + std::to_string(v) + " does not fit f32");
          const float f = float(v);
          std::memcpy(out.data() + i * 4, &f, 4);
        }
        break;
    }
  }
  return out;
}

void set_axes(Volume& volume, const glm::dmat3& axes) {
  glm::dmat3 d(1.0);
  for (int c = 0; c < 3; ++c) {
    const double length = glm::length(axes[c]);
    if (!std::isfinite(length) || length <= 0)
      throw_bad_input(volume.source, "axis " + std::to_string(c) + " has zero or non-finite length");
    volume.spacing[c] = length;
    d[c] = axes[c] / length;
  }
  // Deviation from orthonormal: the largest entry of D^T D - I.
  double deviation = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) deviation = std::max(deviation, std::abs(glm::dot(d[a], d[b]) - (a == b ? 1.0 : 0.0)));
  if (deviation > 1e-4) {
    glm::dmat3 q = d;
    q[1] = q[1] - glm::dot(q[1], q[0]) * q[0];
    q[2] = q[2] - glm::dot(q[2], q[0]) * q[0];
    q[2] = q[2] - glm::dot(q[2], glm::normalize(q[1])) * glm::normalize(q[1]);
    if (glm::length(q[1]) < 1e-9 || glm::length(q[2]) < 1e-9)
      throw_bad_input(volume.source, "axis directions are degenerate (two axes are parallel)");
    q[1] = glm::normalize(q[1]);
    q[2] = glm::normalize(q[2]);
    d = q;
    volume.notes.push_back("axis directions were not orthonormal (shear); orthonormalised by Gram-Schmidt");
  }
  volume.direction = d;
}

void set_first_sample(Volume& volume, const glm::dvec3& first_sample) {
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(first_sample[a])) throw_bad_input(volume.source, "origin is not finite");
  volume.origin = first_sample - volume.direction * (0.5 * volume.spacing);
}

std::string_view trim(std::string_view text) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!text.empty() && space(text.front())) text.remove_prefix(1);
  while (!text.empty() && space(text.back())) text.remove_suffix(1);
  return text;
}


std::optional<double> parse_double(std::string_view text) {
  text = trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) return std::nullopt;
  return value;
}

std::optional<int64_t> parse_int(std::string_view text) {
  text = trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) return std::nullopt;
  return value;
}

std::string lower(std::string_view text) {
  std::string s(text);
  for (char& c : s) c = char(std::tolower(uint8_t(c)));
  return s;
}

MappedInput map_input(const std::string& path, const ReadParams& params) {
  check_regular_file(path);
  const uint64_t size = file_length(path);
  if (size == 0) return {path, nullptr, params.find_stored_range};
  return {path, map_file(path, 0, size, release_window_bytes(params.memory_mb)), params.find_stored_range};
}

MappedInput map_input_range(const std::string& path, uint64_t offset, uint64_t length, const ReadParams& params) {
  check_regular_file(path);
  if (length == 0) return {path, nullptr, params.find_stored_range};
  return {path, map_file(path, offset, length, release_window_bytes(params.memory_mb)), params.find_stored_range};
}

void store_file_voxels(Volume& volume, std::string_view data, FileType type, bool big_endian, int components,
                       int component, const ReadParams& params, const MappedInput* input, const std::string& reader) {
  if (view_voxels(volume, data, type, big_endian, components, input)) return;
  const uint64_t count = uint64_t(volume.voxel_count());
  const uint64_t need = count * type.size() * uint64_t(std::max(components, 1));
  const bool magnitude = components > 1 && component < 0;
  const uint64_t decoded = count * (type.f64 || magnitude ? 4 : type.size());
  if (input && data.size() >= need && wants_cache(decoded, params) &&
      read_through_cache(volume, input->path, reader, type, big_endian, components, component, params,
                         [&](const ByteSink& sink) {
                           constexpr uint64_t kPiece = uint64_t(16) << 20;
                           for (uint64_t at = 0; at < need; at += kPiece) {
                             const uint64_t n = std::min(kPiece, need - at);
                             sink(data.substr(size_t(at), size_t(n)));
                             if (input->map) input->map->note_read(n);
                           }
                         }))
    return;
  check_in_core(volume.source, decoded, params);
  store_tuples(volume, data, type, big_endian, components, component);
  if (input && input->map) input->map->release();
}

uint64_t in_core_cap(const ReadParams& params) {
  if (params.memory_mb <= 0) return params.max_bytes;
  return std::min<uint64_t>(params.max_bytes, uint64_t(params.memory_mb) << 20);
}

uint64_t geometry_cap(const ReadParams& params, const MappedInput* input) {
  return input ? std::numeric_limits<uint64_t>::max() : in_core_cap(params);
}

void check_in_core(const std::string& source, uint64_t bytes, const ReadParams& params) {
  const uint64_t cap = in_core_cap(params);
  if (bytes <= cap) return;
  const auto mib = [](uint64_t b) { return std::to_string((b + (1 << 20) - 1) >> 20) + " MiB"; };
  throw_bad_input(source, "decoding its voxels in memory needs " + mib(bytes) + ", more than " +
                              (params.memory_mb > 0 && cap == uint64_t(params.memory_mb) << 20
                                   ? "the --memory budget of " + std::to_string(params.memory_mb) + " MB"
                                   : "the limit of " + mib(cap)));
}

bool view_voxels(Volume& volume, std::string_view data, FileType type, bool big_endian, int components,
                 const MappedInput* input) {
  if (!input || components != 1 || type.f64) return false;
  if (type.size() > 1 && big_endian != (std::endian::native == std::endian::big)) return false;
  const std::string_view whole = input->bytes();
  const uint64_t need = uint64_t(volume.voxel_count()) * type.size();
  if (data.data() < whole.data() || data.data() + std::min<uint64_t>(data.size(), need) > whole.data() + whole.size() ||
      data.size() < need)
    return false;
  volume.type = type.type;
  volume.voxels = VoxelBuffer::mapped(reinterpret_cast<const uint8_t*>(data.data()), size_t(need), input->map);
  if (input->find_stored_range) update_stored_range(volume, current_read_progress());
  input->map->release();
  return true;
}

}  // namespace lamina::detail
