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
#include <bzlib.h>
#include <limits>
#include <type_traits>
#include <vector>
#include <lz4.h>
#include <lzma.h>
#include <zlib.h>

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

const ProgressFn& current_read_progress() {
  static const ProgressFn none;
  return read_progress ? *read_progress : none;
}

uint64_t file_size_of(const std::string& path) {
  std::error_code ec;
  const uint64_t size = fs::file_size(path, ec);
  if (ec) throw_bad_input(path, "cannot read the file size (" + ec.message() + ")");
  return size;
}

}  // namespace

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
  const size_t chunk = read_progress ? size_t(16) << 20 : std::max<size_t>(bytes.size(), 1);
  for (size_t at = 0; at < bytes.size(); at += chunk) {
    const size_t n = std::min(chunk, bytes.size() - at);
    in.read(bytes.data() + at, std::streamsize(n));
    if (size_t(in.gcount()) != n) throw_bad_input(path, "read error");
    progress.add(int64_t(n));
  }
  return bytes;
}

std::string inflate_prefix(std::string_view compressed, uint64_t wanted, const std::string& source,
                           const std::string& what) {
  z_stream z{};
  // 15 + 32: a 32 KiB window and automatic zlib / gzip header detection.
  if (inflateInit2(&z, 15 + 32) != Z_OK) throw_bad_input(source, "cannot start zlib");
  std::string out;
  // Grow the output as data arrives, so a header promising more than the
  // stream holds costs no more memory than the stream itself.
  out.resize(size_t(std::min<uint64_t>(wanted, uint64_t(compressed.size()) * 4 + 4096)));
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data()));
  uint64_t in_left = compressed.size();
  uint64_t produced = 0;
  int status = Z_OK;
  ProgressCounter progress(current_read_progress(), "decompressing", int64_t(std::min<uint64_t>(wanted, INT64_MAX)));
  progress.start();
  while (produced < wanted) {
    if (produced == out.size()) out.resize(size_t(std::min<uint64_t>(wanted, std::max<uint64_t>(out.size() * 2, 4096))));
    const uint64_t chunk_in = std::min<uint64_t>(in_left, std::numeric_limits<uInt>::max());
    // 16 MiB a call when someone follows the progress.
    const uint64_t call_out = read_progress ? uint64_t(16) << 20 : std::numeric_limits<uInt>::max();
    const uint64_t chunk_out = std::min<uint64_t>(out.size() - produced, call_out);
    z.avail_in = uInt(chunk_in);
    z.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
    z.avail_out = uInt(chunk_out);
    status = inflate(&z, Z_NO_FLUSH);
    in_left -= chunk_in - z.avail_in;
    produced += chunk_out - z.avail_out;
    progress.add(int64_t(chunk_out - z.avail_out));
    if (status == Z_STREAM_END) {
      // Another gzip member may follow (concatenated .gz files).
      if (in_left >= 2 && uint8_t(*z.next_in) == 0x1f && uint8_t(z.next_in[1]) == 0x8b) {
        inflateReset(&z);
        continue;
      }
      break;
    }
    if (status == Z_BUF_ERROR && in_left == 0) break;  // the input ends mid-stream: truncated
    if (status != Z_OK) {
      const std::string message = z.msg ? z.msg : "error " + std::to_string(status);
      inflateEnd(&z);
      throw_bad_input(source, "corrupt " + what + " (zlib: " + quote(message) + ")");
    }
    if (in_left == 0 && z.avail_out != 0) break;
  }
  inflateEnd(&z);
  out.resize(size_t(produced));
  return out;
}

namespace {

// Output for a decompressor that grows as data arrives (as inflate_prefix), so
// a header promising more than the stream holds costs no more than the stream.
struct GrowingOutput {
  std::string bytes;
  uint64_t produced = 0;
  uint64_t wanted = 0;
  GrowingOutput(uint64_t wanted, size_t input_size)
      : bytes(size_t(std::min<uint64_t>(wanted, uint64_t(input_size) * 4 + 4096)), '\0'), wanted(wanted) {}
  // Room for the next call: grows the buffer when it is full; returns the free bytes (capped at `cap`).
  uint64_t room(uint64_t cap) {
    if (produced == bytes.size())
      bytes.resize(size_t(std::min<uint64_t>(wanted, std::max<uint64_t>(bytes.size() * 2, 4096))));
    return std::min<uint64_t>(bytes.size() - produced, cap);
  }
  char* next() { return bytes.data() + produced; }
  std::string take() {
    bytes.resize(size_t(produced));
    return std::move(bytes);
  }
};

}  // namespace

