// Extraction in flying-edges-style passes over slabs of z layers (threads
// take whole slabs; every array is sized before it is written, so the bytes
// do not depend on the threads):
//   1. count: per sample row, the cut x-, y- and z-edges that start on it;
//      per cell row, the triangles and extra vertices of its cells;
//   2. prefix sums give each row its first vertex and first triangle;
//   3. write: each row writes its vertices and each cell row its triangles,
//      naming an edge's vertex by its row's first vertex plus its rank in the row.
// A first pass takes every row's value range (once for all isovalues); the
// passes of an isovalue skip rows whose range holds no crossing. A row's
// sides are classified once per slab and pass, and its cut edges and cut
// cells are found eight at a time in 64-bit words (one byte per sample or
// cell), so the per-cell work is paid only where the surface is.
#include "lamina/surface/isosurface.h"

#include <sys/mman.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <limits>
#include <memory>
#include <numeric>
#include <type_traits>
#include <utility>

#include "lamina/common/error.h"
#include "lamina/common/parallel.h"
#include "lamina/surface/cell_topology.h"

namespace lamina {

namespace {

// A sample equal to the isovalue is inside, as if raised by an infinitesimal:
// its shifted value becomes this tiny positive number, so every decider sees
// the perturbed field.
constexpr double kRaisedZero = 1e-200;

// Layers per slab: a slab classifies its rows once per pass, except its last
// layer's, which the next slab classifies again. Eight keeps that overhead at
// an eighth while leaving enough slabs for the threads to balance.
constexpr int64_t kSlabLayers = 8;

template <typename T>
T load(const uint8_t* data, size_t index) {
  T value;
  std::memcpy(&value, data + index * sizeof(T), sizeof(T));
  return value;
}

// ---- Bytes eight at a time -------------------------------------------------------------------

constexpr uint64_t kLowBits = 0x0101010101010101ull;
constexpr uint64_t kLow7Bits = 0x7f7f7f7f7f7f7f7full;
constexpr uint64_t kHighBits = 0x8080808080808080ull;

uint64_t word_at(const uint8_t* p) {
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

// ---- The field, its placement and its vertices -----------------------------------------------

// The volume seen through one isovalue: f = sign * (stored - stored isovalue),
// >= 0 inside, with sign = sign(rescale slope) so that inside means data >= isovalue.
template <typename T>
struct shifted_field {
  const uint8_t* data = nullptr;
  glm::ivec3 dims{0};
  double iso_stored = 0;
  double sign = 1;

  double at(size_t index) const {
    const double f = sign * (double(load<T>(data, index)) - iso_stored);
    return f == 0 ? kRaisedZero : f;
  }
  double stored(size_t index) const { return double(load<T>(data, index)); }
};

// Where the volume sits in the world, and how its gradient is taken.
struct placement {
  glm::dvec3 centre_of_first{0.0};  // world position of sample (0, 0, 0): origin + direction (spacing / 2)
  glm::dmat3 to_world{1.0};         // direction * diag(spacing): sample steps to world
  glm::dvec3 gradient_scale{0.5};   // slope / (2 spacing): central differences to data units per length
  glm::dmat3 direction{1.0};
  double gradient_floor = 0;
};

// m v, written out so that it inlines in the per-vertex code.
[[gnu::always_inline]] inline glm::dvec3 apply(const glm::dmat3& m, const glm::dvec3& v) {
  return {m[0][0] * v.x + m[1][0] * v.y + m[2][0] * v.z, m[0][1] * v.x + m[1][1] * v.y + m[2][1] * v.z,
          m[0][2] * v.x + m[1][2] * v.y + m[2][2] * v.z};
}

struct surface_vertex {
  glm::dvec3 position;
  glm::dvec3 normal;
};

// The central differences of the stored values at sample `at` = (i, j, k)
// (SPEC 3: neighbours clamped at the volume's faces; the divisor 2 h and the
// slope are applied by the caller).
template <typename T>
[[gnu::always_inline]] inline glm::dvec3 stored_differences(const shifted_field<T>& f, size_t at, glm::i64vec3 p) {
  const size_t sy = size_t(f.dims.x), sz = size_t(f.dims.x) * size_t(f.dims.y);
  const size_t dx0 = p.x > 0 ? 1 : 0, dx1 = p.x + 1 < f.dims.x ? 1 : 0;
  const size_t dy0 = p.y > 0 ? sy : 0, dy1 = p.y + 1 < f.dims.y ? sy : 0;
  const size_t dz0 = p.z > 0 ? sz : 0, dz1 = p.z + 1 < f.dims.z ? sz : 0;
  return {f.stored(at + dx1) - f.stored(at - dx0), f.stored(at + dy1) - f.stored(at - dy0),
          f.stored(at + dz1) - f.stored(at - dz0)};
}

// The vertex on the edge from sample p (index `at`) to its neighbour along
// Axis, with shifted values f0 at p and f1 at the neighbour (opposite sides).
// The normal is the data-value gradient interpolated along the edge.
template <int Axis, typename T>
[[gnu::always_inline]] inline surface_vertex edge_vertex(const shifted_field<T>& f, const placement& place,
                                                         glm::i64vec3 p, size_t at, double f0, double f1) {
  const double t = std::clamp(f0 / (f0 - f1), kEdgeMargin, 1 - kEdgeMargin);
  glm::dvec3 local(p);
  local[Axis] += t;
  surface_vertex v;
  v.position = place.centre_of_first + apply(place.to_world, local);
  glm::i64vec3 q = p;
  q[Axis] += 1;
  const size_t step = Axis == 0 ? 1 : Axis == 1 ? size_t(f.dims.x) : size_t(f.dims.x) * size_t(f.dims.y);
  const glm::dvec3 g =
      place.gradient_scale * ((1 - t) * stored_differences(f, at, p) + t * stored_differences(f, at + step, q));
  const double length = glm::length(g);
  if (length > place.gradient_floor) {
    v.normal = apply(place.direction, -g / length);
  } else {
    // No gradient: the normal leaves the inside sample along the edge.
    glm::dvec3 along(0.0);
    along[Axis] = f0 >= 0 ? 1 : -1;
    v.normal = apply(place.direction, along);
  }
  return v;
}

template <typename T>
surface_vertex edge_vertex(const shifted_field<T>& f, const placement& place, glm::i64vec3 p, int axis, double f0,
                           double f1) {
  const size_t at = size_t(p.x) + size_t(f.dims.x) * (size_t(p.y) + size_t(f.dims.y) * size_t(p.z));
  if (axis == 0) return edge_vertex<0>(f, place, p, at, f0, f1);
  if (axis == 1) return edge_vertex<1>(f, place, p, at, f0, f1);
  return edge_vertex<2>(f, place, p, at, f0, f1);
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

// The triangulations of the 256 corner patterns with no ambiguous face
// decided and no interior join, and whether the deciders can change them.
struct pattern_table {
  std::array<cell_triangulation, 256> plain;
  std::array<bool, 256> decided;
  std::array<uint16_t, 256> cut_edges;  // bit e: edge e is cut
};

const pattern_table& patterns() {
  static const pattern_table table = [] {
    pattern_table t;
    for (int p = 0; p < 256; ++p) {
      cell_config config;
      config.inside = uint8_t(p);
      t.plain[size_t(p)] = build_cell_triangulation(config);
      t.decided[size_t(p)] = ambiguous_faces(uint8_t(p)) != 0 || t.plain[size_t(p)].needs_interior;
      t.cut_edges[size_t(p)] = 0;
      for (int e = 0; e < kCellEdges; ++e)
        if (((p >> kEdgeCorners[e][0]) ^ (p >> kEdgeCorners[e][1])) & 1) t.cut_edges[size_t(p)] |= uint16_t(1 << e);
    }
    return t;
  }();
  return table;
}

// ---- Counts ----------------------------------------------------------------------------------

// Counts of one isovalue's surface, then its first vertex and triangle per row.
struct surface_counts {
  // Per sample row r = j + ny k: cut edges starting on it along x, y, z.
  std::vector<uint32_t> cut_x, cut_y, cut_z;
  // Per cell row (same index r): triangles and extra vertices.
  std::vector<uint32_t> triangles, extras;
  std::vector<uint64_t> first_vertex, first_extra, first_triangle;
  uint64_t vertex_count = 0, triangle_count = 0;
};

// ---- One isovalue's passes -------------------------------------------------------------------

template <typename T>
class isosurface_pass {
 public:
  isosurface_pass(const Volume& volume, double isovalue, const placement& place, const isosurface_params& params)
      : place_(place), params_(params) {
    field_.data = volume.voxels.data();
    field_.dims = volume.dims;
    field_.iso_stored = (isovalue - volume.rescale_intercept) / volume.rescale_slope;
    field_.sign = volume.rescale_slope >= 0 ? 1 : -1;
  }

  void count(surface_counts& counts, int threads) {
    const glm::ivec3 n = field_.dims;
    const size_t rows = size_t(n.y) * n.z;
    counts.cut_x.assign(rows, 0);
    counts.cut_y.assign(rows, 0);
    counts.cut_z.assign(rows, 0);
    counts.triangles.assign(rows, 0);
    counts.extras.assign(rows, 0);
    for_each_slab([&](layer_sides<T>& lower, layer_sides<T>& upper, int64_t k) { count_layer(counts, lower, upper, k); },
                  threads);
    // Prefix sums, in row order.
    counts.first_vertex.resize(rows + 1);
    counts.first_triangle.resize(rows + 1);
    counts.first_extra.resize(rows + 1);
    uint64_t vertices = 0, triangles = 0;
    for (size_t r = 0; r < rows; ++r) {
      counts.first_vertex[r] = vertices;
      vertices += uint64_t(counts.cut_x[r]) + counts.cut_y[r] + counts.cut_z[r];
      counts.first_triangle[r] = triangles;
      triangles += counts.triangles[r];
    }
    counts.first_vertex[rows] = vertices;
    counts.first_triangle[rows] = triangles;
    uint64_t extras = vertices;
    for (size_t r = 0; r < rows; ++r) {
      counts.first_extra[r] = extras;
      extras += counts.extras[r];
    }
    counts.first_extra[rows] = extras;
    counts.vertex_count = extras;
    counts.triangle_count = triangles;
  }

  // Writes into mesh arrays whose first `vertex_base` vertices and
  // `triangle_base` triangles belong to earlier isovalues.
  void write(const surface_counts& counts, surface_mesh& mesh, uint64_t vertex_base, uint64_t triangle_base,
             int threads) {
    for_each_slab([&](layer_sides<T>& lower, layer_sides<T>& upper,
                      int64_t k) { write_layer(counts, mesh, vertex_base, triangle_base, lower, upper, k); },
                  threads);
  }

 private:
  // Calls layer(lower, upper, k) for every layer k, with the sides of layers
  // k and k + 1 (upper is unused on the last layer); threads take whole slabs.
  template <typename Layer>
  void for_each_slab(Layer layer, int threads) {
    const int64_t nz = field_.dims.z, slabs = (nz + kSlabLayers - 1) / kSlabLayers;
    if (!params_.prepare_layers) return for_each_slab_in(0, slabs, layer, threads);
    // Out of core: stages of whole slabs, each reading layers [first - 1, end + 2).
    const int64_t per_stage = std::max<int64_t>(1, (params_.stage_layers + kSlabLayers - 1) / kSlabLayers);
    for (int64_t first = 0; first < slabs; first += per_stage) {
      const int64_t end = std::min(slabs, first + per_stage);
      params_.prepare_layers(std::max<int64_t>(0, first * kSlabLayers - 1), std::min(nz, end * kSlabLayers + 2));
      for_each_slab_in(first, end, layer, threads);
    }
  }

  template <typename Layer>
  void for_each_slab_in(int64_t first_slab, int64_t end_slab, Layer layer, int threads) {
    const int64_t nz = field_.dims.z;
    parallel_for(first_slab, end_slab, [&](int64_t slab) {
      layer_sides<T> a(field_), b(field_);
      layer_sides<T>*lower = &a, *upper = &b;
      const int64_t k_end = std::min(nz, (slab + 1) * kSlabLayers);
      lower->start_layer(slab * kSlabLayers);
      for (int64_t k = slab * kSlabLayers; k < k_end; ++k) {
        upper->start_layer(k + 1);
        layer(*lower, *upper, k);
        std::swap(lower, upper);
      }
    }, threads);
  }

  // The sides of sample row (j + y, k + z) of cell row (j, k).
  static cell_rows rows_of(layer_sides<T>& lower, layer_sides<T>& upper, int64_t j) {
    cell_rows c;
    for (int y = 0; y < 2; ++y) {
      c.rows[y][0] = &lower.row(j + y);
      c.rows[y][1] = &upper.row(j + y);
    }
    return c;
  }

  // The cell's shifted corner values.
  void corner_values(const cell_rows& rows, int64_t i, double v[8]) const {
    for (int c = 0; c < kCellCorners; ++c) v[c] = field_.at(rows.rows[(c >> 1) & 1][c >> 2]->base + size_t(i + (c & 1)));
  }

  // The triangulation of a cut cell. The corner values are read (into v) only
  // where a decider needs them: an ambiguous face or the interior joins.
  const cell_triangulation* triangulate(uint8_t pattern, const cell_rows& rows, int64_t i, double v[8]) const {
    if (!table_.decided[pattern]) return &table_.plain[pattern];
    cell_config config;
    config.inside = pattern;
    corner_values(rows, i, v);
    config.face_join = face_joins(v, config.inside);
    const cell_triangulation* t = &triangulation_of(config);
    if (t->needs_interior) {
      config.interior = interior_joins(v);
      if (config.interior) t = &triangulation_of(config);
    }
    return t;
  }

  // Marks of the cut x-edges of a row (low bit of each byte).
  static uint64_t x_cuts(const row_sides& a, int64_t start) {
    const uint64_t w = word_at(a.pair + start);
    return (w ^ w >> 1) & kLowBits;
  }
  // Marks of the cut edges between two rows, column by column.
  static uint64_t across_cuts(const row_sides& a, const row_sides& b, int64_t start) {
    return (word_at(a.pair + start) ^ word_at(b.pair + start)) & kLowBits;
  }
  // The number of cut edges between two rows.
  static uint32_t count_across(const row_sides& a, const row_sides& b, int nx) {
    if (a.uniform() && b.uniform()) return a.uniform_pair() == b.uniform_pair() ? 0 : uint32_t(nx);
    return count_marked(0, nx, [&](int64_t start) { return across_cuts(a, b, start); });
  }

  void count_layer(surface_counts& counts, layer_sides<T>& lower, layer_sides<T>& upper, int64_t k) {
    const glm::ivec3 n = field_.dims;
    for (int64_t j = 0; j < n.y; ++j) {
      const size_t r = size_t(j + int64_t(n.y) * k);
      // Cut edges starting on row (j, k).
      const row_sides& a = lower.row(j);
      if (!a.uniform())
        counts.cut_x[r] = count_marked(a.first_cut, a.last_cut + 1, [&](int64_t start) { return x_cuts(a, start); });
      if (j + 1 < n.y) counts.cut_y[r] = count_across(a, lower.row(j + 1), n.x);
      if (k + 1 < n.z) counts.cut_z[r] = count_across(a, upper.row(j), n.x);
      // The cells of cell row (j, k).
      if (j + 1 < n.y && k + 1 < n.z) {
        const cell_rows rows = rows_of(lower, upper, j);
        uint32_t triangles = 0, extras = 0;
        rows.for_each_cut_cell(n.x, [&](int64_t i, uint8_t pattern) {
          double v[8];
          const cell_triangulation* t = triangulate(pattern, rows, i, v);
          triangles += t->triangle_count;
          extras += t->extra_count;
        });
        counts.triangles[r] = triangles;
        counts.extras[r] = extras;
      }
    }
  }

  static void put_vertex(surface_mesh& mesh, uint64_t index, const surface_vertex& v) {
    mesh.positions[index] = glm::vec3(v.position);
    mesh.normals[index] = glm::vec3(v.normal);
  }

  void write_layer(const surface_counts& counts, surface_mesh& mesh, uint64_t vertex_base, uint64_t triangle_base,
                   layer_sides<T>& lower, layer_sides<T>& upper, int64_t k) {
    const glm::ivec3 n = field_.dims;
    const size_t sz = size_t(n.x) * size_t(n.y);
    for (int64_t j = 0; j < n.y; ++j) {
      const size_t r = size_t(j + int64_t(n.y) * k);
      // Step 1: the vertices of the edges starting on row (j, k): x, then y, then z.
      uint64_t next = vertex_base + counts.first_vertex[r];
      if (counts.cut_x[r]) {
        const row_sides& a = lower.row(j);
        for_each_marked(a.first_cut, a.last_cut + 1, [&](int64_t start) { return x_cuts(a, start); },
                        [&](int64_t i) {
                          const size_t at = a.base + size_t(i);
                          put_vertex(mesh, next++,
                                     edge_vertex<0>(field_, place_, {i, j, k}, at, field_.at(at), field_.at(at + 1)));
                        });
      }
      auto write_across = [&](auto axis, const row_sides& a, size_t step, const row_sides& b) {
        for_each_marked(0, n.x, [&](int64_t start) { return across_cuts(a, b, start); }, [&](int64_t i) {
          const size_t at = a.base + size_t(i);
          put_vertex(mesh, next++,
                     edge_vertex<decltype(axis)::value>(field_, place_, {i, j, k}, at, field_.at(at), field_.at(at + step)));
        });
      };
      if (counts.cut_y[r]) write_across(std::integral_constant<int, 1>(), lower.row(j), size_t(n.x), lower.row(j + 1));
      if (counts.cut_z[r]) write_across(std::integral_constant<int, 2>(), lower.row(j), sz, upper.row(j));
      if (j + 1 >= n.y || k + 1 >= n.z || counts.triangles[r] == 0) continue;
      // Step 2: the triangles of cell row (j, k). Edge e's vertex is its row's
      // first vertex of that axis plus the number of cut edges before it in the row.
      const cell_rows rows = rows_of(lower, upper, j);
      // Edge groups: x-edges of rows (y, z); y-edges of rows (0, z) at x; z-edges of rows (y, 0) at x.
      uint64_t x_next[4], y_next[2], z_next[2];
      for (int e = 0; e < 4; ++e) {
        const size_t re = size_t(j + (e & 1) + int64_t(n.y) * (k + (e >> 1)));
        x_next[e] = vertex_base + counts.first_vertex[re];
      }
      for (int z = 0; z < 2; ++z) {
        const size_t re = size_t(j + int64_t(n.y) * (k + z));
        y_next[z] = vertex_base + counts.first_vertex[re] + counts.cut_x[re];
      }
      for (int y = 0; y < 2; ++y) {
        const size_t re = size_t(j + y + int64_t(n.y) * k);
        z_next[y] = vertex_base + counts.first_vertex[re] + counts.cut_x[re] + counts.cut_y[re];
      }
      uint64_t extra_next = vertex_base + counts.first_extra[r];
      uint64_t triangle_next = triangle_base + counts.first_triangle[r];
      // Only cut cells are visited: a cell with no cut edge advances no rank.
      rows.for_each_cut_cell(n.x, [&](int64_t i, uint8_t pattern) {
        double v[8];
        const uint16_t cuts = table_.cut_edges[pattern];
        auto cut = [&](int e) { return uint64_t((cuts >> e) & 1); };
        uint64_t id[kCellEdges + kMaxExtraVertices];
        for (int e = 0; e < 4; ++e) id[e] = x_next[e];
        for (int e = 4; e < 8; ++e) id[e] = y_next[(e - 4) >> 1] + ((e & 1) ? cut(e - 1) : 0);
        for (int e = 8; e < 12; ++e) id[e] = z_next[(e - 8) >> 1] + ((e & 1) ? cut(e - 1) : 0);
        const cell_triangulation* t = triangulate(pattern, rows, i, v);
        if (t->extra_count) corner_values(rows, i, v);
        for (int x = 0; x < t->extra_count; ++x) {
          id[kCellEdges + x] = extra_next;
          put_vertex(mesh, extra_next++, extra_vertex(v, i, j, k, t->extra_edges[x]));
        }
        for (int s = 0; s < t->triangle_count; ++s) {
          auto& out = mesh.triangles[triangle_next++];
          for (int c = 0; c < 3; ++c) out[c] = uint32_t(id[t->triangles[s][c]]);
        }
        // Advance the rank of every edge at x = i in the rows.
        for (int e = 0; e < 4; ++e) x_next[e] += cut(e);
        y_next[0] += cut(4);
        y_next[1] += cut(6);
        z_next[0] += cut(8);
        z_next[1] += cut(10);
      });
    }
  }

  // The mean of the cut edges' vertices in `edges` (a cell's centre vertex).
  surface_vertex extra_vertex(const double v[8], int64_t i, int64_t j, int64_t k, uint16_t edges) const {
    surface_vertex mean{glm::dvec3(0.0), glm::dvec3(0.0)};
    int count = 0;
    for (int e = 0; e < kCellEdges; ++e) {
      if (!((edges >> e) & 1)) continue;
      const int c0 = kEdgeCorners[e][0];
      const glm::i64vec3 p(i + (c0 & 1), j + ((c0 >> 1) & 1), k + (c0 >> 2));
      const surface_vertex ev = edge_vertex(field_, place_, p, e / 4, v[c0], v[kEdgeCorners[e][1]]);
      mean.position += ev.position;
      mean.normal += ev.normal;
      ++count;
    }
    mean.position /= double(count);
    mean.normal = glm::normalize(mean.normal);
    return mean;
  }

  shifted_field<T> field_;
  placement place_;
  const isosurface_params& params_;
  const pattern_table& table_ = patterns();
};

void face_weighted_normals(surface_mesh& mesh) {
  std::vector<glm::dvec3> sum(mesh.positions.size(), glm::dvec3(0.0));
  for (const auto& t : mesh.triangles) {
    const glm::dvec3 a(mesh.positions[t[0]]), b(mesh.positions[t[1]]), c(mesh.positions[t[2]]);
    const glm::dvec3 area_normal = glm::cross(b - a, c - a);
    for (uint32_t v : t) sum[v] += area_normal;
  }
  for (size_t v = 0; v < sum.size(); ++v) {
    const double length = glm::length(sum[v]);
    if (length > 0) mesh.normals[v] = glm::vec3(sum[v] / length);
  }
}

// Resizes `v` to n elements, asking the kernel for transparent huge pages
// first: the output arrays are written once, and 4 KiB pages would cost a
// page fault per 4 KiB (a tenth of an extraction's time).
template <typename V>
void sized_on_large_pages(V& v, uint64_t n) {
  v.reserve(n);
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(v.data()) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(v.data() + n)) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  v.resize(n);
}

template <typename T>
surface_mesh extract_typed(const Volume& volume, const isosurface_params& params) {
  surface_mesh mesh;
  const glm::ivec3 n = volume.dims;
  if (n.x < 2 || n.y < 2 || n.z < 2 || params.isovalues.empty()) {
    mesh.surface_first_triangle.assign(params.isovalues.size() + 1, 0);
    return mesh;
  }
  placement place;
  place.direction = volume.direction;
  place.to_world = volume.direction * glm::dmat3(glm::dvec3(volume.spacing.x, 0, 0), glm::dvec3(0, volume.spacing.y, 0),
                                                 glm::dvec3(0, 0, volume.spacing.z));
  place.centre_of_first = volume.origin + place.to_world * glm::dvec3(0.5);
  place.gradient_scale = volume.rescale_slope / (2.0 * volume.spacing);
  place.gradient_floor = 1e-6 * data_range(volume).width();
  // Count every isovalue, size the arrays once, then write.
  std::vector<surface_counts> counts(params.isovalues.size());
  std::vector<isosurface_pass<T>> passes;
  passes.reserve(params.isovalues.size());
  uint64_t vertices = 0, triangles = 0;
  for (size_t s = 0; s < params.isovalues.size(); ++s) {
    passes.emplace_back(volume, params.isovalues[s], place, params);
    passes[s].count(counts[s], params.threads);
    vertices += counts[s].vertex_count;
    triangles += counts[s].triangle_count;
  }
  if (vertices > std::numeric_limits<uint32_t>::max())
    throw_bad_input(volume.source, "the isosurface has " + std::to_string(vertices) +
                                       " vertices, more than 32-bit indices address");
  if (params.before_allocation) params.before_allocation(vertices, triangles);
  sized_on_large_pages(mesh.positions, vertices);
  sized_on_large_pages(mesh.normals, vertices);
  sized_on_large_pages(mesh.triangles, triangles);
  mesh.surface_first_triangle.assign(1, 0);
  uint64_t vertex_base = 0, triangle_base = 0;
  for (size_t s = 0; s < params.isovalues.size(); ++s) {
    passes[s].write(counts[s], mesh, vertex_base, triangle_base, params.threads);
    vertex_base += counts[s].vertex_count;
    triangle_base += counts[s].triangle_count;
    mesh.surface_first_triangle.push_back(uint32_t(triangle_base));
  }
  if (params.normals == surface_normals::faces) face_weighted_normals(mesh);
  return mesh;
}

}  // namespace

surface_mesh extract_isosurface(const Volume& volume, const isosurface_params& params) {
  for (double iso : params.isovalues)
    if (!std::isfinite(iso)) throw_bad_input(volume.source, "the isovalue " + std::to_string(iso) + " is not finite");
  switch (volume.type) {
    case VoxelType::u8: return extract_typed<uint8_t>(volume, params);
    case VoxelType::i8: return extract_typed<int8_t>(volume, params);
    case VoxelType::u16: return extract_typed<uint16_t>(volume, params);
    case VoxelType::i16: return extract_typed<int16_t>(volume, params);
    case VoxelType::u32: return extract_typed<uint32_t>(volume, params);
    case VoxelType::i32: return extract_typed<int32_t>(volume, params);
    case VoxelType::f32: return extract_typed<float>(volume, params);
  }
  return {};
}

}  // namespace lamina
