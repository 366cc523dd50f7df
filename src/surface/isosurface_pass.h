// One isovalue's passes over the volume, in slabs of z layers: count the cut
// edges of every sample row and the triangles and extra vertices of every
// cell row, prefix-sum them into each row's first vertex and first triangle,
// then write every row's vertices and triangles at those places. Every array
// is sized before it is written, so the bytes do not depend on the threads.
// Internal to surface/isosurface.cpp.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "lamina/common/parallel.h"
#include "lamina/surface/cell_topology.h"
#include "lamina/surface/edge_vertices.h"
#include "lamina/surface/isosurface.h"
#include "lamina/surface/row_sides.h"
#include "lamina/volume/volume.h"

namespace lamina::isosurface_detail {

// Layers per slab: a slab classifies its rows once per pass, except its last
// layer's, which the next slab classifies again. Eight keeps that overhead at
// an eighth while leaving enough slabs for the threads to balance.
constexpr int64_t kSlabLayers = 8;

// The triangulations of the 256 corner patterns with no ambiguous face
// decided and no interior join, and whether the deciders can change them.
struct pattern_table {
  std::array<cell_triangulation, 256> plain;
  std::array<bool, 256> decided;
  std::array<uint16_t, 256> cut_edges;  // bit e: edge e is cut
};

inline const pattern_table& patterns() {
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

  // The normals of row (j, k)'s z-edges read row (j, k + 2), which no pass
  // of this slab has read yet (the sides come from layers k and k + 1): a
  // row ahead of its use, its cache lines are asked for, so that the sparse
  // loads at the cut edges do not each wait for memory.
  void prefetch_layer_ahead(const surface_counts& counts, int64_t j, int64_t k) const {
    const glm::ivec3 n = field_.dims;
    if (j + 1 >= n.y || k + 2 >= n.z || counts.cut_z[size_t(j + 1 + int64_t(n.y) * k)] == 0) return;
    const uint8_t* row = field_.data + (size_t(j + 1) + size_t(n.y) * size_t(k + 2)) * size_t(n.x) * sizeof(T);
    constexpr size_t kLine = 64;
    for (size_t b = 0; b < size_t(n.x) * sizeof(T); b += kLine) __builtin_prefetch(row + b);
  }

  void write_layer(const surface_counts& counts, surface_mesh& mesh, uint64_t vertex_base, uint64_t triangle_base,
                   layer_sides<T>& lower, layer_sides<T>& upper, int64_t k) {
    const glm::ivec3 n = field_.dims;
    const size_t sz = size_t(n.x) * size_t(n.y);
    for (int64_t j = 0; j < n.y; ++j) {
      const size_t r = size_t(j + int64_t(n.y) * k);
      prefetch_layer_ahead(counts, j, k);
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

}  // namespace lamina::isosurface_detail
