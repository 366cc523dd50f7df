#include "lamina/render/volume_texture.h"

#include <algorithm>
#include <cstring>
#include <glm/common.hpp>
#include <string>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/paging/page_fill.h"
#include "lamina/volume/mapped_file.h"

namespace lamina {

namespace {

void check_fits(const Volume& volume, const Capabilities& caps) {
  const int limit = caps.max_3d_texture_size;
  if (volume.dims.x > limit || volume.dims.y > limit || volume.dims.z > limit)
    throw_gl(volume.source, std::to_string(volume.dims.x) + "x" + std::to_string(volume.dims.y) + "x" +
                                std::to_string(volume.dims.z) + " exceeds the GL 3D texture limit of " +
                                std::to_string(limit) + " per side");
}

// The stored values shifted by `shift` into the unsigned type of the same width.
template <class Signed, class Unsigned>
std::vector<Unsigned> shifted_to_unsigned(const Volume& volume, int64_t shift) {
  std::vector<Unsigned> out(size_t(volume.voxel_count()));
  for (size_t i = 0; i < out.size(); ++i) {
    Signed s;
    std::memcpy(&s, volume.voxels.data() + i * sizeof(Signed), sizeof(Signed));
    out[i] = Unsigned(int64_t(s) + shift);
  }
  return out;
}

template <class T>
std::vector<float> as_float(const Volume& volume) {
  std::vector<float> out(size_t(volume.voxel_count()));
  for (size_t i = 0; i < out.size(); ++i) {
    T s;
    std::memcpy(&s, volume.voxels.data() + i * sizeof(T), sizeof(T));
    out[i] = float(s);
  }
  return out;
}

}  // namespace

VolumeTexels volume_texel_format(const Volume& volume, TexelStorage storage) {
  const bool float_texels = storage == TexelStorage::r32f;
  const double slope = volume.rescale_slope, intercept = volume.rescale_intercept;
  VolumeTexels t;
  switch (volume.type) {
    case VoxelType::u8:
    case VoxelType::i8:
      // Widened, GL converts each byte c to the 16-bit c * 257: the same normalised value.
      t.internal_format = float_texels ? GL_R32F : storage == TexelStorage::r16 ? GL_R16 : GL_R8;
      t.type = GL_UNSIGNED_BYTE;
      t.texel_bytes = 1;
      t.texture_texel_bytes = float_texels ? 4 : storage == TexelStorage::r16 ? 2 : 1;
      t.value_scale = 255.0 * slope;
      t.value_offset = intercept - (volume.type == VoxelType::i8 ? 128.0 * slope : 0.0);
      break;
    case VoxelType::u16:
    case VoxelType::i16:
      t.internal_format = float_texels ? GL_R32F : GL_R16;
      t.type = GL_UNSIGNED_SHORT;
      t.texel_bytes = 2;
      t.texture_texel_bytes = float_texels ? 4 : 2;
      t.value_scale = 65535.0 * slope;
      t.value_offset = intercept - (volume.type == VoxelType::i16 ? 32768.0 * slope : 0.0);
      break;
    case VoxelType::u32:
    case VoxelType::i32:
    case VoxelType::f32:
      t.internal_format = GL_R32F;
      t.type = GL_FLOAT;
      t.texel_bytes = 4;
      t.texture_texel_bytes = 4;
      t.value_scale = slope;
      t.value_offset = intercept;
      break;
  }
  return t;
}

VolumeTexels encode_volume_texels(const Volume& volume) {
  if (volume.voxels.size() != size_t(volume.voxel_count()) * voxel_size(volume.type))
    throw_bad_input(volume.source, "voxel buffer does not match its dimensions");
  VolumeTexels t = volume_texel_format(volume);
  t.stored = volume.voxels.data();
  auto use = [&t](const auto& values) {
    t.converted.resize(values.size() * sizeof(values[0]));
    std::memcpy(t.converted.data(), values.data(), t.converted.size());
  };
  if (volume.type == VoxelType::i8) use(shifted_to_unsigned<int8_t, uint8_t>(volume, 128));
  if (volume.type == VoxelType::i16) use(shifted_to_unsigned<int16_t, uint16_t>(volume, 32768));
  if (volume.type == VoxelType::u32) use(as_float<uint32_t>(volume));
  if (volume.type == VoxelType::i32) use(as_float<int32_t>(volume));
  return t;
}

TexelAxes view_aligned_axes(const glm::dvec3& voxel_direction, const TexelAxes& current) {
  const glm::dvec3 step = glm::abs(voxel_direction);
  const double largest = std::max({step.x, step.y, step.z});
  if (step[current[0]] >= 0.9 * largest) return current;
  const int along = step.x == largest ? 0 : step.y == largest ? 1 : 2;
  const int first = along == 0 ? 1 : 0, second = along == 2 ? 1 : 2;
  return {along, first, second};
}

int upload_chunk_layers(const Volume& volume, int axis) {
  const glm::ivec3 d = volume.dims;
  const size_t layer = size_t(d.x) * size_t(d.y) * size_t(d.z) / size_t(std::max(d[axis], 1)) * texel_bytes(volume.type);
  return int(std::clamp<size_t>((size_t(16) << 20) / std::max<size_t>(layer, 1), 1, size_t(std::max(d[axis], 1))));
}

VolumeTexture allocate_volume_texture(const Volume& volume, const Capabilities& caps, const glm::ivec3& texels,
                                      TexelStorage storage, const TexelAxes& axes) {
  check_fits(volume, caps);
  const glm::ivec3 d = texels == glm::ivec3(0) ? volume.dims : glm::max(texels, volume.dims);
  if (glm::any(glm::greaterThan(d, glm::ivec3(caps.max_3d_texture_size))))
    throw_gl("uploading " + volume.source, "a padded texture side exceeds GL_MAX_3D_TEXTURE_SIZE");
  if (volume.voxels.size() != size_t(volume.voxel_count()) * voxel_size(volume.type))
    throw_bad_input(volume.source, "voxel buffer does not match its dimensions");
  const VolumeTexels format = volume_texel_format(volume, storage);
  VolumeTexture vt;
  vt.dims = d;
  vt.axes = axes;
  vt.internal_format = format.internal_format;
  vt.value_scale = format.value_scale;
  vt.value_offset = format.value_offset;
  vt.texture = create_texture();
  glBindTexture(GL_TEXTURE_3D, vt.texture.id());
  set_texture_sampling(GL_TEXTURE_3D, GL_LINEAR);
  glTexImage3D(GL_TEXTURE_3D, 0, GLint(vt.internal_format), d[axes[0]], d[axes[1]], d[axes[2]], 0, GL_RED,
               format.type, nullptr);
  glBindTexture(GL_TEXTURE_3D, 0);
  check_gl("allocating " + volume.source + " as a 3D texture");
  return vt;
}

void upload_volume_layers(const Volume& volume, const VolumeTexture& texture, int z_begin, int z_end) {
  const VolumeTexels format = volume_texel_format(volume);
  const glm::ivec3 d = texture.dims, axes = texture.axes;
  z_begin = std::clamp(z_begin, 0, texture.layers());
  z_end = std::clamp(z_end, z_begin, texture.layers());
  if (z_begin == z_end) return;
  glBindTexture(GL_TEXTURE_3D, texture.texture.id());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  // Stored bytes go up as they are, unless the texture is padded past the
  // volume or holds its axes in another order.
  const bool as_stored = (volume.type == VoxelType::u8 || volume.type == VoxelType::u16 || volume.type == VoxelType::f32) &&
                         d == volume.dims && axes == kVolumeOrder;
  const int layers = std::min(upload_chunk_layers(volume, axes[2]), z_end - z_begin);
  const glm::ivec3 size(d[axes[0]], d[axes[1]], layers);  // a chunk, along the texture's axes
  std::vector<uint8_t> chunk(as_stored ? 0 : size_t(size.x) * size.y * size_t(size.z) * format.texel_bytes);
  // A chunk of layers at a time: no converted copy of the whole volume, and a
  // mapped volume's pages can be released as they are read.
  for (int z = z_begin; z < z_end; z += layers) {
    const int n = std::min(layers, z_end - z);
    if (as_stored) {
      const size_t layer = size_t(d.x) * size_t(d.y) * format.texel_bytes;
      glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, z, d.x, d.y, n, GL_RED, format.type,
                      volume.voxels.data() + layer * size_t(z));
      note_voxels_read(volume.voxels, layer * size_t(n));
    } else {
      glm::ivec3 lo(0), block = d;
      lo[axes[2]] = z;
      block[axes[2]] = n;
      fill_block_texels(volume, lo, block, chunk.data(), axes);
      glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, z, size.x, size.y, n, GL_RED, format.type, chunk.data());
    }
  }
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glBindTexture(GL_TEXTURE_3D, 0);
  check_gl("uploading " + volume.source + " as a 3D texture");
}

VolumeTexture upload_volume_texture(const Volume& volume, const Capabilities& caps, const glm::ivec3& texels,
                                    TexelStorage storage) {
  VolumeTexture vt = allocate_volume_texture(volume, caps, texels, storage);
  upload_volume_layers(volume, vt, 0, vt.layers());
  return vt;
}

}  // namespace lamina
