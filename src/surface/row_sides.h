// Which side of the isovalue each sample is on, row by row, and the cut edges
// and cut cells found from those sides eight at a time in 64-bit words (one
// byte per sample or cell), so the per-cell work is paid only where the
// surface is. Internal to surface/isosurface.cpp.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include "lamina/surface/edge_vertices.h"

namespace lamina::isosurface_detail {

// ---- Bytes eight at a time -------------------------------------------------------------------

constexpr uint64_t kLowBits = 0x0101010101010101ull;
constexpr uint64_t kLow7Bits = 0x7f7f7f7f7f7f7f7full;
constexpr uint64_t kHighBits = 0x8080808080808080ull;

inline uint64_t word_at(const uint8_t* p) {
  uint64_t w;
  std::memcpy(&w, p, 8);
  return w;
}

// The words below hold one byte per column, column i in byte i - start (little endian).
static_assert(std::endian::native == std::endian::little, "the byte scans assume little-endian words");

// Calls visit(i) for every column i in [begin, end) whose byte of mask(start)
// (the word of columns start..start+7) is nonzero, in increasing order; mask
// returns a word with only the high bit or only the low bit of a byte set.
template <typename Mask, typename Visit>
void for_each_marked(int64_t begin, int64_t end, Mask mask, Visit visit) {
  for (int64_t start = begin; start < end; start += 8) {
    uint64_t m = mask(start);
    if (end - start < 8) m &= (uint64_t(1) << (8 * (end - start))) - 1;
    while (m) {
      visit(start + (std::countr_zero(m) >> 3));
      m &= m - 1;
    }
  }
}

// The number of marked columns in [begin, end); mask marks the low bit of a byte.
template <typename Mask>
uint32_t count_marked(int64_t begin, int64_t end, Mask mask) {
  uint32_t count = 0;
  for (int64_t start = begin; start < end; start += 8) {
    uint64_t m = mask(start);
    if (end - start < 8) m &= (uint64_t(1) << (8 * (end - start))) - 1;
    // The marks' byte sum, gathered in the top byte by a multiply (no popcount instruction needed).
    count += uint32_t((m * kLowBits) >> 56);
  }
  return count;
}

// ---- Sides of sample rows --------------------------------------------------------------------

// One row's sides: pair[i] = inside(i) | inside(i + 1) << 1 (the last sample
// paired with itself), so a cell's corner pattern is four byte loads and
// eight cells' patterns are four word loads. Followed by kRowPadding zero
// bytes, so words may be read past the row's end.
constexpr int kRowPadding = 16;
struct row_sides {
  const uint8_t* pair = nullptr;
  size_t base = 0;  // the row's first sample
  // The first and last x-edge the surface cuts (first > last: none), so that
  // a cell row only visits the cells between its rows' cuts (flying edges' trimming).
  int first_cut = 0, last_cut = -1;
  bool uniform() const { return first_cut > last_cut; }
  uint8_t uniform_pair() const { return pair[0]; }  // of a uniform row: 0 (outside) or 3 (inside)
};

// The row's pair bytes (see row_sides) from its samples, given inside(sample);
// returns whether any x-edge of the row is cut.
template <typename T, typename Inside>
bool pair_sides(const uint8_t* __restrict data, int nx, uint8_t* __restrict pair, Inside inside) {
  uint8_t cut = 0;
  for (int i = 0; i + 1 < nx; ++i) {
    const uint8_t a = inside(load<T>(data, size_t(i))), b = inside(load<T>(data, size_t(i) + 1));
    pair[i] = uint8_t(a | b << 1);
    cut |= a ^ b;
  }
  pair[nx - 1] = uint8_t(inside(load<T>(data, size_t(nx) - 1)) * 3);
  return cut != 0;
}

// The same sixteen samples at a time (GCC's vector extensions: the
// compiler's own loop vectorizer does not see through the pairing).
template <typename T, bool Above>
bool pair_sides_by_sixteen(const uint8_t* __restrict data, int nx, uint8_t* __restrict pair, T threshold) {
  typedef uint8_t bytes16 __attribute__((vector_size(16)));
  typedef T values16 __attribute__((vector_size(16 * sizeof(T))));
  auto inside = [threshold](T v) { return uint8_t(Above ? v >= threshold : v <= threshold); };
  if (nx < 17) return pair_sides<T>(data, nx, pair, inside);
  auto sides = [threshold](const values16& v) {
    return __builtin_convertvector(Above ? v >= threshold : v <= threshold, bytes16) & 1;
  };
  bytes16 cut{};
  // Blocks of sixteen pairs read seventeen samples; the last block starts at
  // nx - 17 (overlapping its predecessor, which writes the same bytes).
  for (int i = 0;; i = std::min(i + 16, nx - 17)) {
    values16 a, b;
    std::memcpy(&a, data + size_t(i) * sizeof(T), sizeof(a));
    std::memcpy(&b, data + size_t(i + 1) * sizeof(T), sizeof(b));
    const bytes16 ia = sides(a), ib = sides(b);
    const bytes16 p = ia | ib << 1;
    std::memcpy(pair + i, &p, 16);
    cut |= ia ^ ib;
    if (i == nx - 17) break;
  }
  pair[nx - 1] = uint8_t(inside(load<T>(data, size_t(nx) - 1)) * 3);
  uint64_t halves[2];
  std::memcpy(halves, &cut, 16);
  return (halves[0] | halves[1]) != 0;
}

// Inside: sign * (s - iso) >= 0. Samples compare with a threshold in their
// own type that decides the same: for integers the isovalue rounded (s >=
// ceil(iso), or s <= floor(iso) for a negative slope), for floats the float
// next to it on the inside's side; so the compares run sixteen at a time.
template <typename T>
bool classify_samples(const shifted_field<T>& f, size_t base, int nx, uint8_t* pair, uint8_t* side) {
  const uint8_t* data = f.data + base * sizeof(T);
  T t;
  if constexpr (std::is_integral_v<T>) {
    const double lo = double(std::numeric_limits<T>::min()), hi = double(std::numeric_limits<T>::max());
    const double c = f.sign > 0 ? std::ceil(f.iso_stored) : std::floor(f.iso_stored);
    if (f.sign > 0 ? c > hi : c < lo) {
      std::fill(pair, pair + nx, uint8_t(0));
      return false;
    }
    t = T(f.sign > 0 ? std::max(c, lo) : std::min(c, hi));
  } else {
    // The float nearest the isovalue on the inside's side: v >= t (or v <= t)
    // exactly where double(v) >= iso (or <=).
    t = T(f.iso_stored);
    if (f.sign > 0 && double(t) < f.iso_stored) t = std::nextafter(t, std::numeric_limits<T>::infinity());
    if (f.sign < 0 && double(t) > f.iso_stored) t = std::nextafter(t, -std::numeric_limits<T>::infinity());
  }
  if constexpr (std::is_same_v<T, uint8_t>) {
    return f.sign > 0 ? pair_sides_by_sixteen<T, true>(data, nx, pair, t)
                      : pair_sides_by_sixteen<T, false>(data, nx, pair, t);
  } else {
    // Wider samples: their sides as bytes first (a plain compare loop, which
    // the compiler vectorizes), then the bytes' pairs.
    if (f.sign > 0)
      for (int i = 0; i < nx; ++i) side[i] = uint8_t(load<T>(data, size_t(i)) >= t);
    else
      for (int i = 0; i < nx; ++i) side[i] = uint8_t(load<T>(data, size_t(i)) <= t);
    return pair_sides_by_sixteen<uint8_t, true>(side, nx, pair, 1);
  }
}

// The rows of one z layer, classified on first use.
template <typename T>
class layer_sides {
 public:
  layer_sides(const shifted_field<T>& f)
      : field_(f),
        stride_(size_t(f.dims.x) + kRowPadding),
        pairs_(new uint8_t[stride_ * size_t(f.dims.y)]),
        side_(new uint8_t[stride_]),
        rows_(size_t(f.dims.y)),
        ready_(size_t(f.dims.y), 0) {}

