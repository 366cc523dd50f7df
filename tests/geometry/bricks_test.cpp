// Bricks for empty-space skipping (geometry/bricks.h): the grid covers the
// volume, the value ranges cover every trilinear sample, no wider, and the
// empty reach is the chessboard distance to the nearest drawn block.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "lamina/geometry/bricks.h"

namespace lamina {
namespace {

// Cell-centred trilinear interpolation with clamped indices (SPEC 1), in voxel units.
float trilinear(const std::vector<float>& v, const glm::ivec3& d, const glm::dvec3& voxel) {
  const glm::dvec3 u = voxel - 0.5;
  const glm::ivec3 base(glm::floor(u));
  const glm::dvec3 f = u - glm::dvec3(base);
  double sum = 0;
  for (int c = 0; c < 8; ++c) {
    const glm::ivec3 q = glm::clamp(base + glm::ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1), glm::ivec3(0), d - 1);
    const double w = ((c & 1) ? f.x : 1 - f.x) * ((c & 2) ? f.y : 1 - f.y) * ((c & 4) ? f.z : 1 - f.z);
    sum += w * v[size_t(q.x + d.x * (q.y + d.y * q.z))];
  }
  return float(sum);
}

TEST(Bricks, GridCoversTheVolumeWithPartialLastBricks) {
  const BrickGrid grid = make_brick_grid({37, 16, 9}, {0.5, 1.0, 2.0}, 8);
  EXPECT_EQ(grid.bricks, glm::ivec3(5, 2, 2));
  EXPECT_EQ(grid.count(), 20);
  EXPECT_DOUBLE_EQ(grid.line(0, 4), 16.0);
  EXPECT_DOUBLE_EQ(grid.line(0, 5), 18.5) << "the last brick ends at the volume's face";
  EXPECT_DOUBLE_EQ(grid.line(2, 2), 18.0);
}

TEST(Bricks, RangesHoldEveryTrilinearSampleInTheBrick) {
  const glm::ivec3 d(37, 20, 11);
  const BrickGrid grid = make_brick_grid(d, {1.0, 0.7, 1.3}, 8);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> value(-50.0f, 50.0f);
  std::vector<float> v(size_t(d.x * d.y * d.z));
  for (float& x : v) x = value(rng);
  const std::vector<BrickRange> ranges = brick_ranges(grid, v);
  ASSERT_EQ(ranges.size(), size_t(grid.count()));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < grid.bricks.z; ++k)
    for (int j = 0; j < grid.bricks.y; ++j)
      for (int i = 0; i < grid.bricks.x; ++i) {
        const BrickRange r = ranges[size_t(grid.index(i, j, k))];
        const Box box = brick_box_bounds(grid, {{i, j, k}, {i + 1, j + 1, k + 1}});
        float seen_lo = INFINITY, seen_hi = -INFINITY;
        for (int s = 0; s < 400; ++s) {
          // Points inside and on the box's faces (corners included every few samples).
          glm::dvec3 t(unit(rng), unit(rng), unit(rng));
          if (s % 8 == 0) t = glm::round(t);
          const glm::dvec3 p = box.min + t * (box.max - box.min);
          const float x = trilinear(v, d, p / grid.spacing);
          EXPECT_GE(x, r.lo - 1e-4f);
          EXPECT_LE(x, r.hi + 1e-4f);
          seen_lo = std::min(seen_lo, x);
          seen_hi = std::max(seen_hi, x);
        }
        // Tight: the range is that of the brick's voxels and a one-voxel border, no wider.
        EXPECT_LE(r.hi - r.lo, 100.0f);
        EXPECT_LE(r.lo, seen_lo);
        EXPECT_GE(r.hi, seen_hi);
      }
  // A brick's range is exactly its voxels plus the border.
  const BrickRange r = ranges[size_t(grid.index(1, 1, 0))];
  float lo = INFINITY, hi = -INFINITY;
  for (int z = 0; z <= 8; ++z)
    for (int y = 7; y <= 16 && y < d.y; ++y)
      for (int x = 7; x <= 16; ++x) {
        lo = std::min(lo, v[size_t(x + d.x * (y + d.y * z))]);
        hi = std::max(hi, v[size_t(x + d.x * (y + d.y * z))]);
      }
  EXPECT_EQ(r.lo, lo);
  EXPECT_EQ(r.hi, hi);

