// The transfer function sampled into a lookup table for the GPU modes.
//
// Entry e sits at data value x_e = range.min + e * (range.max - range.min) / (size - 1),
// so a texture lookup at (e + 0.5) / size with linear filtering interpolates
// between exact values. rgb is the colour (not premultiplied), a is the
// extinction tau(x) in 1/world units (not the opacity), so opacity correction
// for any step d is alpha = 1 - exp(-tau d) and linear interpolation happens
// in the quantity the integral is linear in.
//
// A transfer function with jumps (a Step colour map, a step-sharp segment,
// two points at one value) is not linear between the entries that straddle a
// jump, and no table size makes linear filtering exact there. Such a table
// carries cells: for each pair of neighbouring entries, where in between the
// jump lies and the limits on either side of it, so a lookup (table_entry,
// and the TABLE_JUMPS shader variant) is linear on each side of the jump and
// a step stays a step, as the reference evaluates it.
#pragma once

#include <glm/vec4.hpp>
#include <vector>

#include "lamina/transfer/transfer_function.h"

namespace lamina {

// The table between entries e and e + 1, fraction f of the way: linear from
// `start` to `before` for f < jump, from `after` to `end` from there on.
// `start` is entry e itself (the value at f = 0 exactly, which 8-bit data
// hits at every voxel centre); with a jump right at entry e, jump is 0 and
// `after` is the limit just above the entry. No jump in the cell: jump = 1.
struct TableCell {
  float jump = 1;
  glm::vec4 start{0.0f}, before{0.0f}, after{0.0f}, end{0.0f};
};

struct TransferTable {
  ValueRange range;                // data values of the first and last entry
  double unit_distance = 1;        // d0 used to turn opacity into extinction
  std::vector<glm::vec4> entries;  // rgb colour, a = extinction tau
  std::vector<TableCell> cells;    // size() - 1 cells where the transfer function jumps, else empty
  int size() const { return int(entries.size()); }
  bool has_jumps() const { return !cells.empty(); }
};

// The data values in `range` where the (non-categorical) transfer function
// jumps, in colour or opacity, sorted: its points and segment midpoints whose
// limits from either side differ.
std::vector<double> transfer_jumps(const TransferFunction& tf, const ValueRange& range);

// The table at data value x (clamped to the table's range) as the GPU reads
// it: linear between entries, on either side of a cell's jump.
glm::vec4 table_entry(const TransferTable& table, double x);

// Table size that follows the data: one entry per stored value for 8-bit data
// (exact at every voxel value), else enough that the table step is finer than
// the transfer function's narrowest feature, between 1024 and 16384. A
// categorical transfer function gets one entry per integer value of the data
// range (place_on_volume checked the labels are integers), to be read with
// nearest filtering. A table with jumps is made long enough that no cell
// holds two (up to 16384 entries).
int transfer_table_size(const TransferFunction& tf, const Volume& volume);

TransferTable make_transfer_table(const TransferFunction& tf, const ValueRange& range, int size,
                                  double unit_distance);
TransferTable make_transfer_table(const TransferFunction& tf, const Volume& volume);

// Opacity-table prefix sums for O(1) "is this value interval transparent"
// queries (empty-space skipping): true when a(x) == 0 for all x in [lo, hi].
struct OpacityPrefix {
  ValueRange range;
  std::vector<uint32_t> nonzero_prefix;  // nonzero_prefix[e + 1] = count of non-zero entries in [0, e]
};
OpacityPrefix make_opacity_prefix(const TransferTable& table);
bool is_transparent(const OpacityPrefix& prefix, double lo, double hi);

}  // namespace lamina