std::string unxz_prefix(std::string_view compressed, uint64_t wanted, const std::string& source,
                        const std::string& what) {
  lzma_stream z = LZMA_STREAM_INIT;
  // 128 MiB covers every preset's dictionary (9e: 64 MiB) and refuses a
  // header asking for more before it is allocated.
  if (lzma_stream_decoder(&z, uint64_t(128) << 20, LZMA_CONCATENATED) != LZMA_OK)
    throw_bad_input(source, "cannot start the xz decoder");
  GrowingOutput out(wanted, compressed.size());
  z.next_in = reinterpret_cast<const uint8_t*>(compressed.data());
  z.avail_in = compressed.size();
  while (out.produced < wanted) {
    const uint64_t room = out.room(std::numeric_limits<size_t>::max());
    z.next_out = reinterpret_cast<uint8_t*>(out.next());
    z.avail_out = size_t(room);
    // At the end of the input LZMA_FINISH lets a concatenated stream end there.
    const lzma_ret status = lzma_code(&z, z.avail_in == 0 ? LZMA_FINISH : LZMA_RUN);
    out.produced += room - z.avail_out;
    if (status == LZMA_STREAM_END) break;
    // The input ends mid-stream (liblzma says so after a call without progress): truncated.
    if (status == LZMA_BUF_ERROR && z.avail_in == 0) break;
    if (status != LZMA_OK) {
      lzma_end(&z);
      const char* why = status == LZMA_MEMLIMIT_ERROR ? "needs more than 128 MiB to decode"
                        : status == LZMA_FORMAT_ERROR ? "not an xz stream"
                        : status == LZMA_DATA_ERROR   ? "corrupt data"
                                                      : "unreadable";
      throw_bad_input(source, "corrupt " + what + " (xz: " + why + ")");
    }
  }
  lzma_end(&z);
  return out.take();
}

std::string bunzip2_prefix(std::string_view compressed, uint64_t wanted, const std::string& source,
                           const std::string& what) {
  bz_stream z{};
  if (BZ2_bzDecompressInit(&z, 0, 0) != BZ_OK) throw_bad_input(source, "cannot start the bzip2 decoder");
  GrowingOutput out(wanted, compressed.size());
  const char* in = compressed.data();
  uint64_t in_left = compressed.size();
  while (out.produced < wanted && in_left > 0) {
    const uint64_t chunk_in = std::min<uint64_t>(in_left, std::numeric_limits<unsigned>::max());
    const uint64_t room = out.room(std::numeric_limits<unsigned>::max());
    z.next_in = const_cast<char*>(in);
    z.avail_in = unsigned(chunk_in);
    z.next_out = out.next();
    z.avail_out = unsigned(room);
    const int status = BZ2_bzDecompress(&z);
    in += chunk_in - z.avail_in;
    in_left -= chunk_in - z.avail_in;
    out.produced += room - z.avail_out;
    if (status == BZ_STREAM_END) {
      // Another stream may follow (concatenated .bz2 files).
      BZ2_bzDecompressEnd(&z);
      if (in_left < 3 || std::string_view(in, 3) != "BZh") return out.take();
      z = bz_stream{};
      if (BZ2_bzDecompressInit(&z, 0, 0) != BZ_OK) throw_bad_input(source, "cannot start the bzip2 decoder");
      continue;
    }
    if (status != BZ_OK) {
      BZ2_bzDecompressEnd(&z);
      const char* why = status == BZ_DATA_ERROR_MAGIC ? "not a bzip2 stream"
                        : status == BZ_DATA_ERROR ? "corrupt data"
                        : status == BZ_MEM_ERROR  ? "out of memory"
                                                  : "unreadable";
      throw_bad_input(source, "corrupt " + what + " (bzip2: " + why + ")");
    }
    // No progress with input left and room to write: the stream is stuck.
    if (chunk_in == z.avail_in && room == z.avail_out) break;
  }
  BZ2_bzDecompressEnd(&z);
  return out.take();
}

