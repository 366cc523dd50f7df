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

// The range a table for `volume` spans.
ValueRange table_range(const TransferFunction& tf, const Volume& volume) {
  return is_eight_bit(volume) && !tf.categorical ? eight_bit_range(volume) : data_range(volume);
}

// The table's value (rgb, tau) just below and just above x.
struct Limits {
  glm::vec4 below, above;
};
glm::vec4 table_value(const TransferFunction& tf, double x, double unit_distance) {
  return glm::vec4(glm::vec3(color_at(tf, x)), float(extinction(opacity_at(tf, x), unit_distance)));
}
Limits limits_at(const TransferFunction& tf, double x, double unit_distance) {
  return {table_value(tf, std::nextafter(x, -INFINITY), unit_distance),
          table_value(tf, std::nextafter(x, INFINITY), unit_distance)};
}

// The entries needed so that no table cell holds two jumps: two cells or
// more between neighbouring jumps.
double entries_between_jumps(const TransferFunction& tf, const ValueRange& range) {
  const std::vector<double> jumps = transfer_jumps(tf, range);
  double narrowest = INFINITY;
  for (size_t i = 1; i < jumps.size(); i++) narrowest = std::min(narrowest, jumps[i] - jumps[i - 1]);
  if (!std::isfinite(narrowest) || !(range.width() > 0)) return 0;
  return std::ceil(2.0 * range.width() / narrowest) + 1.0;
}

// The cells of a table with jumps (TableCell): each cell linear between its
// entries, then every jump put into the cell it falls in, or, on an entry,
// into the cells either side of it.
std::vector<TableCell> make_table_cells(const TransferFunction& tf, const TransferTable& table) {
  const std::vector<double> jumps = transfer_jumps(tf, table.range);
  const int size = table.size();
  if (jumps.empty() || size < 2 || !(table.range.width() > 0)) return {};
  std::vector<TableCell> cells(size_t(size - 1));
  for (size_t e = 0; e < cells.size(); e++) {
    cells[e].start = table.entries[e];
    cells[e].before = cells[e].after = cells[e].end = table.entries[e + 1];
  }
  const double scale = (size - 1) / table.range.width();
  for (const double x : jumps) {
    const double u = (x - table.range.min) * scale;
    const int e = std::clamp(int(std::floor(u)), 0, size - 1);
    const double f = u - e;
    const Limits limits = limits_at(tf, x, table.unit_distance);
    if (f > 0 && e < size - 1) {
      TableCell& cell = cells[size_t(e)];
      // Two jumps in one cell: the table is at its longest; the first is kept.
      if (cell.jump < 1) continue;
      cell.jump = float(f);
      cell.before = limits.below;
      cell.after = limits.above;
      continue;
    }
    // On entry e: the cell below ends at the lower limit, the one above
    // leaves the entry at the upper one.
    if (e > 0) {
      TableCell& below = cells[size_t(e - 1)];
      below.end = limits.below;
      if (below.jump == 1) below.before = limits.below;
    }
    if (e < size - 1 && cells[size_t(e)].jump == 1) {
      cells[size_t(e)].jump = 0;
      cells[size_t(e)].after = limits.above;
    }
  }
  return cells;
}

}  // namespace

std::vector<double> transfer_jumps(const TransferFunction& tf, const ValueRange& range) {
  std::vector<double> candidates;
  auto add = [&](const auto& points) {
    for (size_t i = 0; i < points.size(); i++) {
      candidates.push_back(points[i].x);
      if (i + 1 < points.size()) candidates.push_back(points[i].x + points[i].midpoint * (points[i + 1].x - points[i].x));
    }
  };
  if (tf.categorical) return {};
  add(tf.colors);
  add(tf.opacities);
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  std::vector<double> jumps;
  // A jump is a difference between the limits far beyond what one ulp of a
  // continuous segment's slope gives.
  constexpr double kJump = 1e-6;
  for (const double x : candidates) {
    if (x < range.min || x > range.max) continue;
    const glm::dvec3 below = color_at(tf, std::nextafter(x, -INFINITY));
    const glm::dvec3 above = color_at(tf, std::nextafter(x, INFINITY));
    const double a_below = opacity_at(tf, std::nextafter(x, -INFINITY));
    const double a_above = opacity_at(tf, std::nextafter(x, INFINITY));
    const glm::dvec3 d = glm::abs(above - below);
    if (std::max({d.x, d.y, d.z, std::abs(a_above - a_below)}) > kJump) jumps.push_back(x);
  }
  return jumps;
}

