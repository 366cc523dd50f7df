#include "distributed/volume_parts.h"

#include <algorithm>
#include <cstring>

#include "common/error.h"
#include "paging/page_fill.h"

namespace lamina {

LayerShare brick_layer_share(const BrickGrid& grid, int rank, int ranks) {
  const int64_t layers = grid.bricks.z, n = std::max(ranks, 1);
  // Boundaries ceil(r L / N): rank 0 gets ceil(L / N) >= 1 layers.
  const auto boundary = [&](int64_t r) { return int((r * layers + n - 1) / n); };
  return {boundary(rank), boundary(int64_t(rank) + 1)};
}

VoxelRegion layer_share_region(const BrickGrid& grid, const LayerShare& share) {
  const SliceRange slices = brick_layer_slices(grid, share.lo, share.hi);
  if (slices.count() <= 0) return {};
  return {{0, 0, slices.first}, {grid.dims.x, grid.dims.y, slices.count()}};
}

VoxelRegion owned_region(const BrickGrid& grid, const BrickBox& box, int ghost) {
  if (brick_count(box) == 0) return {};
  const glm::ivec3 lo = glm::max(box.lo * grid.brick_size - ghost, glm::ivec3(0));
  const glm::ivec3 hi = glm::min(box.hi * grid.brick_size + ghost, grid.dims);
  return {lo, hi - lo};
}

Volume copy_region(const Volume& volume, const VoxelRegion& region) {
  const glm::ivec3 lo = region.first, hi = region.first + region.dims;
  if (region.empty() || glm::any(glm::lessThan(lo, glm::ivec3(0))) || glm::any(glm::greaterThan(hi, volume.dims)))
    throw_bad_input(volume.source, "the region asked for is not inside the volume's samples");
  if (volume.voxels.size() != size_t(volume.voxel_count()) * voxel_size(volume.type))
    throw_bad_input(volume.source, "voxel buffer does not match its dimensions");
  Volume part;
  part.dims = region.dims;
  part.spacing = volume.spacing;
  part.direction = volume.direction;
  part.origin = volume.origin + volume.direction * (glm::dvec3(lo) * volume.spacing);
  part.type = volume.type;
  part.rescale_slope = volume.rescale_slope;
  part.rescale_intercept = volume.rescale_intercept;
  part.source = volume.source;
  part.array = volume.array;
  const size_t size = voxel_size(volume.type), row = size_t(region.dims.x) * size;
  std::vector<uint8_t> bytes(size_t(region.count()) * size);
  const uint8_t* from = volume.voxels.data();
  for (int k = 0; k < region.dims.z; ++k)
    for (int j = 0; j < region.dims.y; ++j)
      std::memcpy(bytes.data() + part.index(0, j, k) * size, from + volume.index(lo.x, lo.y + j, lo.z + k) * size, row);
  part.voxels = VoxelBuffer(std::move(bytes));
  update_stored_range(part);
  return part;
}

}  // namespace lamina
