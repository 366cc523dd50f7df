// Extraction in flying-edges-style passes over z layers (threads take whole
// layers; every array is sized before it is written, so the bytes do not
// depend on the threads):
//   1. count: per sample row, the cut x-, y- and z-edges that start on it;
//      per cell row, the triangles and extra vertices of its cells;
//   2. prefix sums give each row its first vertex and first triangle;
//   3. write: each row writes its vertices and each cell row its triangles,
//      naming an edge's vertex by its row's first vertex plus its rank in the row.
// A first pass takes every row's value range (once for all isovalues); the
// passes of an isovalue skip rows whose range holds no crossing, and visit
// only the cells between a cell row's first and last x-cut.
#include "lamina/surface/isosurface.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <limits>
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

template <typename T>
T load(const uint8_t* data, size_t index) {
  T value;
  std::memcpy(&value, data + index * sizeof(T), sizeof(T));
  return value;
}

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
};

// Where the volume sits in the world, and how its gradient is taken.
struct placement {
  glm::dvec3 origin{0.0};
  glm::dmat3 direction{1.0};
  glm::dvec3 spacing{1.0};
  double slope = 1;  // data units per stored unit
  double gradient_floor = 0;
};

struct surface_vertex {
  glm::dvec3 position;
  glm::dvec3 normal;
};

// The data-value gradient at sample (i, j, k) in the volume's frame (SPEC 3:
// central differences, neighbours clamped at the edges, divisor 2 h).
template <typename T>
glm::dvec3 sample_gradient(const shifted_field<T>& f, const placement& place, int64_t i, int64_t j, int64_t k) {
  const glm::ivec3 n = f.dims;
  auto value = [&](int64_t a, int64_t b, int64_t c) {
    return double(load<T>(f.data, size_t(a) + size_t(n.x) * (size_t(b) + size_t(n.y) * size_t(c))));
  };
  const int64_t i0 = std::max<int64_t>(i - 1, 0), i1 = std::min<int64_t>(i + 1, n.x - 1);
  const int64_t j0 = std::max<int64_t>(j - 1, 0), j1 = std::min<int64_t>(j + 1, n.y - 1);
  const int64_t k0 = std::max<int64_t>(k - 1, 0), k1 = std::min<int64_t>(k + 1, n.z - 1);
  return place.slope * glm::dvec3((value(i1, j, k) - value(i0, j, k)) / (2 * place.spacing.x),
                                  (value(i, j1, k) - value(i, j0, k)) / (2 * place.spacing.y),
                                  (value(i, j, k1) - value(i, j, k0)) / (2 * place.spacing.z));
}

// The vertex on the edge from sample p to its neighbour along `axis`, with
// shifted values f0 at p and f1 at the neighbour (opposite sides).
template <typename T>
surface_vertex edge_vertex(const shifted_field<T>& f, const placement& place, glm::i64vec3 p, int axis, double f0,
                           double f1) {
  const double t = std::clamp(f0 / (f0 - f1), kEdgeMargin, 1 - kEdgeMargin);
  glm::dvec3 local = glm::dvec3(p) + 0.5;
  local[axis] += t;
  surface_vertex v;
  v.position = place.origin + place.direction * (local * place.spacing);
  glm::i64vec3 q = p;
  q[axis] += 1;
  const glm::dvec3 g = (1 - t) * sample_gradient(f, place, p.x, p.y, p.z) + t * sample_gradient(f, place, q.x, q.y, q.z);
  const double length = glm::length(g);
  if (length > place.gradient_floor) {
    v.normal = place.direction * (-g / length);
  } else {
    // No gradient: the normal leaves the inside sample along the edge.
    glm::dvec3 along(0.0);
    along[axis] = f0 >= 0 ? 1 : -1;
    v.normal = place.direction * along;
  }
  return v;
}

// The sides of a row of samples, classified on first use: pair[i] =
// inside(i) | inside(i + 1) << 1, so a cell's corner pattern is four byte
// loads; shifted values are read only at cut edges.
struct row_buffer {
  std::vector<uint8_t> pair;
  size_t base = 0;  // the row's first sample
  // The first and last x-edge the surface cuts (first > last: none), so that
  // a cell row only visits the cells between its rows' cuts (flying edges' trimming).
  int first_cut = 0, last_cut = -1;
  int64_t j = -1, k = -1;
};

