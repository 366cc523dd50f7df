#include "volume/reader_support.h"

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
#include <zlib.h>

#include "common/error.h"

namespace fs = std::filesystem;

namespace lamina::detail {

namespace {

void check_regular_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw_bad_input(path, "no such file");
  if (!fs::is_regular_file(status)) throw_bad_input(path, "not a regular file");
}

uint64_t file_size_of(const std::string& path) {
  std::error_code ec;
  const uint64_t size = fs::file_size(path, ec);
  if (ec) throw_bad_input(path, "cannot read the file size (" + ec.message() + ")");
  return size;
}

}  // namespace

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
  in.read(bytes.data(), std::streamsize(bytes.size()));
  if (size_t(in.gcount()) != bytes.size()) throw_bad_input(path, "read error");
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
  while (produced < wanted) {
    if (produced == out.size()) out.resize(size_t(std::min<uint64_t>(wanted, std::max<uint64_t>(out.size() * 2, 4096))));
    const uint64_t chunk_in = std::min<uint64_t>(in_left, std::numeric_limits<uInt>::max());
    const uint64_t chunk_out = std::min<uint64_t>(out.size() - produced, std::numeric_limits<uInt>::max());
    z.avail_in = uInt(chunk_in);
    z.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
    z.avail_out = uInt(chunk_out);
    status = inflate(&z, Z_NO_FLUSH);
    in_left -= chunk_in - z.avail_in;
    produced += chunk_out - z.avail_out;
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