  for (const auto& [reach_lo, reach_hi] : {std::pair{glm::ivec3(-1), glm::ivec3(1)}, std::pair{glm::ivec3(0, -1, 0), glm::ivec3(1, 0, 0)}}) {
    const std::vector<BrickRange> wide = dilate_brick_ranges(grid, ranges, reach_lo, reach_hi);
    for (int k = 0; k < grid.bricks.z; ++k)
      for (int j = 0; j < grid.bricks.y; ++j)
        for (int i = 0; i < grid.bricks.x; ++i) {
          BrickRange expected{INFINITY, -INFINITY};
          for (int n = 0; n < 27; ++n) {
            const glm::ivec3 offset = glm::ivec3(n % 3, (n / 3) % 3, n / 9) - 1;
            const glm::ivec3 q = glm::ivec3(i, j, k) + offset;
            if (glm::any(glm::lessThan(offset, reach_lo)) || glm::any(glm::greaterThan(offset, reach_hi))) continue;
            if (glm::any(glm::lessThan(q, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(q, grid.bricks))) continue;
            expected.lo = std::min(expected.lo, ranges[size_t(grid.index(q.x, q.y, q.z))].lo);
            expected.hi = std::max(expected.hi, ranges[size_t(grid.index(q.x, q.y, q.z))].hi);
          }
          EXPECT_EQ(wide[size_t(grid.index(i, j, k))].lo, expected.lo);
          EXPECT_EQ(wide[size_t(grid.index(i, j, k))].hi, expected.hi);
        }
  }
}

// The chessboard distance from block b to the nearest flagged block, by brute force.
int nearest_flagged(const BrickGrid& grid, const std::vector<uint8_t>& flags, const glm::ivec3& b) {
  int best = kMostEmptyReach;
  for (int k = 0; k < grid.bricks.z; ++k)
    for (int j = 0; j < grid.bricks.y; ++j)
      for (int i = 0; i < grid.bricks.x; ++i)
        if (flags[size_t(grid.index(i, j, k))]) {
          const glm::ivec3 d = glm::abs(glm::ivec3(i, j, k) - b);
          best = std::min(best, std::max({d.x, d.y, d.z}));
        }
  return best;
}

TEST(Bricks, EmptyReachIsTheChessboardDistanceToTheNearestDrawnBlock) {
  std::mt19937 rng(7);
  for (const double density : {0.002, 0.02, 0.2}) {
    const BrickGrid grid = make_brick_grid({23 * 4, 17 * 4, 11 * 4}, glm::dvec3(1.0), 4);
    std::vector<uint8_t> flags(size_t(grid.count()), 0);
    std::bernoulli_distribution drawn(density);
    for (uint8_t& f : flags) f = drawn(rng) ? 1 : 0;
    const std::vector<uint8_t> reach = empty_reach(grid, flags);
    ASSERT_EQ(reach.size(), flags.size());
    int wrong = 0, largest = 0;
    for (int k = 0; k < grid.bricks.z; ++k)
      for (int j = 0; j < grid.bricks.y; ++j)
        for (int i = 0; i < grid.bricks.x; ++i) {
          const int r = reach[size_t(grid.index(i, j, k))];
          wrong += r != nearest_flagged(grid, flags, {i, j, k});
          largest = std::max(largest, r);
        }
    EXPECT_EQ(wrong, 0) << "density " << density;
    EXPECT_GT(largest, 1) << "density " << density << ": some empty space reaches past one block";
  }
}

TEST(Bricks, EmptyReachWithoutDrawnBlocksIsTheLargest) {
  const BrickGrid grid = make_brick_grid({40, 8, 8}, glm::dvec3(1.0), 8);
  const std::vector<uint8_t> reach = empty_reach(grid, std::vector<uint8_t>(size_t(grid.count()), 0));
  for (uint8_t r : reach) EXPECT_EQ(r, kMostEmptyReach);
  std::vector<uint8_t> one(size_t(grid.count()), 0);
  one[2] = 1;
  EXPECT_EQ(empty_reach(grid, one), (std::vector<uint8_t>{2, 1, 0, 1, 2}));
}

// Past kMostReachBlocks the walk goes block by block: every empty block reaches 1.
TEST(Bricks, EmptyReachOfAVeryLargeGridIsOneBlock) {
  const BrickGrid grid = make_brick_grid({2049, 1024, 1}, glm::dvec3(1.0), 1);
  ASSERT_GT(grid.count(), kMostReachBlocks);
  std::vector<uint8_t> flags(size_t(grid.count()), 0);
  flags[12345] = 1;
  const std::vector<uint8_t> reach = empty_reach(grid, flags);
  EXPECT_EQ(reach[12345], 0);
  EXPECT_EQ(std::count(reach.begin(), reach.end(), uint8_t(1)), grid.count() - 1);
}

}  // namespace
}  // namespace lamina