template <typename T>
const row_buffer* row_values(row_buffer& buffer, const shifted_field<T>& f, int64_t j, int64_t k) {
  if (buffer.j != j || buffer.k != k) {
    const int nx = f.dims.x;
    buffer.pair.resize(size_t(nx) + 1);
    buffer.base = size_t(nx) * (size_t(j) + size_t(f.dims.y) * size_t(k));
    // Inside: sign * (s - iso) >= 0. Integer samples compare with the
    // isovalue rounded into their type (s >= ceil(iso), or s <= floor(iso) for a
    // negative slope), which decides the same and runs as plain byte compares.
    uint8_t* side = buffer.pair.data();
    if constexpr (std::is_integral_v<T>) {
      const double lo = double(std::numeric_limits<T>::min()), hi = double(std::numeric_limits<T>::max());
      if (f.sign > 0) {
        const double c = std::ceil(f.iso_stored);
        if (c > hi) std::fill(side, side + nx, uint8_t(0));
        else {
          const T t = T(std::max(c, lo));
          for (int i = 0; i < nx; ++i) side[i] = load<T>(f.data, buffer.base + i) >= t;
        }
      } else {
        const double c = std::floor(f.iso_stored);
        if (c < lo) std::fill(side, side + nx, uint8_t(0));
        else {
          const T t = T(std::min(c, hi));
          for (int i = 0; i < nx; ++i) side[i] = load<T>(f.data, buffer.base + i) <= t;
        }
      }
    } else {
      const double iso = f.iso_stored;
      if (f.sign > 0)
        for (int i = 0; i < nx; ++i) side[i] = double(load<T>(f.data, buffer.base + i)) >= iso;
      else
        for (int i = 0; i < nx; ++i) side[i] = double(load<T>(f.data, buffer.base + i)) <= iso;
    }
    side[nx] = side[nx - 1];
    buffer.first_cut = 0;
    while (buffer.first_cut < nx && side[buffer.first_cut] == side[buffer.first_cut + 1]) ++buffer.first_cut;
    buffer.last_cut = nx - 1;
    while (buffer.last_cut >= 0 && side[buffer.last_cut] == side[buffer.last_cut + 1]) --buffer.last_cut;
    for (int i = 0; i < nx; ++i) side[i] = uint8_t(side[i] | side[i + 1] << 1);
    buffer.j = j;
    buffer.k = k;
  }
  return &buffer;
}

// The shifted value range of each sample row, from the stored range of each row.
struct row_ranges {
  std::vector<double> min, max;  // stored values
};