  void start_layer(int64_t k) {
    k_ = k;
    std::fill(ready_.begin(), ready_.end(), uint8_t(0));
  }

  const row_sides& row(int64_t j) {
    row_sides& r = rows_[size_t(j)];
    if (!ready_[size_t(j)]) {
      classify(j, r);
      ready_[size_t(j)] = 1;
    }
    return r;
  }

 private:
  void classify(int64_t j, row_sides& r) {
    const int nx = field_.dims.x;
    uint8_t* pair = pairs_.get() + stride_ * size_t(j);
    std::fill(pair + nx, pair + nx + kRowPadding, uint8_t(0));
    r.pair = pair;
    r.base = size_t(nx) * (size_t(j) + size_t(field_.dims.y) * size_t(k_));
    r.first_cut = nx;
    r.last_cut = -1;
    if (!classify_samples(field_, r.base, nx, pair, side_.get())) return;
    // The first and last cut x-edge (the padding's zeros cut nothing).
    auto cuts = [&](int64_t start) {
      const uint64_t w = word_at(pair + start);
      return (w ^ w >> 1) & kLowBits;
    };
    for (int64_t start = 0; start < nx; start += 8)
      if (const uint64_t m = cuts(start)) {
        r.first_cut = int(start + (std::countr_zero(m) >> 3));
        break;
      }
    for (int64_t start = (int64_t(nx) - 1) / 8 * 8; start >= 0; start -= 8)
      if (const uint64_t m = cuts(start)) {
        r.last_cut = int(start + ((63 - std::countl_zero(m)) >> 3));
        break;
      }
  }

