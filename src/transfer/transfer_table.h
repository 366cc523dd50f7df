// The transfer function sampled into a lookup table for the GPU modes.
//
// Entry e sits at data value x_e = range.min + e * (range.max - range.min) / (size - 1),
// so a texture lookup at (e + 0.5) / size with linear filtering interpolates
// between exact values. rgb is the colour (not premultiplied), a is the
// extinction tau(x) in 1/world units (not the opacity), so opacity correction
// for any step d is alpha = 1 - exp(-tau d) and linear interpolation happens
// in the quantity the integral is linear in.
#pragma once

#include <glm/vec4.hpp>
#include <vector>

#include "lamina/transfer/transfer_function.h"

namespace lamina {

struct TransferTable {
  ValueRange range;                // data values of the first and last entry
  double unit_distance = 1;        // d0 used to turn opacity into extinction
  std::vector<glm::vec4> entries;  // rgb colour, a = extinction tau
  int size() const { return int(entries.size()); }
};

// Table size that follows the data: one entry per stored value for 8-bit data
// (exact at every voxel value), else enough that the table step is finer than
// the transfer function's narrowest feature, between 1024 and 16384. A
// categorical transfer function gets one entry per integer value of the data
// range (place_on_volume checked the labels are integers), to be read with
// nearest filtering.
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