template <typename T>
row_ranges find_row_ranges(const Volume& volume, int threads) {
  const glm::ivec3 n = volume.dims;
  row_ranges ranges;
  ranges.min.resize(size_t(n.y) * n.z);
  ranges.max.resize(size_t(n.y) * n.z);
  const uint8_t* data = volume.voxels.data();
  parallel_for(0, n.z, [&](int64_t k) {
    for (int64_t j = 0; j < n.y; ++j) {
      const size_t base = volume.index(0, j, k);
      T lo = load<T>(data, base), hi = lo;
      for (int i = 1; i < n.x; ++i) {
        const T v = load<T>(data, base + i);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      ranges.min[size_t(j + int64_t(n.y) * k)] = double(lo);
      ranges.max[size_t(j + int64_t(n.y) * k)] = double(hi);
    }
  }, threads);
  return ranges;
}

// Counts of one isovalue's surface, then its first vertex and triangle per row.
struct surface_counts {
  // Per sample row r = j + ny k: cut edges starting on it along x, y, z.
  std::vector<uint32_t> cut_x, cut_y, cut_z;
  // Per cell row (same index r): triangles and extra vertices.
  std::vector<uint32_t> triangles, extras;
  std::vector<uint64_t> first_vertex, first_extra, first_triangle;
  uint64_t vertex_count = 0, triangle_count = 0;
};

template <typename T>
class isosurface_pass {
 public:
  isosurface_pass(const Volume& volume, const row_ranges& ranges, double isovalue, const placement& place)
      : ranges_(ranges), place_(place) {
    field_.data = volume.voxels.data();
    field_.dims = volume.dims;
    field_.sign = volume.rescale_slope < 0 ? -1 : 1;
    field_.iso_stored = (isovalue - volume.rescale_intercept) / volume.rescale_slope;
  }

  // Whether samples rows (j0..j1, k0..k1) hold both sides, from their stored ranges.
  bool rows_cross(int64_t j0, int64_t j1, int64_t k0, int64_t k1) const {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    const int64_t ny = field_.dims.y;
    for (int64_t k = k0; k <= k1; ++k)
      for (int64_t j = j0; j <= j1; ++j) {
        lo = std::min(lo, ranges_.min[size_t(j + ny * k)]);
        hi = std::max(hi, ranges_.max[size_t(j + ny * k)]);
      }
    // Inside: sign * (s - iso) >= 0. Both sides occur unless every sample is on one.
    const double a = field_.sign * (lo - field_.iso_stored), b = field_.sign * (hi - field_.iso_stored);
    return std::min(a, b) < 0 && std::max(a, b) >= 0;
  }

  void count(surface_counts& counts, int threads) {
    const glm::ivec3 n = field_.dims;
    const size_t rows = size_t(n.y) * n.z;
    counts.cut_x.assign(rows, 0);
    counts.cut_y.assign(rows, 0);
    counts.cut_z.assign(rows, 0);
    counts.triangles.assign(rows, 0);
    counts.extras.assign(rows, 0);
    parallel_for(0, n.z, [&](int64_t k) { count_layer(counts, k); }, threads);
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
    parallel_for(0, field_.dims.z, [&](int64_t k) { write_layer(counts, mesh, vertex_base, triangle_base, k); },
                 threads);
  }

 private:
  struct layer_rows {
    row_buffer buffers[4];
    // Rows (j, k), (j + 1, k), (j, k + 1), (j + 1, k + 1): row (y, z) of a cell row.
    const row_buffer* buffer(const shifted_field<T>& f, int64_t j, int64_t k, int y, int z) {
      const int64_t rj = j + y, rk = k + z;
      for (auto& b : buffers)
        if (b.j == rj && b.k == rk) return &b;
      // Evict a buffer this cell row does not use.
      for (auto& b : buffers)
        if (b.j < j || b.j > j + 1 || b.k < k || b.k > k + 1) return row_values(b, f, rj, rk);
      return row_values(buffers[0], f, rj, rk);
    }
  };

  // The corner pattern of cell i of a cell row: bit c = x | y << 1 | z << 2.
  static uint8_t corner_pattern(const row_buffer* rows[2][2], int64_t i) {
    return uint8_t(rows[0][0]->pair[i] | rows[1][0]->pair[i] << 2 | rows[0][1]->pair[i] << 4 |
                   rows[1][1]->pair[i] << 6);
  }
  // The cells of a cell row that can be cut: outside the span of its rows'
  // x-cuts every cell has the pattern of the span's end cells, so those runs
  // are skipped whole when that pattern is all inside or all outside.
  static std::pair<int64_t, int64_t> cell_span(const row_buffer* rows[2][2], int nx) {
    int first = nx, last = -1;
    for (int y = 0; y < 2; ++y)
      for (int z = 0; z < 2; ++z) {
        first = std::min(first, rows[y][z]->first_cut);
        last = std::max(last, rows[y][z]->last_cut);
      }
    auto uniform = [&](int64_t i) {
      const uint8_t p = corner_pattern(rows, i);
      return p == 0 || p == 0xff;
    };
    if (last < 0) return uniform(0) ? std::pair<int64_t, int64_t>{0, 0} : std::pair<int64_t, int64_t>{0, nx - 1};
    const int64_t begin = uniform(0) ? first : 0;
    const int64_t end = uniform(nx - 2) ? last + 1 : nx - 1;
    return {begin, end};
  }

  // The cell's shifted corner values.
  void corner_values(const row_buffer* rows[2][2], int64_t i, double v[8]) const {
    for (int c = 0; c < kCellCorners; ++c) v[c] = field_.at(rows[(c >> 1) & 1][c >> 2]->base + size_t(i + (c & 1)));
  }

  // The triangulation of a cut cell. The corner values are read (into v) only
  // where a decider needs them: an ambiguous face or the interior joins.
  const cell_triangulation* triangulate(cell_config config, const row_buffer* rows[2][2], int64_t i,
                                        double v[8]) const {
    if (ambiguous_faces(config.inside) == 0) {
      const cell_triangulation* t = &triangulation_of(config);
      if (!t->needs_interior) return t;
    }
    corner_values(rows, i, v);
    config.face_join = face_joins(v, config.inside);
    const cell_triangulation* t = &triangulation_of(config);
    if (t->needs_interior) {
      config.interior = interior_joins(v);
      if (config.interior) t = &triangulation_of(config);
    }
    return t;
  }

  void count_layer(surface_counts& counts, int64_t k) {
    const glm::ivec3 n = field_.dims;
    layer_rows rows;
    for (int64_t j = 0; j < n.y; ++j) {
      const size_t r = size_t(j + int64_t(n.y) * k);
      // Cut edges starting on row (j, k).
      if (rows_cross(j, j, k, k)) {
        const uint8_t* a = rows.buffer(field_, j, k, 0, 0)->pair.data();
        uint32_t cuts = 0;
        for (int i = 0; i + 1 < n.x; ++i) cuts += (a[i] ^ a[i] >> 1) & 1;
        counts.cut_x[r] = cuts;
      }
      auto count_across = [&](int y, int z) {
        const uint8_t* a = rows.buffer(field_, j, k, 0, 0)->pair.data();
        const uint8_t* b = rows.buffer(field_, j, k, y, z)->pair.data();
        uint32_t cuts = 0;
        for (int i = 0; i < n.x; ++i) cuts += (a[i] ^ b[i]) & 1;
        return cuts;
      };
      if (j + 1 < n.y && rows_cross(j, j + 1, k, k)) counts.cut_y[r] = count_across(1, 0);
      if (k + 1 < n.z && rows_cross(j, j, k, k + 1)) counts.cut_z[r] = count_across(0, 1);
      // The cells of cell row (j, k).
      if (j + 1 < n.y && k + 1 < n.z && rows_cross(j, j + 1, k, k + 1)) {
        const row_buffer* cell_rows[2][2];
        for (int y = 0; y < 2; ++y)
          for (int z = 0; z < 2; ++z) cell_rows[y][z] = rows.buffer(field_, j, k, y, z);
        uint32_t triangles = 0, extras = 0;
        const auto [begin, end] = cell_span(cell_rows, n.x);
        for (int64_t i = begin; i < end; ++i) {
          cell_config config;
          config.inside = corner_pattern(cell_rows, i);
          if (config.inside == 0 || config.inside == 0xff) continue;
          double v[8];
          const cell_triangulation* t = triangulate(config, cell_rows, i, v);
          triangles += t->triangle_count;
          extras += t->extra_count;
        }
        counts.triangles[r] = triangles;
        counts.extras[r] = extras;
      }
    }
  }

  void put_vertex(surface_mesh& mesh, uint64_t index, const surface_vertex& v) {
    mesh.positions[index] = glm::vec3(v.position);
    mesh.normals[index] = glm::vec3(glm::normalize(v.normal));
  }

  void write_layer(const surface_counts& counts, surface_mesh& mesh, uint64_t vertex_base, uint64_t triangle_base,
                   int64_t k) {
    const glm::ivec3 n = field_.dims;
    layer_rows rows;
    for (int64_t j = 0; j < n.y; ++j) {
      const size_t r = size_t(j + int64_t(n.y) * k);
      // Step 1: the vertices of the edges starting on row (j, k): x, then y, then z.
      uint64_t next = vertex_base + counts.first_vertex[r];
      auto write_edges = [&](int axis, const row_buffer* a, const row_buffer* b) {
        for (int64_t i = 0; i < n.x - (axis == 0); ++i) {
          const bool cut = axis == 0 ? (a->pair[i] ^ a->pair[i] >> 1) & 1 : (a->pair[i] ^ b->pair[i]) & 1;
          if (!cut) continue;
          const double f0 = field_.at(a->base + i), f1 = field_.at(axis == 0 ? a->base + i + 1 : b->base + i);
          put_vertex(mesh, next++, edge_vertex(field_, place_, {i, j, k}, axis, f0, f1));
        }
      };
      if (counts.cut_x[r]) write_edges(0, rows.buffer(field_, j, k, 0, 0), nullptr);
      if (counts.cut_y[r]) write_edges(1, rows.buffer(field_, j, k, 0, 0), rows.buffer(field_, j, k, 1, 0));
      if (counts.cut_z[r]) write_edges(2, rows.buffer(field_, j, k, 0, 0), rows.buffer(field_, j, k, 0, 1));
      if (j + 1 >= n.y || k + 1 >= n.z || counts.triangles[r] == 0) continue;
      // Step 2: the triangles of cell row (j, k). Edge e's vertex is its row's
      // first vertex of that axis plus the number of cut edges before it in the row.
      const row_buffer* cell_rows[2][2];
      for (int y = 0; y < 2; ++y)
        for (int z = 0; z < 2; ++z) cell_rows[y][z] = rows.buffer(field_, j, k, y, z);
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
      const auto [begin, end] = cell_span(cell_rows, n.x);
      for (int64_t i = begin; i < end; ++i) {
        cell_config config;
        config.inside = corner_pattern(cell_rows, i);
        // A cell with no cut edge advances no rank.
        if (config.inside == 0 || config.inside == 0xff) continue;
        double v[8];
        auto cut = [&](int e) { return ((config.inside >> kEdgeCorners[e][0]) ^ (config.inside >> kEdgeCorners[e][1])) & 1; };
        uint64_t id[kCellEdges + kMaxExtraVertices];
        for (int e = 0; e < 4; ++e) id[e] = x_next[e];
        for (int e = 4; e < 8; ++e) id[e] = y_next[(e - 4) >> 1] + ((e & 1) && cut(e - 1) ? 1 : 0);
        for (int e = 8; e < 12; ++e) id[e] = z_next[(e - 8) >> 1] + ((e & 1) && cut(e - 1) ? 1 : 0);
        if (const cell_triangulation* t = triangulate(config, cell_rows, i, v)) {
          if (t->extra_count) corner_values(cell_rows, i, v);
          for (int x = 0; x < t->extra_count; ++x) {
            id[kCellEdges + x] = extra_next;
            put_vertex(mesh, extra_next++, extra_vertex(v, i, j, k, t->extra_edges[x]));
          }
          for (int s = 0; s < t->triangle_count; ++s) {
            auto& out = mesh.triangles[triangle_next++];
            for (int c = 0; c < 3; ++c) out[c] = uint32_t(id[t->triangles[s][c]]);
          }
        }
        // Advance the rank of every edge at x = i in the rows.
        for (int e = 0; e < 4; ++e) x_next[e] += cut(e);
        y_next[0] += cut(4);
        y_next[1] += cut(6);
        z_next[0] += cut(8);
        z_next[1] += cut(10);
      }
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
    return mean;
  }

  shifted_field<T> field_;
  const row_ranges& ranges_;
  placement place_;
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

template <typename T>
surface_mesh extract_typed(const Volume& volume, const isosurface_params& params) {
  surface_mesh mesh;
  const glm::ivec3 n = volume.dims;
  if (n.x < 2 || n.y < 2 || n.z < 2 || params.isovalues.empty()) {
    mesh.surface_first_triangle.assign(params.isovalues.size() + 1, 0);
    return mesh;
  }
  placement place;
  place.origin = volume.origin;
  place.direction = volume.direction;
  place.spacing = volume.spacing;
  place.slope = volume.rescale_slope;
  place.gradient_floor = 1e-6 * data_range(volume).width();
  const row_ranges ranges = find_row_ranges<T>(volume, params.threads);
  // Count every isovalue, size the arrays once, then write.
  std::vector<surface_counts> counts(params.isovalues.size());
  std::vector<isosurface_pass<T>> passes;
  passes.reserve(params.isovalues.size());
  uint64_t vertices = 0, triangles = 0;
  for (size_t s = 0; s < params.isovalues.size(); ++s) {
    passes.emplace_back(volume, ranges, params.isovalues[s], place);
    passes[s].count(counts[s], params.threads);
    vertices += counts[s].vertex_count;
    triangles += counts[s].triangle_count;
  }
  if (vertices > std::numeric_limits<uint32_t>::max())
    throw_bad_input(volume.source, "the isosurface has " + std::to_string(vertices) +
                                       " vertices, more than 32-bit indices address");
  mesh.positions.resize(vertices);
  mesh.normals.resize(vertices);
  mesh.triangles.resize(triangles);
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
