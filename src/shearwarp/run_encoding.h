// Which cells of a volume a transfer function makes non-transparent, as runs
// along each principal axis's scanlines (GL-free).
//
// A cell is the box between 2x2x2 neighbouring sample centres, where the
// trilinear field is bounded by its eight corners; it is transparent when
// the transfer table's opacity is zero over their range (is_transparent on
// the table's prefix counts), so a sample in it adds nothing. The encoding
// holds no voxel values, only where the non-transparent cells are:
//   - per brick of lamina's brick grid (geometry/bricks.h, its value range
//     from the voxels the brick's cells touch): transparent, full (every
//     cell non-transparent: the table's opacity has no zero over the range)
//     or mixed, and for a mixed brick one bit per cell;
//   - per principal axis, built only when a view needs it: for every
//     scanline of cells along the axis's u direction, its runs of
//     non-transparent cells as [first, last] pairs.
// A new transfer function re-classifies only the bricks whose range meets
// a table entry that changed between zero and non-zero opacity, and rebuilds
// only the scanlines through them.
#pragma once

#include <cstdint>
#include <glm/ext/vector_int3_sized.hpp>
#include <memory>
#include <vector>

#include "lamina/geometry/bricks.h"
#include "lamina/transfer/transfer_table.h"
#include "lamina/volume/volume.h"

namespace lamina {

// The axes of a principal viewing axis w: u the scanline direction, v the
// other (u = x where w is not x, since x-fastest voxels are then contiguous).
struct AxisFrame {
  int u = 0, v = 1, w = 2;
};
AxisFrame axis_frame(int principal_axis);

// The runs of one principal axis: scanline (v, w) of cells holds runs
// runs[2 r], runs[2 r + 1] (first and last cell along u, inclusive) for
// offsets[s] <= r < offsets[s + 1], s = v + cells_v * w.
struct AxisRuns {
  bool built = false;
  std::vector<uint32_t> offsets;
  std::vector<uint16_t> runs;
};

enum class BrickClass : uint8_t { transparent, full, mixed };

class RunEncoding {
 public:
  // Forgets everything and computes the bricks' value ranges (data values).
  void reset(std::shared_ptr<const Volume> volume, int threads = 0);
  // Classifies the bricks (and the cells of mixed ones) under `table`,
  // re-doing only those the change from the last table can affect, and
  // marks the scanlines through them for rebuilding. Returns the bricks re-classified.
  int64_t classify(const TransferTable& table, const OpacityPrefix& prefix, int threads = 0);
  // The runs of principal axis `axis`, built (or brought up to date) now.
  const AxisRuns& axis(int axis, int threads = 0);

  // Cells per axis: max(dims - 1, 1).
  glm::ivec3 cells() const { return cells_; }
  int axes_built() const;
  // Bytes the encoding holds: brick classes and masks, every built axis's runs.
  int64_t bytes() const;
  // Whether cell (i, j, k) is non-transparent (for tests).
  bool cell_visible(int i, int j, int k) const;

 private:
  void classify_brick(int64_t brick, const OpacityPrefix& prefix);
  void build_axis(int axis, int threads);

  std::shared_ptr<const Volume> volume_;
  glm::ivec3 cells_{0};
  BrickGrid grid_;                          // lamina's grid over the voxels; brick b holds cells [16 b, 16 b + 16)
  std::vector<BrickRange> ranges_;          // per brick, data values
  std::vector<BrickClass> classes_;
  std::vector<std::vector<uint16_t>> masks_;  // mixed bricks: 16 x 16 rows of 16 bits (x fastest)
  std::vector<uint8_t> nonzero_;            // the last table's entries: opacity non-zero
  ValueRange table_range_;
  std::vector<uint8_t> dirty_[3];           // per axis and brick: re-classified since that axis was built
  AxisRuns axes_[3];
};

inline constexpr int kEncodingBrick = 16;

}  // namespace lamina