std::string lz4_block(std::string_view compressed, uint64_t size, const std::string& source, const std::string& what) {
  constexpr uint64_t kMaxInt = uint64_t(std::numeric_limits<int>::max());
  if (size > uint64_t(LZ4_MAX_INPUT_SIZE) || compressed.size() > kMaxInt)
    throw_bad_input(source, what + " is larger than an LZ4 block can be");
  // LZ4 expands at most 255:1, so a block too small to hold `size` bytes is
  // refused before the output is allocated.
  if (size > uint64_t(compressed.size()) * 255 + 16)
    throw_bad_input(source, what + " holds " + std::to_string(compressed.size()) + " bytes, too few to decompress to " +
                                std::to_string(size));
  std::string out(size_t(size), '\0');
  const int n = LZ4_decompress_safe(compressed.data(), out.data(), int(compressed.size()), int(size));
  if (n < 0) throw_bad_input(source, "corrupt " + what + " (LZ4)");
  if (uint64_t(n) != size)
    throw_bad_input(source, what + " holds " + std::to_string(n) + " bytes, its header says " + std::to_string(size));
  return out;
}

std::string decode_base64(std::string_view text, const std::string& source) {
  static const auto table = [] {
    std::array<int8_t, 256> t;
    t.fill(-1);
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) t[uint8_t(alphabet[i])] = int8_t(i);
    return t;
  }();
  std::string out;
  out.reserve(text.size() / 4 * 3 + 3);
  uint32_t group = 0;
  int filled = 0;   // characters of the current 4-character group
  int padding = 0;  // '=' seen in the current group
  for (size_t pos = 0; pos < text.size(); ++pos) {
    const char c = text[pos];
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
    if (c == '=') {
      if (filled + padding < 2) throw_bad_input(source, "invalid base64: '=' at offset " + std::to_string(pos));
      ++padding;
    } else {
      const int8_t v = table[uint8_t(c)];
      if (v < 0 || padding > 0)
        throw_bad_input(source, "invalid base64 character " + quote(std::string_view(&c, 1)) + " at offset " +
                                    std::to_string(pos));
      group = group << 6 | uint32_t(v);
      ++filled;
    }
    if (filled + padding == 4) {
      // filled characters carry 6 * filled bits: 2, 3 or 4 characters give 1, 2 or 3 bytes.
      group <<= 6 * padding;
      out += char(group >> 16);
      if (filled >= 3) out += char(group >> 8 & 0xff);
      if (filled == 4) out += char(group & 0xff);
      group = 0;
      filled = padding = 0;
    }
  }
  if (padding > 0 || filled == 1) throw_bad_input(source, "invalid base64: the text ends inside a group");
  if (filled > 1) {
    group <<= 6 * (4 - filled);
    out += char(group >> 16);
    if (filled == 3) out += char(group >> 8 & 0xff);
  }
  return out;
}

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

}  // namespace lamina::detail

namespace lamina::detail {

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

namespace lamina::detail {

uint64_t inflate_stream(std::string_view compressed, uint64_t skip, uint64_t wanted, const std::string& source,
                        const std::string& what, const std::function<void(std::string_view)>& sink,
                        const MappedRegion* map) {
  z_stream z{};
  if (inflateInit2(&z, 15 + 32) != Z_OK) throw_bad_input(source, "cannot start zlib");
  struct End {
    z_stream* z;
    ~End() { inflateEnd(z); }
  } end{&z};
  constexpr uInt kChunk = uInt(4) << 20;
  std::string out(kChunk, '\0');
  const char* in = compressed.data();
  uint64_t in_left = compressed.size(), produced = 0;  // produced counts bytes after the skip
  while (produced < wanted) {
    const uInt chunk_in = uInt(std::min<uint64_t>(in_left, kChunk));
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in));
    z.avail_in = chunk_in;
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = kChunk;
    const int status = inflate(&z, Z_NO_FLUSH);
    const uInt used = chunk_in - z.avail_in;
    in += used;
    in_left -= used;
    if (map) map->note_read(used);
    // The decoded bytes of this call, less what remains of the skip, up to `wanted`.
    std::string_view got(out.data(), kChunk - z.avail_out);
    const uint64_t dropped = std::min<uint64_t>(skip, got.size());
    skip -= dropped;
    got.remove_prefix(size_t(dropped));
    got = got.substr(0, size_t(std::min<uint64_t>(got.size(), wanted - produced)));
    if (!got.empty()) sink(got);
    produced += got.size();
    if (status == Z_STREAM_END) {
      if (in_left >= 2 && uint8_t(in[0]) == 0x1f && uint8_t(in[1]) == 0x8b) {
        inflateReset(&z);
        continue;
      }
      break;
    }
    if (status == Z_BUF_ERROR && in_left == 0) break;
    if (status != Z_OK)
      throw_bad_input(source, "corrupt " + what + " (zlib: " + quote(z.msg ? z.msg : "error " + std::to_string(status)) + ")");
    if (in_left == 0 && z.avail_out != 0) break;
  }
  return produced;
}

}  // namespace lamina::detail
