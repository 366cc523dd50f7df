// The volume as a 3D texture, in the data's own precision.
//
// Texel formats, chosen so every stored value is reproduced exactly and
// linear filtering interpolates the stored values (SPEC 1, trilinear):
//   u8  -> R8 (unorm: texel = c / 255)
//   i8  -> R8 of c + 128 (R8_SNORM maps both -128 and -127 to -1)
//   u16 -> R16 (unorm: texel = c / 65535)
//   i16 -> R16 of c + 32768 (R16_SNORM maps both -32768 and -32767 to -1)
//   u32, i32, f32 -> R32F (32-bit integers above 2^24 are rounded to float)
// and the texel maps back to the data value (after the file's rescale) as
//   data = texel * value_scale + value_offset.
// 8- and 16-bit data may also be held as floats, R32F of the same texel
// values (c / 255, c / 65535, rounded to float). The bytes still go up as
// bytes or shorts, and the GL converts them; the texture takes 4 bytes a voxel.
// 16-bit data filters to the same values either way (float weights), 8-bit
// data with float weights instead of R8's 8-bit ones.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "lamina/gl/context.h"
#include "lamina/gl/resources.h"
#include "lamina/volume/volume.h"

namespace lamina {

// A volume's stored values encoded as GL texels (the formats above), with
// the map back to data values. Shared by the 3D texture and slice2d's stacks.
struct VolumeTexels {
  GLenum internal_format = 0;  // GL_R8, GL_R16 or GL_R32F
  GLenum type = 0;             // GL_UNSIGNED_BYTE, GL_UNSIGNED_SHORT or GL_FLOAT (format GL_RED)
  size_t texel_bytes = 0;      // bytes of one texel as uploaded, of `type`
  size_t texture_texel_bytes = 0;  // bytes of one texel in texture memory
  double value_scale = 1;      // data = texel * value_scale + value_offset
  double value_offset = 0;
  std::vector<uint8_t> converted;  // texels when the stored bytes cannot be uploaded as they are
  const uint8_t* stored = nullptr; // else the volume's own voxels (which must outlive this)
  const uint8_t* data() const { return converted.empty() ? stored : converted.data(); }
};
// Throws a bad-input error when the voxel buffer does not match the dims.
VolumeTexels encode_volume_texels(const Volume& volume);

// How integer data is held in texture memory: in its own precision (R8,
// R16), with 8-bit data widened to R16, or as R32F. The texels filter to the
// same data values but for rounding: llvmpipe filters R8 with 8-bit weights,
// R16 and R32F with float ones (render/slice3d/options.h, TexelFormat). Float data
// is R32F in every storage.
enum class TexelStorage { native, r16, r32f };
// The format alone (converted and stored stay empty).
VolumeTexels volume_texel_format(const Volume& volume, TexelStorage storage = TexelStorage::native);

// Which of the volume's axes each axis of its texture runs along: texture
// axis a holds volume axis axes[a] ({0, 1, 2}: the volume's own order), so
// the texel at texture coordinate (c[axes[0]], c[axes[1]], c[axes[2]]) is the
// one at volume texel coordinate c. Why another order: a software rasteriser
// (llvmpipe) keeps a texture in plain memory, texel rows along its x and
// layers along its z, and a ray whose successive samples step along the rows
// reads them from the cache lines (and the pages) it has already read
// (view_aligned_axes).
using TexelAxes = glm::ivec3;
inline constexpr glm::ivec3 kVolumeOrder{0, 1, 2};

// The axes for rays along `voxel_direction` (in voxels, per unit of ray): the
// volume axis the rays move along most as the texture's x, the other two in
// their own order. `current` stays while its x axis is within 10% of the
// largest step, so that a view turning about 45 degrees does not lay the
// texture out again at every frame.
TexelAxes view_aligned_axes(const glm::dvec3& voxel_direction, const TexelAxes& current = kVolumeOrder);

struct VolumeTexture {
  Texture texture;             // GL_TEXTURE_3D, GL_LINEAR, CLAMP_TO_EDGE
  GLenum internal_format = 0;
  glm::ivec3 dims{0};          // texels along the volume's axes (the texture's size is dims[axes[a]])
  TexelAxes axes = kVolumeOrder;
  double value_scale = 1;
  double value_offset = 0;
  int layers() const { return dims[axes[2]]; }  // along the texture's z
};

// Throws a GL error naming the volume when a side exceeds GL_MAX_3D_TEXTURE_SIZE
// (slice3d pages those) or the upload fails (out of memory). Types stored
// in another form are converted a few layers at a time. `texels` (0: the
// volume's dims) may be larger than the volume: the texels beyond it repeat
// its last ones, as CLAMP_TO_EDGE would.
VolumeTexture upload_volume_texture(const Volume& volume, const Capabilities& caps,
                                    const glm::ivec3& texels = glm::ivec3(0),
                                    TexelStorage storage = TexelStorage::native);

// The same in steps, so that a viewer can upload a large volume over several
// frames: the texture without texels (the same checks), then layers
// [z_begin, z_end) of its texels (along the texture's z, volume axis
// axes[2]); upload_volume_layers(volume, t, 0, t.layers()) after
// allocate_volume_texture is upload_volume_texture.
VolumeTexture allocate_volume_texture(const Volume& volume, const Capabilities& caps,
                                      const glm::ivec3& texels = glm::ivec3(0),
                                      TexelStorage storage = TexelStorage::native, const TexelAxes& axes = kVolumeOrder);
void upload_volume_layers(const Volume& volume, const VolumeTexture& texture, int z_begin, int z_end);
// Layers of about 16 MiB of texels along volume axis `axis`: a step's worth
// of upload_volume_layers.
int upload_chunk_layers(const Volume& volume, int axis = 2);

}  // namespace lamina