glm::vec4 table_entry(const TransferTable& table, double x) {
  const int n = table.size();
  if (n == 0) return glm::vec4(0.0f);
  const double width = table.range.width();
  // Entry e sits at range.min + e * width / (n - 1); clamped outside.
  const double u = width > 0 ? std::clamp((x - table.range.min) / width * (n - 1), 0.0, double(n - 1)) : 0.0;
  if (!table.has_jumps()) {
    const int e0 = std::min(int(u), n - 1);
    const int e1 = std::min(e0 + 1, n - 1);
    const float f = float(u - e0);
    return table.entries[size_t(e0)] * (1.0f - f) + table.entries[size_t(e1)] * f;
  }
  const int e = std::min(int(u), n - 2);
  const float f = float(u - e);
  const TableCell& cell = table.cells[size_t(e)];
  const float j = cell.jump;
  if (f < j || f <= 0) return glm::mix(cell.start, cell.before, j > 0 ? f / j : 0.0f);
  return glm::mix(cell.after, cell.end, j < 1 ? (f - j) / (1 - j) : 1.0f);
}

int transfer_table_size(const TransferFunction& tf, const Volume& volume) {
  // One entry per integer label value, read without filtering.
  if (tf.categorical) return int(std::max(data_range(volume).width(), 0.0)) + 1;
  const double for_jumps = entries_between_jumps(tf, table_range(tf, volume));
  auto with_jumps = [&](int size) { return int(std::clamp(for_jumps, double(size), double(kMaxTableSize))); };
  if (is_eight_bit(volume)) return with_jumps(256);
  // Piecewise-linear table, so a linear segment is reproduced exactly; the
  // error sits at the kinks, where the table rounds a corner over one step.
  // Four steps across the narrowest segment keep that rounding to a quarter
  // of the feature (the opacity peak of a tent of width w loses at most
  // ~1/8 of its height when the step is w / 4). 1024 entries are cheap and
  // match the usual 10-bit precision of GPU filtering; 16384 (256 KiB as
  // RGBA32F) bounds the texture for transfer functions with needle features.
  const ValueRange range = data_range(volume);
  const double feature = std::min(narrowest_feature(tf.colors, range), narrowest_feature(tf.opacities, range));
  if (!(range.width() > 0) || !std::isfinite(feature)) return with_jumps(kMinTableSize);
  const double steps = std::ceil(kStepsPerFeature * range.width() / feature) + 1.0;
  return with_jumps(int(std::clamp(steps, double(kMinTableSize), double(kMaxTableSize))));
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
    table.entries[size_t(e)] = table_value(tf, range.min + e * step, unit_distance);
  }
  table.cells = make_table_cells(tf, table);
  return table;
}

TransferTable make_transfer_table(const TransferFunction& tf, const Volume& volume) {
  return make_transfer_table(tf, table_range(tf, volume), transfer_table_size(tf, volume), opacity_unit_distance(tf, volume));
}

OpacityPrefix make_opacity_prefix(const TransferTable& table) {
  OpacityPrefix prefix;
  prefix.range = table.range;
  prefix.nonzero_prefix.assign(table.entries.size() + 1, 0);
  // With jumps, entry e also counts as visible where a cell beside it is
  // anywhere (so a query touching the cell sees it).
  auto visible = [&](size_t e) {
    if (table.entries[e].w > 0.0f) return true;
    auto cell_visible = [](const TableCell& c) { return c.start.w > 0 || c.before.w > 0 || c.after.w > 0 || c.end.w > 0; };
    return table.has_jumps() && ((e > 0 && cell_visible(table.cells[e - 1])) ||
                                 (e < table.cells.size() && cell_visible(table.cells[e])));
  };
  for (size_t e = 0; e < table.entries.size(); e++) {
    prefix.nonzero_prefix[e + 1] = prefix.nonzero_prefix[e] + (visible(e) ? 1 : 0);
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
