// NIfTI-1 (348-byte header) and NIfTI-2 (540-byte header), single-file .nii
// and gzipped .nii.gz, either byte order.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "lamina/common/error.h"
#include "lamina/volume/reader_support.h"
#include "lamina/volume/voxel_cache.h"
#include "lamina/volume/readers.h"

namespace lamina {

using namespace detail;

namespace {

constexpr size_t kNifti1Header = 348;
constexpr size_t kNifti2Header = 540;

// Reads header fields at byte offsets, in the header's byte order.
struct HeaderView {
  std::string_view bytes;
  bool swap = false;
  template <typename T>
  T get(size_t offset) const {
    uint8_t raw[sizeof(T)];
    std::memcpy(raw, bytes.data() + offset, sizeof(T));
    if (swap) std::reverse(raw, raw + sizeof(T));
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return value;
  }
};

FileType nifti_type(int datatype, const std::string& source) {
  switch (datatype) {
    case 2: return {VoxelType::u8};
    case 4: return {VoxelType::i16};
    case 8: return {VoxelType::i32};
    case 16: return {VoxelType::f32};
    case 64: return {VoxelType::f32, true};
    case 256: return {VoxelType::i8};
    case 512: return {VoxelType::u16};
    case 768: return {VoxelType::u32};
  }
  throw_bad_input(source, "unsupported NIfTI datatype " + std::to_string(datatype));
}

// The header fields lamina uses, from either version.
struct NiftiHeader {
  bool big_endian = false;
  size_t header_size = 0;
  int64_t dim[8] = {};
  double pixdim[8] = {};
  int datatype = 0;
  double vox_offset = 0;
  double scl_slope = 0, scl_inter = 0;
  int qform_code = 0, sform_code = 0;
  double quatern[3] = {}, qoffset[3] = {};
  double srow[3][4] = {};
};

NiftiHeader parse_header(std::string_view bytes, const std::string& source) {
  if (bytes.size() < kNifti1Header)
    throw_bad_input(source, "file holds " + std::to_string(bytes.size()) + " bytes, less than a NIfTI header");
  NiftiHeader h;
  int32_t sizeof_hdr;
  std::memcpy(&sizeof_hdr, bytes.data(), 4);
  const int32_t swapped = int32_t(__builtin_bswap32(uint32_t(sizeof_hdr)));
  const bool little_native = std::endian::native == std::endian::little;
  HeaderView v{bytes, false};
  if (sizeof_hdr == 348 || sizeof_hdr == 540) {
    h.header_size = size_t(sizeof_hdr);
  } else if (swapped == 348 || swapped == 540) {
    h.header_size = size_t(swapped);
    v.swap = true;
  } else {
    throw_bad_input(source, "not a NIfTI file (sizeof_hdr is neither 348 nor 540 in either byte order)");
  }
  h.big_endian = v.swap == little_native;
  if (bytes.size() < h.header_size)
    throw_bad_input(source, "file holds " + std::to_string(bytes.size()) + " bytes, less than the " +
                                std::to_string(h.header_size) + "-byte NIfTI-2 header");

  if (h.header_size == kNifti1Header) {
    const std::string_view magic = bytes.substr(344, 4);
    if (magic == std::string_view("ni1\0", 4))
      throw_bad_input(source, "two-file NIfTI (.hdr + .img) is not supported; use a single .nii");
    if (magic != std::string_view("n+1\0", 4)) throw_bad_input(source, "bad NIfTI-1 magic " + quote(magic));
    for (int i = 0; i < 8; ++i) h.dim[i] = v.get<int16_t>(40 + 2 * i);
    h.datatype = v.get<int16_t>(70);
    for (int i = 0; i < 8; ++i) h.pixdim[i] = v.get<float>(76 + 4 * i);
    h.vox_offset = v.get<float>(108);
    h.scl_slope = v.get<float>(112);
    h.scl_inter = v.get<float>(116);
    h.qform_code = v.get<int16_t>(252);
    h.sform_code = v.get<int16_t>(254);
    for (int i = 0; i < 3; ++i) h.quatern[i] = v.get<float>(256 + 4 * i);
    for (int i = 0; i < 3; ++i) h.qoffset[i] = v.get<float>(268 + 4 * i);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) h.srow[r][c] = v.get<float>(280 + 16 * r + 4 * c);
  } else {
    const std::string_view magic = bytes.substr(4, 8);
    if (magic == std::string_view("ni2\0\r\n\032\n", 8))
      throw_bad_input(source, "two-file NIfTI (.hdr + .img) is not supported; use a single .nii");
    if (magic != std::string_view("n+2\0\r\n\032\n", 8)) throw_bad_input(source, "bad NIfTI-2 magic " + quote(magic));
    h.datatype = v.get<int16_t>(12);
    for (int i = 0; i < 8; ++i) h.dim[i] = v.get<int64_t>(16 + 8 * i);
    for (int i = 0; i < 8; ++i) h.pixdim[i] = v.get<double>(104 + 8 * i);
    h.vox_offset = double(v.get<int64_t>(168));
    h.scl_slope = v.get<double>(176);
    h.scl_inter = v.get<double>(184);
    h.qform_code = v.get<int32_t>(344);
    h.sform_code = v.get<int32_t>(348);
    for (int i = 0; i < 3; ++i) h.quatern[i] = v.get<double>(352 + 8 * i);
    for (int i = 0; i < 3; ++i) h.qoffset[i] = v.get<double>(376 + 8 * i);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) h.srow[r][c] = v.get<double>(400 + 32 * r + 8 * c);
  }
  return h;
}

