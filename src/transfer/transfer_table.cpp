#include "lamina/transfer/transfer_table.h"

#include <algorithm>
#include <cmath>

namespace lamina {

namespace {

constexpr int kMinTableSize = 1024;
constexpr int kMaxTableSize = 16384;
// Table steps per narrowest feature (see transfer_table_size).
constexpr double kStepsPerFeature = 4.0;

bool is_eight_bit(const Volume& volume) { return volume.type == VoxelType::u8 || volume.type == VoxelType::i8; }

// For 8-bit data the table spans every representable stored value, so entry e
// is exactly the data value of stored value e (u8) or e - 128 (i8), in
// increasing data value (a negative rescale slope reverses the stored order).
ValueRange eight_bit_range(const Volume& volume) {
  const double lo = volume.type == VoxelType::u8 ? 0.0 : -128.0;
  const double a = volume.rescale_slope * lo + volume.rescale_intercept;
  const double b = volume.rescale_slope * (lo + 255.0) + volume.rescale_intercept;
  return {std::min(a, b), std::max(a, b)};
}

// The width of the narrowest feature of one list of points that overlaps
// `range`: the gap between consecutive points, narrowed by the segment's
// sharpness (its Hermite transition squeezes into about (1 - sharpness) of
// the gap). Equal x (a discontinuity) and sharpness > 0.99 (a step) are left
// out: no table size resolves a jump, linear filtering smears it over one step
// whatever the size.
template <typename Point>
double narrowest_feature(const std::vector<Point>& points, const ValueRange& range) {
  double narrowest = INFINITY;
  for (size_t i = 1; i < points.size(); i++) {
    const double gap = points[i].x - points[i - 1].x;
    const double sharpness = points[i - 1].sharpness;
    if (gap <= 0 || sharpness > 0.99) continue;
    if (points[i].x < range.min || points[i - 1].x > range.max) continue;
    narrowest = std::min(narrowest, gap * std::max(1.0 - sharpness, 0.05));
  }
  return narrowest;
}

}  // namespace

int transfer_table_size(const TransferFunction& tf, const Volume& volume) {
  // One entry per integer label value, read without filtering.
  if (tf.categorical) return int(std::max(data_range(volume).width(), 0.0)) + 1;
  if (is_eight_bit(volume)) return 256;
  // Piecewise-linear table, so a linear segment is reproduced exactly; the
  // error sits at the kinks, where the table rounds a corner over one step.
  // Four steps across the narrowest segment keep that rounding to a quarter
  // of the feature (the opacity peak of a tent of width w loses at most
  // ~1/8 of its height when the step is w / 4). 1024 entries are cheap and
  // match the usual 10-bit precision of GPU filtering; 16384 (256 KiB as
  // RGBA32F) bounds the texture for transfer functions with needle features.
  const ValueRange range = data_range(volume);
  const double feature = std::min(narrowest_feature(tf.colors, range), narrowest_feature(tf.opacities, range));
  if (!(range.width() > 0) || !std::isfinite(feature)) return kMinTableSize;
  const double steps = std::ceil(kStepsPerFeature * range.width() / feature) + 1.0;
  return int(std::clamp(steps, double(kMinTableSize), double(kMaxTableSize)));
}

TransferTable make_transfer_table(const TransferFunction& tf, const ValueRange& range, int size,
                                  double unit_distance) {
  TransferTable table;
  table.range = range;
  table.unit_distance = unit_distance;
  size = std::max(size, 1);
  table.entries.resize(size_t(size));
  const double step = size > 1 ? range.width() / double(size - 1) : 0.0;
  for (int e = 0; e < size; e++) {
    const double x = range.min + e * step;
    const glm::dvec3 rgb = color_at(tf, x);
    const double tau = extinction(opacity_at(tf, x), unit_distance);
    table.entries[size_t(e)] = glm::vec4(glm::vec3(rgb), float(tau));
  }
  return table;
}

TransferTable make_transfer_table(const TransferFunction& tf, const Volume& volume) {
  const ValueRange range = is_eight_bit(volume) && !tf.categorical ? eight_bit_range(volume) : data_range(volume);
  return make_transfer_table(tf, range, transfer_table_size(tf, volume), opacity_unit_distance(tf, volume));
}

OpacityPrefix make_opacity_prefix(const TransferTable& table) {
  OpacityPrefix prefix;
  prefix.range = table.range;
  prefix.nonzero_prefix.assign(table.entries.size() + 1, 0);
  for (size_t e = 0; e < table.entries.size(); e++) {
    prefix.nonzero_prefix[e + 1] = prefix.nonzero_prefix[e] + (table.entries[e].w > 0.0f ? 1 : 0);
  }
  return prefix;
}

bool is_transparent(const OpacityPrefix& prefix, double lo, double hi) {
  const int size = int(prefix.nonzero_prefix.size()) - 1;
  if (size <= 0) return true;
  if (std::isnan(lo) || std::isnan(hi)) return false;
  if (lo > hi) std::swap(lo, hi);
  // Linear filtering makes a(x) a blend of the two entries around x, so entry
  // e matters on (x_e-1, x_e+1): the entries touching [lo, hi] run from
  // floor(u(lo)) to ceil(u(hi)), u the fractional entry index, clamped to the
  // table as the texture's edge clamp does.
  const double width = prefix.range.width();
  auto index = [&](double x) { return width > 0 ? (x - prefix.range.min) / width * (size - 1) : 0.0; };
  const double first = std::clamp(std::floor(index(lo)), 0.0, double(size - 1));
  const double last = std::clamp(std::ceil(index(hi)), 0.0, double(size - 1));
  return prefix.nonzero_prefix[size_t(last) + 1] == prefix.nonzero_prefix[size_t(first)];
}

}  // namespace lamina
