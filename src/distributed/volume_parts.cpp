#include "lamina/distributed/volume_parts.h"

#include <algorithm>
#include <cstring>

#include "lamina/common/error.h"

namespace lamina {

LayerShare brick_layer_share(const BrickGrid& grid, int rank, int ranks) {
  const int64_t layers = grid.bricks.z, n = std::max(ranks, 1);
  const auto boundary = [&](int64_t r) { return int(r * layers / n); };
  return {boundary(rank), boundary(int64_t(rank) + 1)};
}

VoxelRegion layer_share_region(const BrickGrid& grid, const LayerShare& share) {
  const int lo = share.lo * grid.brick_size, hi = std::min(share.hi * grid.brick_size, grid.dims.z);
  if (hi <= lo) return {};
  return {{0, 0, lo}, {grid.dims.x, grid.dims.y, hi - lo}};
}

std::vector<size_t> pvti_piece_share(const std::vector<int64_t>& voxels, int rank, int ranks) {
  int64_t total = 0;
  for (int64_t v : voxels) total += v;
  // A piece goes to the rank its middle sample falls to.
  std::vector<size_t> mine;
  int64_t before = 0;
  for (size_t p = 0; p < voxels.size(); ++p) {
    const int64_t middle = before + voxels[p] / 2;
    if (total > 0 && middle * std::max(ranks, 1) / total == rank) mine.push_back(p);
    before += voxels[p];
  }
  return mine;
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
