// What each rank reads: the brick-range pass split by z-layers gives the
// ranges of the whole pass, the shares cover the layers once, and a rank's
// region holds its box and ghosts.
#include "lamina/distributed/volume_parts.h"

#include <gtest/gtest.h>

#include <cstring>

#include "lamina/common/error.h"
#include "lamina/paging/page_fill.h"

namespace lamina {
namespace {

// u16 voxels that vary along every axis, on dims no brick size divides.
Volume ramp_volume(const glm::ivec3& dims) {
  Volume v;
  v.dims = dims;
  v.spacing = {0.7, 1.0, 1.3};
  v.origin = {2, -1, 5};
  v.type = VoxelType::u16;
  v.rescale_slope = 0.5;
  v.source = "ramp";
  v.voxels.resize(size_t(v.voxel_count()) * 2);
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) {
        const uint16_t s = uint16_t((i * 7919 + j * 104729 + k * 1299709) % 65521);
        std::memcpy(v.voxels.data() + v.index(i, j, k) * 2, &s, 2);
      }
  update_stored_range(v);
  return v;
}

void expect_ranges_equal(const std::vector<BrickRange>& got, const std::vector<BrickRange>& expected,
                         const std::string& what) {
  ASSERT_EQ(got.size(), expected.size()) << what;
  for (size_t b = 0; b < expected.size(); ++b) {
    EXPECT_EQ(got[b].lo, expected[b].lo) << what << ", brick " << b;
    EXPECT_EQ(got[b].hi, expected[b].hi) << what << ", brick " << b;
  }
}

// Each rank reads its layers' own slices, none twice; the ranges widened by
// every share give the whole pass's ranges and the stored range.
TEST(VolumeParts, LayerSharesGiveTheWholePassRanges) {
  for (const glm::ivec3 dims : {glm::ivec3(19, 11, 37), glm::ivec3(8, 8, 8), glm::ivec3(30, 5, 3)}) {
    const Volume v = ramp_volume(dims);
    const BrickGrid grid = make_brick_grid(v.dims, v.spacing, 4);
    for (int ranks = 1; ranks <= 12; ++ranks) {
      std::vector<BrickRange> ranges = empty_brick_ranges(grid);
      int next = 0;
      int64_t read = 0;
      ValueRange stored{INFINITY, -INFINITY};
      for (int r = 0; r < ranks; ++r) {
        const LayerShare share = brick_layer_share(grid, r, ranks);
        EXPECT_EQ(share.lo, next);
        next = share.hi;
        const VoxelRegion region = layer_share_region(grid, share);
        if (region.empty()) continue;
        const Volume slab = copy_region(v, region);
        read += region.count();
        stored = {std::min(stored.min, slab.stored_range.min), std::max(stored.max, slab.stored_range.max)};
        add_to_brick_ranges(grid, slab, region.first, ranges);
      }
      EXPECT_EQ(next, grid.bricks.z);
      EXPECT_EQ(read, v.voxel_count());
      expect_ranges_equal(ranges, volume_brick_ranges(grid, v), std::to_string(ranks) + " ranks");
      EXPECT_EQ(stored.min, v.stored_range.min);
      EXPECT_EQ(stored.max, v.stored_range.max);
    }
  }
}

// Blocks in any order, overlapping like VTK's point pieces, as a .pvti's
// piece files are shared out.
TEST(VolumeParts, PieceSharesGiveTheWholePassRanges) {
  const Volume v = ramp_volume({23, 17, 29});
  const BrickGrid grid = make_brick_grid(v.dims, v.spacing, 8);
  std::vector<VoxelRegion> pieces;
  for (int z : {0, 9, 20})
    for (int y : {0, 6})
      for (int x : {0, 12}) {
        const glm::ivec3 first(x, y, z), next(x ? 23 : 13, y ? 17 : 7, z == 0 ? 10 : z == 9 ? 21 : 29);
        pieces.push_back({first, next - first});
      }
  std::vector<int64_t> voxels;
  for (const VoxelRegion& p : pieces) voxels.push_back(p.count());
  for (int ranks : {1, 3, 5, 16}) {
    std::vector<BrickRange> ranges = empty_brick_ranges(grid);
    size_t shared = 0;
    for (int r = ranks - 1; r >= 0; --r)
      for (size_t p : pvti_piece_share(voxels, r, ranks)) {
        add_to_brick_ranges(grid, copy_region(v, pieces[p]), pieces[p].first, ranges);
        ++shared;
      }
    EXPECT_EQ(shared, pieces.size());
    expect_ranges_equal(ranges, volume_brick_ranges(grid, v), std::to_string(ranks) + " ranks");
  }
  std::vector<BrickRange> ranges = empty_brick_ranges(grid);
  EXPECT_THROW(add_to_brick_ranges(grid, copy_region(v, pieces[0]), {20, 0, 0}, ranges), Error);  // past the volume
}

TEST(VolumeParts, OwnedRegionsHoldTheBoxAndItsGhostsClamped) {
  const BrickGrid grid = make_brick_grid({37, 30, 27}, glm::dvec3(1.0), 8);
  const VoxelRegion inner = owned_region(grid, {{1, 1, 1}, {3, 2, 2}}, 2);
  EXPECT_EQ(inner.first, glm::ivec3(6, 6, 6));
  EXPECT_EQ(inner.dims, glm::ivec3(20, 12, 12));
  const VoxelRegion edge = owned_region(grid, {{0, 2, 3}, {5, 4, 4}}, 3);
  EXPECT_EQ(edge.first, glm::ivec3(0, 13, 21));
  EXPECT_EQ(edge.dims, glm::ivec3(37, 17, 6));
  EXPECT_TRUE(owned_region(grid, {{2, 2, 2}, {2, 3, 3}}, 2).empty());
}

TEST(VolumeParts, ACopiedRegionHoldsItsSamplesWhereTheySit) {
  const Volume v = ramp_volume({19, 11, 13});
  const VoxelRegion region{{3, 2, 5}, {7, 9, 4}};
  const Volume part = copy_region(v, region);
  ASSERT_EQ(part.dims, region.dims);
  for (int k = 0; k < region.dims.z; ++k)
    for (int j = 0; j < region.dims.y; ++j)
      for (int i = 0; i < region.dims.x; ++i)
        ASSERT_EQ(stored_value(part, i, j, k), stored_value(v, i + 3, j + 2, k + 5));
  const glm::dvec3 a = volume_to_world(part, 0.5 * part.spacing);
  const glm::dvec3 b = volume_to_world(v, (glm::dvec3(region.first) + 0.5) * v.spacing);
  EXPECT_LT(glm::length(a - b), 1e-12);
  EXPECT_EQ(part.rescale_slope, 0.5);
  EXPECT_THROW(copy_region(v, {{15, 0, 0}, {5, 1, 1}}), Error);
}

}  // namespace
}  // namespace lamina
