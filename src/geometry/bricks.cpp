#include "lamina/geometry/bricks.h"

#include <algorithm>
#include <cmath>

#include "lamina/common/parallel.h"

namespace lamina {

double BrickGrid::line(int axis, int i) const {
  return double(std::min(int64_t(i) * brick_size, int64_t(dims[axis]))) * spacing[axis];
}

// The chessboard distance transform in two raster sweeps (Rosenfeld and
// Pfaltz 1966): forward, each block takes the least of its 13 neighbours
// already visited plus 1; backward, the same from the other 13. Unit steps
// to all 26 neighbours make the result exact for the chessboard metric. The
// sweeps run over a copy with a border of empty blocks, so that no
// neighbour needs a bounds check.
std::vector<uint8_t> empty_reach(const BrickGrid& grid, const std::vector<uint8_t>& flags) {
  const glm::ivec3 n = grid.bricks;
  std::vector<uint8_t> reach(size_t(grid.count()));
  const auto drawn = [&](size_t i) { return i < flags.size() && flags[i] != 0; };
  if (grid.count() > kMostReachBlocks) {
    for (size_t i = 0; i < reach.size(); ++i) reach[i] = drawn(i) ? 0 : 1;
    return reach;
  }
  const int64_t row = n.x + 2, layer = row * (n.y + 2);
  const auto padded = [&](int i, int j, int k) { return size_t((i + 1) + row * (j + 1) + layer * (k + 1)); };
  std::vector<int> d(size_t(layer * (n.z + 2)), kMostEmptyReach);
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i)
        if (drawn(size_t(grid.index(i, j, k)))) d[padded(i, j, k)] = 0;
  // The neighbours visited before a block in the forward sweep: a step back
  // along z, or along y in its layer, or along x in its row.
  std::vector<int64_t> before;
  for (int dk = -1; dk <= 0; ++dk)
    for (int dj = -1; dj <= (dk < 0 ? 1 : 0); ++dj)
      for (int di = -1; di <= (dk < 0 || dj < 0 ? 1 : -1); ++di) before.push_back(di + row * dj + layer * dk);
  const auto relax = [&](size_t at, int64_t sign) {
    int& r = d[at];
    if (r == 0) return;
    for (int64_t o : before) r = std::min(r, d[size_t(int64_t(at) + sign * o)] + 1);
    r = std::min(r, kMostEmptyReach);
  };
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) relax(padded(i, j, k), 1);
  for (int k = n.z - 1; k >= 0; --k)
    for (int j = n.y - 1; j >= 0; --j)
      for (int i = n.x - 1; i >= 0; --i) relax(padded(i, j, k), -1);
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) reach[size_t(grid.index(i, j, k))] = uint8_t(d[padded(i, j, k)]);
  return reach;
}

BrickGrid make_brick_grid(const glm::ivec3& dims, const glm::dvec3& spacing, int brick_size) {
  BrickGrid grid;
  grid.dims = glm::max(dims, glm::ivec3(0));
  grid.spacing = spacing;
  grid.brick_size = std::max(brick_size, 1);
  grid.bricks = (grid.dims + grid.brick_size - 1) / grid.brick_size;
  return grid;
}

std::vector<BrickRange> brick_ranges(const BrickGrid& grid, const std::vector<float>& values) {
  std::vector<BrickRange> ranges(size_t(grid.count()));
  if (values.size() != size_t(int64_t(grid.dims.x) * grid.dims.y * grid.dims.z)) return ranges;
  const int b = grid.brick_size;
  const glm::ivec3 d = grid.dims;
  // Brick z-layers in parallel; each brick reads its voxels and a one-voxel border.
  parallel_for(0, grid.bricks.z, [&](int64_t bk) {
    for (int bj = 0; bj < grid.bricks.y; ++bj)
      for (int bi = 0; bi < grid.bricks.x; ++bi) {
        const glm::ivec3 brick(bi, bj, int(bk));
        const glm::ivec3 lo = glm::max(brick * b - 1, glm::ivec3(0));
        const glm::ivec3 hi = glm::min((brick + 1) * b, d - 1);
        float mn = INFINITY, mx = -INFINITY;
        for (int k = lo.z; k <= hi.z; ++k)
          for (int j = lo.y; j <= hi.y; ++j) {
            const float* row = values.data() + size_t(int64_t(d.x) * (j + int64_t(d.y) * k));
            for (int i = lo.x; i <= hi.x; ++i) {
              mn = std::min(mn, row[i]);
              mx = std::max(mx, row[i]);
            }
          }
        ranges[size_t(grid.index(bi, bj, int(bk)))] = {mn, mx};
      }
  });
  return ranges;
}

std::vector<BrickRange> dilate_brick_ranges(const BrickGrid& grid, const std::vector<BrickRange>& ranges,
                                            const glm::ivec3& reach_lo, const glm::ivec3& reach_hi) {
  std::vector<BrickRange> out(ranges.size());
  if (ranges.size() != size_t(grid.count())) return out;
  const glm::ivec3 lo = glm::clamp(reach_lo, -1, 0), hi = glm::clamp(reach_hi, 0, 1);
  for (int k = 0; k < grid.bricks.z; ++k)
    for (int j = 0; j < grid.bricks.y; ++j)
      for (int i = 0; i < grid.bricks.x; ++i) {
        BrickRange r{INFINITY, -INFINITY};
        for (int dk = std::max(k + lo.z, 0); dk <= std::min(k + hi.z, grid.bricks.z - 1); ++dk)
          for (int dj = std::max(j + lo.y, 0); dj <= std::min(j + hi.y, grid.bricks.y - 1); ++dj)
            for (int di = std::max(i + lo.x, 0); di <= std::min(i + hi.x, grid.bricks.x - 1); ++di) {
              const BrickRange& n = ranges[size_t(grid.index(di, dj, dk))];
              r.lo = std::min(r.lo, n.lo);
              r.hi = std::max(r.hi, n.hi);
            }
        out[size_t(grid.index(i, j, k))] = r;
      }
  return out;
}

Box brick_box_bounds(const BrickGrid& grid, const BrickBox& box) {
  return Box{grid.node(box.lo.x, box.lo.y, box.lo.z), grid.node(box.hi.x, box.hi.y, box.hi.z)};
}

int64_t brick_count(const BrickBox& box) {
  const glm::ivec3 n = glm::max(box.hi - box.lo, glm::ivec3(0));
  return int64_t(n.x) * n.y * n.z;
}

bool contains(const BrickBox& box, const glm::ivec3& b) {
  return b.x >= box.lo.x && b.y >= box.lo.y && b.z >= box.lo.z && b.x < box.hi.x && b.y < box.hi.y && b.z < box.hi.z;
}

}  // namespace lamina
