#include "lamina/paging/page_fill.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "lamina/common/error.h"
#include "lamina/common/parallel.h"
#include "lamina/volume/mapped_file.h"

namespace lamina {

namespace {

template <class T>
T load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// The stored value of voxel `index`, as double.
double stored(const Volume& v, size_t index) { return load_stored(v.voxels.data() + index * voxel_size(v.type), v.type); }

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

void fill_block_texels(const Volume& volume, const glm::ivec3& lo, const glm::ivec3& size, uint8_t* out,
                       const glm::ivec3& axes) {
  if (volume.chunks && volume.voxels.empty()) return fill_block_texels(*volume.chunks, lo, size, out, axes);
  check_voxels(volume);
  const glm::ivec3 d = volume.dims;
  const size_t tb = texel_bytes(volume.type), vb = voxel_size(volume.type);
  // Voxel steps along the volume's axes, as index offsets.
  const glm::i64vec3 stride(1, d.x, int64_t(d.x) * d.y);
  // Texels along the texture's axes, x fastest.
  const glm::ivec3 n(size[axes[0]], size[axes[1]], size[axes[2]]);
  const auto along = [&](int a, int i) { return clamp_to(lo[axes[a]] + i, d[axes[a]]) * stride[axes[a]]; };
  // Threads only for an upload's layers, not for a page.
  const int threads = int64_t(n.x) * n.y * n.z >= (int64_t(1) << 20) ? 0 : 1;
  parallel_for(0, n.z, [&](int64_t k) {
    for (int j = 0; j < n.y; ++j) {
      const int64_t row = along(2, int(k)) + along(1, j);
      uint8_t* o = out + (size_t(k) * size_t(n.y) + size_t(j)) * size_t(n.x) * tb;
      for (int i = 0; i < n.x; ++i, o += tb) {
        const size_t index = size_t(row + along(0, i));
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
  }, threads);
  // A mapped volume's pages read: each row of the block along the volume's x
  // touches at least one 4 KiB page, whichever order the texels are written in.
  note_voxels_read(volume.voxels, uint64_t(size.y) * uint64_t(size.z) * std::max<uint64_t>(uint64_t(size.x) * vb, 4096));
}

std::vector<BrickRange> volume_brick_ranges(const BrickGrid& grid, const Volume& volume, const ProgressFn& progress) {
  if (volume.chunks && volume.voxels.empty()) return volume_brick_ranges(grid, *volume.chunks, progress);
  if (volume.voxels.size() != size_t(volume.voxel_count()) * voxel_size(volume.type) || grid.dims != volume.dims)
    return std::vector<BrickRange>(size_t(grid.count()));
  std::vector<BrickRange> ranges = empty_brick_ranges(grid);
  add_to_brick_ranges(grid, volume, glm::ivec3(0), ranges, progress);
  return ranges;
}

std::vector<BrickRange> empty_brick_ranges(const BrickGrid& grid) {
  return std::vector<BrickRange>(size_t(grid.count()), BrickRange{INFINITY, -INFINITY});
}

void add_to_brick_ranges(const BrickGrid& grid, const Volume& region, const glm::ivec3& first,
                         std::vector<BrickRange>& ranges, const ProgressFn& progress) {
  check_voxels(region);
  const glm::ivec3 end = first + region.dims;
  if (glm::any(glm::lessThan(first, glm::ivec3(0))) || glm::any(glm::greaterThan(end, grid.dims)) ||
      ranges.size() != size_t(grid.count()))
    throw_bad_input(region.source, "the region for the brick ranges is not inside the volume");
  const int b = grid.brick_size;
  const glm::ivec3 d = grid.dims;
  const DataValue value{region};
  // The bricks along an axis whose footprint [n b - 1, (n + 1) b] (clamped) meets [lo, hi).
  const auto bricks_meeting = [&](int axis, int lo, int hi) {
    return glm::ivec2(std::max((lo - 1) / b, 0), std::min(hi / b, grid.bricks[axis] - 1));
  };
  const auto footprint = [&](int axis, int n) {
    return glm::ivec2(std::max(n * b - 1, 0), std::min((n + 1) * b, d[axis] - 1));
  };
  const glm::ivec2 layers = bricks_meeting(2, first.z, end.z);
  ProgressCounter counter(progress, "brick ranges", layers.y - layers.x + 1);
  counter.start();
  // A z-layer of bricks at a time (tasks never share a brick): each voxel row
  // of the region inside the layer's footprint updates the ranges of the
  // bricks it touches, so each voxel is converted once or twice, not once per brick.
  parallel_for(layers.x, layers.y + 1, [&](int64_t bk) {
    const glm::ivec2 kz = footprint(2, int(bk));
    const glm::ivec2 rows = bricks_meeting(1, first.y, end.y);
    const glm::ivec2 columns = bricks_meeting(0, first.x, end.x);
    std::vector<float> row(size_t(region.dims.x));
    const uint64_t layer_bytes = uint64_t(region.dims.x) * uint64_t(region.dims.y) * voxel_size(region.type);
    for (int k = std::max(kz.x, first.z); k <= std::min(kz.y, end.z - 1); ++k, note_voxels_read(region.voxels, layer_bytes))
      for (int j = first.y; j < end.y; ++j) {
        const size_t base = region.index(0, j - first.y, k - first.z);
        for (int i = 0; i < region.dims.x; ++i) row[size_t(i)] = value(base + size_t(i));
        for (int bj = rows.x; bj <= rows.y; ++bj) {
          const glm::ivec2 jy = footprint(1, bj);
          if (j < jy.x || j > jy.y) continue;
          for (int bi = columns.x; bi <= columns.y; ++bi) {
            const glm::ivec2 ix = footprint(0, bi);
            BrickRange& r = ranges[size_t(grid.index(bi, bj, int(bk)))];
            for (int i = std::max(ix.x, first.x); i <= std::min(ix.y, end.x - 1); ++i) {
              r.lo = std::min(r.lo, row[size_t(i - first.x)]);
              r.hi = std::max(r.hi, row[size_t(i - first.x)]);
            }
          }
        }
      }
    counter.add(1);
  });
}

void fill_block_texels(ChunkedVolume& volume, const glm::ivec3& lo, const glm::ivec3& size, uint8_t* out,
                       const glm::ivec3& axes) {
  // The samples the clamped block reads are [clamp(lo), clamp(lo + size - 1)]:
  // read them alone, and clamp within them as within the whole.
  const glm::ivec3 d = volume.geometry().dims;
  const glm::ivec3 first = glm::clamp(lo, glm::ivec3(0), d - 1);
  const glm::ivec3 last = glm::clamp(lo + size - 1, glm::ivec3(0), d - 1);
  const Volume region = volume.read_region(first, last - first + 1);
  fill_block_texels(region, lo - first, size, out, axes);
}

namespace {

// Brick ranges depend on the samples and the bricks' size alone.
bool same_brick_grid(const BrickGrid& a, const BrickGrid& b) { return a.dims == b.dims && a.brick_size == b.brick_size; }

}  // namespace

std::shared_ptr<const ChunkedVolume::FullPass> scan_chunked_volume(ChunkedVolume& volume, const BrickGrid& grid,
                                                                   const ProgressFn& progress) {
  if (auto pass = volume.full_pass(); pass && same_brick_grid(pass->grid, grid)) return pass;
  if (grid.dims != volume.geometry().dims)
    throw_bad_input(volume.geometry().source, "the brick grid does not match the volume's samples");
  // One pass: each block of chunks, decoded once, widens the stored range and its bricks' ranges.
  auto pass = std::make_shared<ChunkedVolume::FullPass>();
  pass->grid = grid;
  pass->ranges = empty_brick_ranges(grid);
  pass->stored_range = {INFINITY, -INFINITY};
  ProgressCounter counter(progress, "brick ranges", volume.chunk_counts().z);
  counter.start();
  int layer = 0;
  for_each_chunk_block(volume, chunk_block_bytes(volume.cache_capacity()), [&](const Volume& block, const glm::ivec3& first) {
    add_to_brick_ranges(grid, block, first, pass->ranges);
    pass->stored_range = {std::min(pass->stored_range.min, block.stored_range.min),
                          std::max(pass->stored_range.max, block.stored_range.max)};
    const int z = first.z / volume.chunk_dims().z;
    if (z > layer) counter.add(z - layer);
    layer = z;
  });
  counter.add(volume.chunk_counts().z - layer);
  volume.remember_full_pass(pass);
  return pass;
}

std::vector<BrickRange> volume_brick_ranges(const BrickGrid& grid, ChunkedVolume& volume, const ProgressFn& progress) {
  if (grid.dims != volume.geometry().dims) return std::vector<BrickRange>(size_t(grid.count()));
  return scan_chunked_volume(volume, grid, progress)->ranges;
}

void finish_stored_range(Volume& volume, const BrickGrid& grid, const ProgressFn& progress) {
  if (!volume.chunks || !volume.voxels.empty() || !volume.stored_range_estimated) return;
  volume.stored_range = scan_chunked_volume(*volume.chunks, grid, progress)->stored_range;
  volume.stored_range_estimated = false;
  volume.notes.push_back("stored range exact (the full pass that found the brick ranges)");
}

}  // namespace lamina
