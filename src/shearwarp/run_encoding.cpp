#include "lamina/shearwarp/run_encoding.h"

#include <algorithm>
#include <cmath>

#include "lamina/common/parallel.h"
#include "lamina/shearwarp/voxel_access.h"

namespace lamina {

namespace {

constexpr int B = kEncodingBrick;

// The cell range [lo, hi) of brick index b along an axis of `cells` cells.
int brick_cell_lo(int b) { return b * B; }
int brick_cell_hi(int b, int cells) { return std::min((b + 1) * B, cells); }

// The data value range of a cell's eight corners (stored values through the rescale).
template <typename T>
ValueRange cell_corner_range(const T* v, size_t base, size_t dx, size_t dy, size_t dz, double slope, double intercept) {
  const size_t offsets[8] = {0, dx, dy, dx + dy, dz, dz + dx, dz + dy, dz + dy + dx};
  double lo = double(v[base]), hi = lo;
  for (size_t o : offsets) {
    const double s = double(v[base + o]);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  const double a = slope * lo + intercept, b = slope * hi + intercept;
  return {std::min(a, b), std::max(a, b)};
}

// Whether every value of [lo, hi] reads a non-zero opacity from the table
// (linear filtering: the entries touching the range are all non-zero).
bool is_full(const OpacityPrefix& prefix, double lo, double hi) {
  const int size = int(prefix.nonzero_prefix.size()) - 1;
  if (size <= 0) return false;
  const double width = prefix.range.width();
  auto index = [&](double x) { return width > 0 ? (x - prefix.range.min) / width * (size - 1) : 0.0; };
  const double first = std::clamp(std::floor(index(lo)), 0.0, double(size - 1));
  const double last = std::clamp(std::ceil(index(hi)), 0.0, double(size - 1));
  return prefix.nonzero_prefix[size_t(last) + 1] - prefix.nonzero_prefix[size_t(first)] == uint32_t(last - first + 1);
}

}  // namespace

AxisFrame axis_frame(int principal_axis) {
  switch (principal_axis) {
    case 0: return {1, 2, 0};
    case 1: return {0, 2, 1};
    default: return {0, 1, 2};
  }
}

void RunEncoding::reset(std::shared_ptr<const Volume> volume, int threads) {
  (void)threads;
  volume_ = std::move(volume);
  cells_ = glm::max(volume_->dims - 1, glm::ivec3(1));
  grid_ = make_brick_grid(volume_->dims, volume_->spacing, B);
  // lamina's brick ranges hold each brick's voxels and one more on every side:
  // every voxel of the cells [16 b, 16 b + 16).
  ranges_ = brick_ranges(grid_, data_values(*volume_));
  classes_.assign(size_t(grid_.count()), BrickClass::transparent);
  masks_.assign(size_t(grid_.count()), {});
  nonzero_.clear();
  for (auto& d : dirty_) d.assign(size_t(grid_.count()), 1);
  for (auto& a : axes_) a = AxisRuns{};
}

void RunEncoding::classify_brick(int64_t brick, const OpacityPrefix& prefix) {
  const BrickRange r = ranges_[size_t(brick)];
  std::vector<uint16_t>& mask = masks_[size_t(brick)];
  if (is_transparent(prefix, r.lo, r.hi)) {
    classes_[size_t(brick)] = BrickClass::transparent;
    mask = {};
    return;
  }
  if (is_full(prefix, r.lo, r.hi)) {
    classes_[size_t(brick)] = BrickClass::full;
    mask = {};
    return;
  }
  classes_[size_t(brick)] = BrickClass::mixed;
  mask.assign(B * B, 0);
  const int bi = int(brick % grid_.bricks.x), bj = int(brick / grid_.bricks.x % grid_.bricks.y),
            bk = int(brick / (int64_t(grid_.bricks.x) * grid_.bricks.y));
  const Volume& v = *volume_;
  const glm::ivec3 d = v.dims;
  const size_t dx = d.x > 1 ? 1 : 0, dy = d.y > 1 ? size_t(d.x) : 0, dz = d.z > 1 ? size_t(d.x) * d.y : 0;
  visit_voxels(v, [&](const auto* values) {
    for (int k = brick_cell_lo(bk); k < brick_cell_hi(bk, cells_.z); ++k)
      for (int j = brick_cell_lo(bj); j < brick_cell_hi(bj, cells_.y); ++j) {
        uint16_t row = 0;
        for (int i = brick_cell_lo(bi); i < brick_cell_hi(bi, cells_.x); ++i) {
          const ValueRange c = cell_corner_range(values, v.index(i, j, k), dx, dy, dz, v.rescale_slope,
                                                 v.rescale_intercept);
          if (!is_transparent(prefix, c.min, c.max)) row = uint16_t(row | (1u << (i - bi * B)));
        }
        mask[size_t((j - bj * B) + B * (k - bk * B))] = row;
      }
  });
}

int64_t RunEncoding::classify(const TransferTable& table, const OpacityPrefix& prefix, int threads) {
  // The entries whose opacity turned between zero and non-zero; with another
  // table range or size every brick is re-classified.
  std::vector<uint8_t> nonzero(table.entries.size());
  for (size_t e = 0; e < nonzero.size(); ++e) nonzero[e] = table.entries[e].w > 0.0f;
  const bool comparable = nonzero.size() == nonzero_.size() && table.range.min == table_range_.min &&
                          table.range.max == table_range_.max;
  std::vector<uint32_t> changed_prefix(nonzero.size() + 1, 0);
  for (size_t e = 0; e < nonzero.size(); ++e)
    changed_prefix[e + 1] = changed_prefix[e] + (comparable && nonzero[e] != nonzero_[e] ? 1 : 0);
  const int size = int(nonzero.size());
  const double width = table.range.width();
  auto changed = [&](const BrickRange& r) {
    if (!comparable) return true;
    if (size <= 0) return false;
    auto index = [&](double x) { return width > 0 ? (x - table.range.min) / width * (size - 1) : 0.0; };
    const double first = std::clamp(std::floor(index(r.lo)), 0.0, double(size - 1));
    const double last = std::clamp(std::ceil(index(r.hi)), 0.0, double(size - 1));
    return changed_prefix[size_t(last) + 1] != changed_prefix[size_t(first)];
  };
  std::vector<int64_t> todo;
  for (int64_t b = 0; b < grid_.count(); ++b)
    if (changed(ranges_[size_t(b)])) todo.push_back(b);
  parallel_for(0, int64_t(todo.size()), [&](int64_t t) { classify_brick(todo[size_t(t)], prefix); }, threads);
  for (int64_t b : todo)
    for (auto& d : dirty_) d[size_t(b)] = 1;
  nonzero_ = std::move(nonzero);
  table_range_ = table.range;
  return int64_t(todo.size());
}

bool RunEncoding::cell_visible(int i, int j, int k) const {
  const int64_t b = grid_.index(i / B, j / B, k / B);
  switch (classes_[size_t(b)]) {
    case BrickClass::transparent: return false;
    case BrickClass::full: return true;
    case BrickClass::mixed: break;
  }
  return (masks_[size_t(b)][size_t(j % B + B * (k % B))] >> (i % B)) & 1u;
}

void RunEncoding::build_axis(int axis, int threads) {
  const AxisFrame f = axis_frame(axis);
  const int nu = cells_[f.u], nv = cells_[f.v], nw = cells_[f.w];
  AxisRuns& out = axes_[axis];
  std::vector<uint8_t>& dirty = dirty_[axis];
  const bool incremental = out.built;
  // Scanline (v, w) runs through bricks (., v / 16, w / 16) along u: it is
  // rebuilt when one of them was re-classified, else its runs are kept.
  auto brick_at = [&](int bu, int bv, int bw) {
    glm::ivec3 b;
    b[f.u] = bu;
    b[f.v] = bv;
    b[f.w] = bw;
    return grid_.index(b.x, b.y, b.z);
  };
  const int bricks_u = (nu + B - 1) / B;
  std::vector<std::vector<uint16_t>> layers(static_cast<size_t>(nw));
  std::vector<std::vector<uint32_t>> counts(static_cast<size_t>(nw));
  parallel_for(
      0, nw,
      [&](int64_t w64) {
        const int w = int(w64);
        std::vector<uint16_t>& runs = layers[size_t(w)];
        std::vector<uint32_t>& count = counts[size_t(w)];
        count.assign(size_t(nv), 0);
        for (int v = 0; v < nv; ++v) {
          const size_t before = runs.size();
          bool stale = !incremental;
          for (int bu = 0; bu < bricks_u && !stale; ++bu) stale = dirty[size_t(brick_at(bu, v / B, w / B))];
          if (!stale) {
            const size_t s = size_t(v) + size_t(nv) * size_t(w);
            runs.insert(runs.end(), out.runs.begin() + 2 * ptrdiff_t(out.offsets[s]),
                        out.runs.begin() + 2 * ptrdiff_t(out.offsets[s + 1]));
          } else {
            int open = -1;  // first cell of the run being read, -1: none
            auto close = [&](int last) {
              if (open < 0) return;
              runs.push_back(uint16_t(open));
              runs.push_back(uint16_t(last));
              open = -1;
            };
            for (int bu = 0; bu < bricks_u; ++bu) {
              const int lo = bu * B, hi = std::min(lo + B, nu);
              const int64_t b = brick_at(bu, v / B, w / B);
              const BrickClass c = classes_[size_t(b)];
              if (c == BrickClass::transparent) {
                close(lo - 1);
              } else if (c == BrickClass::full) {
                if (open < 0) open = lo;
              } else {
                for (int u = lo; u < hi; ++u) {
                  glm::ivec3 cell;
                  cell[f.u] = u;
                  cell[f.v] = v;
                  cell[f.w] = w;
                  const bool on = (masks_[size_t(b)][size_t(cell.y % B + B * (cell.z % B))] >> (cell.x % B)) & 1u;
                  if (on && open < 0) open = u;
                  if (!on) close(u - 1);
                }
              }
            }
            close(nu - 1);
          }
          count[size_t(v)] = uint32_t((runs.size() - before) / 2);
        }
      },
      threads);
  // Concatenate the layers in order.
  AxisRuns built;
  built.built = true;
  built.offsets.assign(size_t(nv) * size_t(nw) + 1, 0);
  size_t total = 0;
  for (int w = 0; w < nw; ++w) total += layers[size_t(w)].size();
  built.runs.reserve(total);
  size_t s = 0;
  for (int w = 0; w < nw; ++w) {
    for (int v = 0; v < nv; ++v, ++s) built.offsets[s + 1] = built.offsets[s] + counts[size_t(w)][size_t(v)];
    built.runs.insert(built.runs.end(), layers[size_t(w)].begin(), layers[size_t(w)].end());
  }
  out = std::move(built);
  std::fill(dirty.begin(), dirty.end(), 0);
}

const AxisRuns& RunEncoding::axis(int axis, int threads) {
  AxisRuns& a = axes_[axis];
  if (!a.built || std::find(dirty_[axis].begin(), dirty_[axis].end(), 1) != dirty_[axis].end())
    build_axis(axis, threads);
  return a;
}

int RunEncoding::axes_built() const {
  return int(axes_[0].built) + int(axes_[1].built) + int(axes_[2].built);
}

int64_t RunEncoding::bytes() const {
  int64_t bytes = int64_t(classes_.size()) * int64_t(sizeof(BrickClass) + sizeof(std::vector<uint16_t>)) +
                  int64_t(nonzero_.size()) + 3 * int64_t(classes_.size());
  for (const auto& m : masks_) bytes += int64_t(m.size() * sizeof(uint16_t));
  for (const AxisRuns& a : axes_)
    bytes += int64_t(a.offsets.size() * sizeof(uint32_t) + a.runs.size() * sizeof(uint16_t));
  return bytes;
}

}  // namespace lamina
