#include "paging/page_fill.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "common/error.h"
#include "common/parallel.h"

namespace lamina {

namespace {

template <class T>
T load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// The stored value at byte offset `at`, as double.
double stored(const Volume& v, size_t index) {
  const uint8_t* p = v.voxels.data() + index * voxel_size(v.type);
  switch (v.type) {
    case VoxelType::u8: return *p;
    case VoxelType::i8: return load<int8_t>(p);
    case VoxelType::u16: return load<uint16_t>(p);
    case VoxelType::i16: return load<int16_t>(p);
    case VoxelType::u32: return load<uint32_t>(p);
    case VoxelType::i32: return load<int32_t>(p);
    case VoxelType::f32: return load<float>(p);
  }
  return 0;
}

// The data value as data_values() computes it.
struct DataValue {
  const Volume& v;
  bool identity = v.rescale_slope == 1.0 && v.rescale_intercept == 0.0;
  float operator()(size_t index) const {
    const double s = stored(v, index);
    return float(identity ? s : v.rescale_slope * s + v.rescale_intercept);
  }
};

void check_voxels(const Volume& volume) {
  if (volume.voxels.size() != size_t(volume.voxel_count()) * voxel_size(volume.type))
    throw_bad_input(volume.source, "voxel buffer does not match its dimensions");
}

int clamp_to(int i, int n) { return std::clamp(i, 0, n - 1); }

}  // namespace

size_t texel_bytes(VoxelType type) {
  switch (type) {
    case VoxelType::u8:
    case VoxelType::i8: return 1;
    case VoxelType::u16:
    case VoxelType::i16: return 2;
    default: return 4;
  }
}

void fill_block_texels(const Volume& volume, const glm::ivec3& lo, const glm::ivec3& size, uint8_t* out) {
  check_voxels(volume);
  const glm::ivec3 d = volume.dims;
  const size_t tb = texel_bytes(volume.type), vb = voxel_size(volume.type);
  for (int z = 0; z < size.z; ++z)
    for (int y = 0; y < size.y; ++y) {
      const size_t row = volume.index(0, clamp_to(lo.y + y, d.y), clamp_to(lo.z + z, d.z));
      uint8_t* o = out + (size_t(z) * size.y + y) * size_t(size.x) * tb;
      for (int x = 0; x < size.x; ++x, o += tb) {
        const size_t index = row + size_t(clamp_to(lo.x + x, d.x));
        const uint8_t* p = volume.voxels.data() + index * vb;
        switch (volume.type) {
          case VoxelType::u8:
          case VoxelType::u16: std::memcpy(o, p, tb); break;
          case VoxelType::i8: *o = uint8_t(int(load<int8_t>(p)) + 128); break;
          case VoxelType::i16: {
            const uint16_t u = uint16_t(int(load<int16_t>(p)) + 32768);
            std::memcpy(o, &u, 2);
            break;
          }
          default: {
            const float f = float(stored(volume, index));
            std::memcpy(o, &f, 4);
          }
        }
      }
    }
}

std::vector<BrickRange> volume_brick_ranges(const BrickGrid& grid, const Volume& volume, const ProgressFn& progress) {
  std::vector<BrickRange> ranges(size_t(grid.count()));
  if (volume.voxels.size() != size_t(volume.voxel_count()) * voxel_size(volume.type) || grid.dims != volume.dims)
    return ranges;
  const int b = grid.brick_size;
  const glm::ivec3 d = grid.dims;
  const DataValue value{volume};
  ProgressCounter counter(progress, "brick ranges", grid.bricks.z);
  counter.start();
  // One pass over the voxels, a z-layer of bricks at a time: each voxel row
  // of the layer (and the one-voxel border) updates the ranges of the bricks
  // it touches, so each voxel is converted about once, not once per brick.
  parallel_for(0, grid.bricks.z, [&](int64_t bk) {
    std::vector<BrickRange> layer(size_t(grid.bricks.x) * grid.bricks.y, BrickRange{INFINITY, -INFINITY});
    std::vector<float> row(size_t(d.x));
    const int k_lo = std::max(int(bk) * b - 1, 0), k_hi = std::min((int(bk) + 1) * b, d.z - 1);
    for (int k = k_lo; k <= k_hi; ++k)
      for (int j = 0; j < d.y; ++j) {
        const size_t base = volume.index(0, j, k);
        for (int i = 0; i < d.x; ++i) row[size_t(i)] = value(base + size_t(i));
        // The bricks along y whose footprint [bj b - 1, (bj + 1) b] holds row j.
        for (int bj = std::max(j / b - 1, 0); bj <= std::min((j + 1) / b, grid.bricks.y - 1); ++bj) {
          if (j < bj * b - 1 || j > std::min((bj + 1) * b, d.y - 1)) continue;
          for (int bi = 0; bi < grid.bricks.x; ++bi) {
            const int lo = std::max(bi * b - 1, 0), hi = std::min((bi + 1) * b, d.x - 1);
            BrickRange& r = layer[size_t(bi + grid.bricks.x * bj)];
            for (int i = lo; i <= hi; ++i) {
              r.lo = std::min(r.lo, row[size_t(i)]);
              r.hi = std::max(r.hi, row[size_t(i)]);
            }
          }
        }
      }
    for (int bj = 0; bj < grid.bricks.y; ++bj)
      for (int bi = 0; bi < grid.bricks.x; ++bi)
        ranges[size_t(grid.index(bi, bj, int(bk)))] = layer[size_t(bi + grid.bricks.x * bj)];
    counter.add(1);
  });
  return ranges;
}

}  // namespace lamina
