#include "lamina/volume/histogram.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "lamina/volume/chunked_volume.h"

namespace lamina {

namespace {

// Counts of the samples of one volume or of its chunked regions in turn:
// 8-bit data by stored value, the rest in `bins` bins over the whole's data range.
struct HistogramCounts {
  bool eight_bit = false;
  std::array<uint64_t, 256> all{};
  ValueRange range;
  std::vector<uint64_t> counts;

  void add(const Volume& volume) {
    const size_t count = size_t(std::max<int64_t>(volume.voxel_count(), 0));
    if (eight_bit) {
      const int offset = volume.type == VoxelType::i8 ? 128 : 0;
      for (size_t i = 0; i < count; ++i)
        ++all[volume.type == VoxelType::u8 ? volume.voxels[i] : size_t(int(int8_t(volume.voxels[i])) + offset)];
      return;
    }
    const std::vector<float> values = data_values(volume);
    const double width = range.width(), bins = double(counts.size());
    for (float v : values) {
      const double t = width > 0 ? (double(v) - range.min) / width : 0.0;
      ++counts[size_t(std::clamp(t * bins, 0.0, bins - 1))];
    }
  }
};

}  // namespace

Histogram make_histogram(const Volume& volume, const HistogramParams& params) {
  HistogramCounts c;
  c.eight_bit = (volume.type == VoxelType::u8 || volume.type == VoxelType::i8) && params.bins <= 0;
  c.range = data_range(volume);
  c.counts.assign(params.bins > 0 ? size_t(params.bins) : 1024, 0);
  if (volume.chunks && volume.voxels.empty())
    for_each_chunk_block(*volume.chunks, chunk_block_bytes(volume.chunks->cache_capacity()),
                         [&](const Volume& block, const glm::ivec3&) { c.add(block); });
  else
    c.add(volume);
  Histogram h;
  if (!c.eight_bit) {
    h.range = c.range;
    h.counts = std::move(c.counts);
    return h;
  }
  // One bin per stored value from the lowest to the highest present; bin b
  // is centred on the data value of stored value lo + b.
  const int offset = volume.type == VoxelType::i8 ? 128 : 0;
  int lo = 0, hi = 255;
  while (lo < hi && c.all[size_t(lo)] == 0) ++lo;
  while (hi > lo && c.all[size_t(hi)] == 0) --hi;
  const double slope = volume.rescale_slope, intercept = volume.rescale_intercept;
  const double a = slope * (lo - offset) + intercept, b = slope * (hi - offset) + intercept;
  h.range = {std::min(a, b) - 0.5 * std::abs(slope), std::max(a, b) + 0.5 * std::abs(slope)};
  h.counts.assign(c.all.begin() + lo, c.all.begin() + hi + 1);
  if (slope < 0) std::reverse(h.counts.begin(), h.counts.end());
  return h;
}

}  // namespace lamina
