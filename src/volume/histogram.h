// Histogram of a volume's data values.
#pragma once

#include <cstdint>
#include <vector>

#include "lamina/volume/volume.h"

namespace lamina {

struct Histogram {
  ValueRange range;               // data values covered; bin b is [min + b w, min + (b + 1) w)
  std::vector<uint64_t> counts;   // the last bin includes range.max
  double bin_width() const { return counts.empty() ? 0 : range.width() / double(counts.size()); }
  double bin_center(size_t b) const { return range.min + (double(b) + 0.5) * bin_width(); }
};

struct HistogramParams {
  // 0: one bin per stored value for 8-bit data, else 1024 bins.
  int bins = 0;
};
Histogram make_histogram(const Volume& volume, const HistogramParams& params = {});

}  // namespace lamina