// The rotation of a unit quaternion (a, b, c, d) with a = sqrt(1 - b^2 - c^2 - d^2)
// (NIfTI-1 qform, "method 2"); columns are the i, j, k directions before qfac.
glm::dmat3 quaternion_rotation(double b, double c, double d) {
  double a = 1.0 - (b * b + c * c + d * d);
  if (a < 1e-7) {
    // Numerically a 180 degree turn: renormalise (b, c, d), a = 0.
    const double n = std::sqrt(b * b + c * c + d * d);
    b /= n;
    c /= n;
    d /= n;
    a = 0;
  } else {
    a = std::sqrt(a);
  }
  glm::dmat3 r;
  r[0] = {a * a + b * b - c * c - d * d, 2 * (b * c + a * d), 2 * (b * d - a * c)};
  r[1] = {2 * (b * c - a * d), a * a + c * c - b * b - d * d, 2 * (c * d + a * b)};
  r[2] = {2 * (b * d + a * c), 2 * (c * d - a * b), a * a + d * d - c * c - b * b};
  return r;
}

// `input`: the file `bytes` maps, for a path reader.
Volume read_nifti_bytes(std::string_view bytes, const std::string& source, const ReadParams& params,
                        const MappedInput* input) {
  const bool gzipped = bytes.size() >= 2 && uint8_t(bytes[0]) == 0x1f && uint8_t(bytes[1]) == 0x8b;
  std::string inflated;
  std::string_view file = bytes;
  if (gzipped) {
    inflated = inflate_prefix(bytes, kNifti2Header, source, "gzip data");
    file = inflated;
  }
  const NiftiHeader h = parse_header(file, source);

  if (h.dim[0] < 3 || h.dim[0] > 7)
    throw_bad_input(source, "dim[0] = " + std::to_string(h.dim[0]) + " (lamina reads 3-D volumes)");
  for (int i = 4; i <= h.dim[0]; ++i)
    if (h.dim[i] != 1)
      throw_bad_input(source, "dim[" + std::to_string(i) + "] = " + std::to_string(h.dim[i]) +
                                  " (lamina reads 3-D volumes, one time point)");
  const FileType type = nifti_type(h.datatype, source);
  Volume volume;
  volume.source = source;

  // Placement: sform, else qform, else pixdim alone (NIfTI methods 3, 2, 1).
  glm::dmat3 axes(1.0);
  glm::dvec3 first_sample(0.0);
  glm::dvec3 spacing(h.pixdim[1], h.pixdim[2], h.pixdim[3]);
  if (h.sform_code > 0) {
    for (int c = 0; c < 3; ++c) axes[c] = {h.srow[0][c], h.srow[1][c], h.srow[2][c]};
    first_sample = {h.srow[0][3], h.srow[1][3], h.srow[2][3]};
    spacing = {glm::length(axes[0]), glm::length(axes[1]), glm::length(axes[2])};
  } else {
    for (int a = 0; a < 3; ++a)
      if (!(spacing[a] > 0))
        throw_bad_input(source, "pixdim[" + std::to_string(a + 1) + "] = " + std::to_string(spacing[a]) +
                                    " must be positive");
    if (h.qform_code > 0) {
      const double qfac = h.pixdim[0] < 0 ? -1.0 : 1.0;
      const glm::dmat3 r = quaternion_rotation(h.quatern[0], h.quatern[1], h.quatern[2]);
      axes = glm::dmat3(r[0] * spacing.x, r[1] * spacing.y, r[2] * (qfac * spacing.z));
      first_sample = {h.qoffset[0], h.qoffset[1], h.qoffset[2]};
    } else {
      axes = glm::dmat3(spacing.x, 0, 0, 0, spacing.y, 0, 0, 0, spacing.z);
    }
  }
  check_geometry(source, glm::i64vec3(h.dim[1], h.dim[2], h.dim[3]), spacing, type.f64 ? VoxelType::f32 : type.type,
                 geometry_cap(params, input));
  volume.dims = glm::ivec3(h.dim[1], h.dim[2], h.dim[3]);
  set_axes(volume, axes);
  set_first_sample(volume, first_sample);
  // scl_slope 0 (or not a number) means the stored values are the data values.
  if (std::isfinite(h.scl_slope) && h.scl_slope != 0) {
    volume.rescale_slope = h.scl_slope;
    volume.rescale_intercept = std::isfinite(h.scl_inter) ? h.scl_inter : 0.0;
  }

  if (!std::isfinite(h.vox_offset) || h.vox_offset < double(h.header_size) || h.vox_offset > double(params.max_bytes))
    throw_bad_input(source, "vox_offset " + std::to_string(h.vox_offset) + " is outside [" +
                                std::to_string(h.header_size) + ", " + std::to_string(params.max_bytes) + "]");
  const uint64_t offset = uint64_t(h.vox_offset);
  const uint64_t need = uint64_t(volume.voxel_count()) * type.size();
  const uint64_t decoded = uint64_t(volume.voxel_count()) * voxel_size(type.f64 ? VoxelType::f32 : type.type);
  const std::string reader = "nifti";
  const auto short_data = [&](uint64_t available) {
    throw_bad_input(source, "header promises " + std::to_string(need) + " bytes of voxels at offset " +
                                std::to_string(offset) + ", " + (gzipped ? "gzip data holds " : "file holds ") +
                                std::to_string(available));
  };
  if (gzipped && input && wants_cache(decoded, params)) {
    // Streamed into the cache: never the whole volume in memory.
    const bool cached = read_through_cache(volume, input->path, reader, type, h.big_endian, 1, -1, params,
                                           [&](const ByteSink& sink) {
                                             const uint64_t produced = inflate_stream(
                                                 bytes, offset, need, source, "gzip data", sink, input->map.get());
                                             if (produced < need) short_data(produced);
                                           });
    if (cached) return volume;
  }
  if (gzipped) {
    check_in_core(source, decoded, params);
    inflated = inflate_prefix(bytes, offset + need, source, "gzip data");
    file = inflated;
  }
  const uint64_t available = file.size() > offset ? file.size() - offset : 0;
  if (available < need) short_data(available);
  store_file_voxels(volume, file.substr(size_t(offset), size_t(need)), type, h.big_endian, 1, -1, params,
                    gzipped ? nullptr : input, reader);
  return volume;
}

}  // namespace

Volume read_nifti_memory(std::string_view bytes, const std::string& source, const ReadParams& params) {
  return read_nifti_bytes(bytes, source, params, nullptr);
}

Volume read_nifti(const std::string& path, const ReadParams& params) {
  const MappedInput input = map_input(path, params);
  return read_nifti_bytes(input.bytes(), path, params, &input);
}

}  // namespace lamina
