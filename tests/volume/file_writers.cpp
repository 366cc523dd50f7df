#include "volume/file_writers.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <zlib.h>

namespace lamina::test {

size_t scalar_size(FileScalar type) {
  switch (type) {
    case FileScalar::u8:
    case FileScalar::i8: return 1;
    case FileScalar::u16:
    case FileScalar::i16: return 2;
    case FileScalar::f64: return 8;
    default: return 4;
  }
}

const char* nrrd_name(FileScalar type) {
  static const char* names[] = {"uchar", "signed char", "ushort", "short", "uint", "int", "float", "double"};
  return names[int(type)];
}
const char* vtk_name(FileScalar type) {
  static const char* names[] = {"UInt8", "Int8", "UInt16", "Int16", "UInt32", "Int32", "Float32", "Float64"};
  return names[int(type)];
}
int nifti_code(FileScalar type) {
  static const int codes[] = {2, 256, 512, 4, 768, 8, 16, 64};
  return codes[int(type)];
}
const char* scalar_label(FileScalar type) {
  static const char* names[] = {"u8", "i8", "u16", "i16", "u32", "i32", "f32", "f64"};
  return names[int(type)];
}

std::vector<double> pattern(FileScalar type, size_t count) {
  std::vector<double> v(count);
  for (size_t i = 0; i < count; ++i) {
    const double t = double(i);
    switch (type) {
      case FileScalar::u8: v[i] = double((i * 37) % 256); break;
      case FileScalar::i8: v[i] = double(int((i * 37) % 256) - 128); break;
      case FileScalar::u16: v[i] = double((i * 1031) % 65536); break;
      case FileScalar::i16: v[i] = double(int((i * 1031) % 65536) - 32768); break;
      case FileScalar::u32: v[i] = double((uint64_t(i) * 123456789u) % 4294967296u); break;
      case FileScalar::i32: v[i] = double(int64_t((uint64_t(i) * 123456789u) % 4294967296u) - 2147483648LL); break;
      case FileScalar::f32: v[i] = double(float(std::sin(t) * 1000.25)); break;
      case FileScalar::f64: v[i] = std::cos(t) * 1e5 + 1e-9 * t; break;
    }
  }
  return v;
}

std::string encode(const std::vector<double>& values, FileScalar type, bool big_endian) {
  const size_t size = scalar_size(type);
  std::string out(values.size() * size, '\0');
  for (size_t i = 0; i < values.size(); ++i) {
    uint8_t raw[8];
    const double v = values[i];
    switch (type) {
      case FileScalar::u8: { const uint8_t x = uint8_t(v); std::memcpy(raw, &x, 1); break; }
      case FileScalar::i8: { const int8_t x = int8_t(v); std::memcpy(raw, &x, 1); break; }
      case FileScalar::u16: { const uint16_t x = uint16_t(v); std::memcpy(raw, &x, 2); break; }
      case FileScalar::i16: { const int16_t x = int16_t(v); std::memcpy(raw, &x, 2); break; }
      case FileScalar::u32: { const uint32_t x = uint32_t(v); std::memcpy(raw, &x, 4); break; }
      case FileScalar::i32: { const int32_t x = int32_t(v); std::memcpy(raw, &x, 4); break; }
      case FileScalar::f32: { const float x = float(v); std::memcpy(raw, &x, 4); break; }
      case FileScalar::f64: std::memcpy(raw, &v, 8); break;
    }
    if (big_endian) std::reverse(raw, raw + size);
    std::memcpy(out.data() + i * size, raw, size);
  }
  return out;
}

namespace {
std::string deflate_with(const std::string& bytes, int window_bits) {
  z_stream z{};
  if (deflateInit2(&z, 6, Z_DEFLATED, window_bits, 8, Z_DEFAULT_STRATEGY) != Z_OK) throw std::runtime_error("deflate");
  std::string out(deflateBound(&z, uLong(bytes.size())) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  z.avail_in = uInt(bytes.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = uInt(out.size());
  if (deflate(&z, Z_FINISH) != Z_STREAM_END) throw std::runtime_error("deflate");
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}
}  // namespace

std::string gzip(const std::string& bytes) { return deflate_with(bytes, 15 + 16); }
std::string zlib(const std::string& bytes) { return deflate_with(bytes, 15); }

std::string base64(const std::string& bytes) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    uint32_t group = 0;
    for (size_t k = 0; k < 3; ++k) group = group << 8 | (k < n ? uint8_t(bytes[i + k]) : 0u);
    for (size_t k = 0; k < 4; ++k) out += k <= n ? alphabet[(group >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

namespace {
struct HeaderBytes {
  std::string bytes;
  bool big_endian;
  template <typename T>
  void put(size_t offset, T value) {
    uint8_t raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    if (big_endian) std::reverse(raw, raw + sizeof(T));
    std::memcpy(bytes.data() + offset, raw, sizeof(T));
  }
};
}  // namespace

std::string nifti_file(const NiftiFields& f, const std::string& voxel_bytes) {
  const bool v1 = f.version == 1;
  HeaderBytes h{std::string(v1 ? 352 : 544, '\0'), f.big_endian};
  if (v1) {
    h.put<int32_t>(0, 348);
    h.put<int16_t>(40, 3);
    for (int a = 0; a < 3; ++a) h.put<int16_t>(42 + 2 * a, int16_t(f.dims[a]));
    for (int a = 3; a < 7; ++a) h.put<int16_t>(42 + 2 * a, 1);
    h.put<int16_t>(70, int16_t(f.datatype));
    h.put<int16_t>(72, int16_t(f.bitpix));
    for (int a = 0; a < 4; ++a) h.put<float>(76 + 4 * a, float(f.pixdim[a]));
    h.put<float>(108, 352.0f);
    h.put<float>(112, float(f.scl_slope));
    h.put<float>(116, float(f.scl_inter));
    h.put<int16_t>(252, int16_t(f.qform_code));
    h.put<int16_t>(254, int16_t(f.sform_code));
    for (int a = 0; a < 3; ++a) h.put<float>(256 + 4 * a, float(f.quatern[a]));
    for (int a = 0; a < 3; ++a) h.put<float>(268 + 4 * a, float(f.qoffset[a]));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) h.put<float>(280 + 16 * r + 4 * c, float(f.srow[r][c]));
    std::memcpy(h.bytes.data() + 344, "n+1\0", 4);
  } else {
    h.put<int32_t>(0, 540);
    std::memcpy(h.bytes.data() + 4, "n+2\0\r\n\032\n", 8);
    h.put<int16_t>(12, int16_t(f.datatype));
    h.put<int16_t>(14, int16_t(f.bitpix));
    h.put<int64_t>(16, 3);
    for (int a = 0; a < 3; ++a) h.put<int64_t>(24 + 8 * a, f.dims[a]);
    for (int a = 3; a < 7; ++a) h.put<int64_t>(24 + 8 * a, 1);
    for (int a = 0; a < 4; ++a) h.put<double>(104 + 8 * a, f.pixdim[a]);
    h.put<int64_t>(168, 544);
    h.put<double>(176, f.scl_slope);
    h.put<double>(184, f.scl_inter);
    h.put<int32_t>(344, f.qform_code);
    h.put<int32_t>(348, f.sform_code);
    for (int a = 0; a < 3; ++a) h.put<double>(352 + 8 * a, f.quatern[a]);
    for (int a = 0; a < 3; ++a) h.put<double>(376 + 8 * a, f.qoffset[a]);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) h.put<double>(400 + 32 * r + 8 * c, f.srow[r][c]);
  }
  return h.bytes + voxel_bytes;
}

std::string vti_binary(const std::string& data, bool compressed, bool uint64_header, bool big_endian,
                       size_t block_size) {
  HeaderBytes words{"", big_endian};
  const auto word = [&](uint64_t v) {
    const size_t at = words.bytes.size();
    words.bytes.resize(at + (uint64_header ? 8 : 4));
    if (uint64_header) words.put<uint64_t>(at, v);
    else words.put<uint32_t>(at, uint32_t(v));
  };
  if (!compressed) {
    word(data.size());
    return words.bytes + data;
  }
  const size_t blocks = (data.size() + block_size - 1) / block_size;
  std::vector<std::string> parts;
  for (size_t b = 0; b < blocks; ++b) parts.push_back(zlib(data.substr(b * block_size, block_size)));
  word(blocks);
  word(block_size);
  word(data.size() % block_size);
  for (const std::string& p : parts) word(p.size());
  std::string out = words.bytes;
  for (const std::string& p : parts) out += p;
  return out;
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace lamina::test
