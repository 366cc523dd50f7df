// What a page's slot holds, filled from the volume's voxels (GL-free), and
// the brick value ranges for empty-space skipping found in one pass over the
// voxels, without a float copy of the volume.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "lamina/common/progress.h"
#include "lamina/geometry/bricks.h"
#include "lamina/volume/chunked_volume.h"
#include "lamina/volume/volume.h"

namespace lamina {

// Bytes of one texel of a type's texture format (render/volume_texture.h):
// u8 and i8 -> 1 (i8 shifted by 128), u16 and i16 -> 2 (i16 shifted by
// 32768), u32, i32 and f32 -> 4 (float).
size_t texel_bytes(VoxelType type);

// The texels of the block of `size` voxels starting at voxel `lo` (which may
// lie outside the volume: coordinates are clamped to it, as CLAMP_TO_EDGE
// does), encoded as texel_bytes(volume.type) each, into `out` (size.x *
// size.y * size.z texels) in the order of a texture whose axis a runs along
// the volume's axis axes[a]: volume axis axes[0] fastest, axes[2] slowest
// (render/volume_texture.h, TexelAxes).
void fill_block_texels(const Volume& volume, const glm::ivec3& lo, const glm::ivec3& size, uint8_t* out,
                       const glm::ivec3& axes = {0, 1, 2});

// brick_ranges(grid, data_values(volume)) computed from the voxels directly:
// the same ranges, without the 4 bytes per voxel of the float copy.
// `progress` hears "brick ranges", by z-layers of bricks done.
std::vector<BrickRange> volume_brick_ranges(const BrickGrid& grid, const Volume& volume,
                                            const ProgressFn& progress = {});

// Widens the range of every brick whose footprint (its voxels and one more
// on every side) holds a voxel of `region`, the whole volume's samples
// [first, first + region.dims), by those voxels. Started from
// empty_brick_ranges and given regions that cover the volume (in any order,
// overlapping or not), it ends with volume_brick_ranges' values: min and max
// are exact. Distributed rendering splits the pass among ranks this way.
std::vector<BrickRange> empty_brick_ranges(const BrickGrid& grid);
void add_to_brick_ranges(const BrickGrid& grid, const Volume& region, const glm::ivec3& first,
                         std::vector<BrickRange>& ranges, const ProgressFn& progress = {});

// The same two over a chunked volume (volume/chunked_volume.h): a block's
// texels decode only the chunks the block (clamped to the volume) overlaps,
// and the brick ranges are found slab by slab of chunk thickness, so each
// chunk is decoded once and only a slab of chunks is held at a time.
void fill_block_texels(ChunkedVolume& volume, const glm::ivec3& lo, const glm::ivec3& size, uint8_t* out,
                       const glm::ivec3& axes = {0, 1, 2});
std::vector<BrickRange> volume_brick_ranges(const BrickGrid& grid, ChunkedVolume& volume,
                                            const ProgressFn& progress = {});

// The one full pass over a chunked volume: each block of chunks decoded once
// gives both the exact stored range and `grid`'s brick ranges. Kept on the
// volume (ChunkedVolume::full_pass), so a later call with the same grid, and
// volume_brick_ranges, return it without decoding anything.
std::shared_ptr<const ChunkedVolume::FullPass> scan_chunked_volume(ChunkedVolume& volume, const BrickGrid& grid,
                                                                   const ProgressFn& progress = {});
// A volume left in its chunks with an estimated stored range
// (read_chunked_in_place without find_stored_range) gets the exact one from
// scan_chunked_volume(grid): the pass its renderer's brick ranges need anyway.
// Any other volume is left as it is.
void finish_stored_range(Volume& volume, const BrickGrid& grid, const ProgressFn& progress = {});

}  // namespace lamina