  const shifted_field<T>& field_;
  size_t stride_;
  std::unique_ptr<uint8_t[]> pairs_;  // ny rows of stride_ bytes: nx pair bytes, then zero padding
  std::unique_ptr<uint8_t[]> side_;   // one row's sides (samples wider than a byte)
  std::vector<row_sides> rows_;
  std::vector<uint8_t> ready_;
  int64_t k_ = -1;
};

// The four sample rows around a cell row: rows[y][z] is row (j + y, k + z).
struct cell_rows {
  const row_sides* rows[2][2];

  // Eight cells' corner patterns from column `start`: byte c of the word is
  // cell start + c's pattern, bit c = x | y << 1 | z << 2 (the pair bytes use
  // two bits each, so the shifts stay inside their bytes).
  uint64_t patterns(int64_t start) const {
    return word_at(rows[0][0]->pair + start) | word_at(rows[1][0]->pair + start) << 2 |
           word_at(rows[0][1]->pair + start) << 4 | word_at(rows[1][1]->pair + start) << 6;
  }
  // The high bit of each byte whose pattern is neither 0 nor 0xff: a byte is
  // uniform when each bit equals the next (b ^ b >> 1 has no bit below 7 set).
  static uint64_t cut_cells(uint64_t patterns) {
    const uint64_t x = (patterns ^ patterns >> 1) & kLow7Bits;
    return ((x + kLow7Bits) | x) & kHighBits;
  }

  // The cells [begin, end) that can be cut: outside the span of the rows'
  // x-cuts every cell has the pattern of the span's end cells, so those runs
  // are skipped whole when that pattern is all inside or all outside.
  std::pair<int64_t, int64_t> span(int nx) const {
    int first = nx, last = -1;
    for (int y = 0; y < 2; ++y)
      for (int z = 0; z < 2; ++z) {
        first = std::min(first, rows[y][z]->first_cut);
        last = std::max(last, rows[y][z]->last_cut);
      }
    auto uniform = [&](int64_t i) { return cut_cells(patterns(i)) & 0x80 ? false : true; };
    if (last < 0) return uniform(0) ? std::pair<int64_t, int64_t>{0, 0} : std::pair<int64_t, int64_t>{0, nx - 1};
    const int64_t begin = uniform(0) ? first : 0;
    const int64_t end = uniform(nx - 2) ? last + 1 : nx - 1;
    return {begin, end};
  }

  // Calls visit(i, pattern) for every cut cell of the row, in increasing i.
  template <typename Visit>
  void for_each_cut_cell(int nx, Visit visit) const {
    const auto [begin, end] = span(nx);
    for (int64_t start = begin; start < end; start += 8) {
      const uint64_t p = patterns(start);
      uint64_t m = cut_cells(p);
      if (end - start < 8) m &= (uint64_t(1) << (8 * (end - start))) - 1;
      while (m) {
        const int byte = std::countr_zero(m) >> 3;
        visit(start + byte, uint8_t(p >> (8 * byte)));
        m &= m - 1;
      }
    }
  }
};

}  // namespace lamina::isosurface_detail
