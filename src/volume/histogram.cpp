#include "lamina/volume/histogram.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace lamina {

Histogram make_histogram(const Volume& volume, const HistogramParams& params) {
  Histogram h;
  const bool eight_bit = volume.type == VoxelType::u8 || volume.type == VoxelType::i8;
  const size_t count = size_t(std::max<int64_t>(volume.voxel_count(), 0));
  if (eight_bit && params.bins <= 0) {
    // One bin per stored value from the lowest to the highest present; bin b
    // is centred on the data value of stored value lo + b.
    std::array<uint64_t, 256> all{};
    const int offset = volume.type == VoxelType::i8 ? 128 : 0;
    for (size_t i = 0; i < count; ++i)
      ++all[volume.type == VoxelType::u8 ? volume.voxels[i] : size_t(int(int8_t(volume.voxels[i])) + offset)];
    int lo = 0, hi = 255;
    while (lo < hi && all[size_t(lo)] == 0) ++lo;
    while (hi > lo && all[size_t(hi)] == 0) --hi;
    const double slope = volume.rescale_slope, intercept = volume.rescale_intercept;
    const double a = slope * (lo - offset) + intercept, b = slope * (hi - offset) + intercept;
    h.range = {std::min(a, b) - 0.5 * std::abs(slope), std::max(a, b) + 0.5 * std::abs(slope)};
    h.counts.assign(all.begin() + lo, all.begin() + hi + 1);
    if (slope < 0) std::reverse(h.counts.begin(), h.counts.end());
    return h;
  }
  const size_t bins = params.bins > 0 ? size_t(params.bins) : 1024;
  h.range = data_range(volume);
  h.counts.assign(bins, 0);
  const std::vector<float> values = data_values(volume);
  const double width = h.range.width();
  for (float v : values) {
    const double t = width > 0 ? (double(v) - h.range.min) / width : 0.0;
    const size_t b = size_t(std::clamp(t * double(bins), 0.0, double(bins - 1)));
    ++h.counts[b];
  }
  return h;
}

}  // namespace lamina
