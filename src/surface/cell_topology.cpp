#include "lamina/surface/cell_topology.h"

#include <algorithm>
#include <atomic>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <stdexcept>
#include <string>

namespace lamina {

namespace {

// ---- The cube's combinatorics ---------------------------------------------------------------

glm::dvec3 corner_position(int c) { return glm::dvec3(c & 1, (c >> 1) & 1, (c >> 2) & 1); }

glm::dvec3 edge_midpoint(int e) {
  return 0.5 * (corner_position(kEdgeCorners[e][0]) + corner_position(kEdgeCorners[e][1]));
}

int edge_between(int a, int b) {
  const int lower = std::min(a, b);
  switch (a ^ b) {
    case 1: return lower >> 1;
    case 2: return 4 + ((lower & 1) | ((lower >> 2) << 1));
    default: return 8 + (lower & 3);
  }
}

// The two faces an edge lies on, as a 6-bit mask.
uint8_t edge_faces(int e) {
  const int axis = e / 4;
  const int c = kEdgeCorners[e][0];
  uint8_t mask = 0;
  for (int b = 0; b < 3; ++b)
    if (b != axis) mask |= uint8_t(1 << (2 * b + ((c >> b) & 1)));
  return mask;
}

// Two edges of one face joined by a triangle edge that is not one of the
// face's segments: the neighbour cell across the face might join them too,
// and that edge would belong to four triangles. The rule that keeps the two
// cells apart: a cell may join them across its high faces (side 1) only.
bool share_low_face(int e1, int e2) { return (edge_faces(e1) & edge_faces(e2) & 0b010101) != 0; }
bool share_face(int e1, int e2) { return (edge_faces(e1) & edge_faces(e2)) != 0; }

// Face f's corners as a square: c00, c10, c01, c11 (diagonals {c00, c11} and {c10, c01}).
constexpr std::array<int, 4> make_face_square(int f) {
  const int axis = f / 2, side = f % 2;
  const int b1 = (axis + 1) % 3, b2 = (axis + 2) % 3;
  const int base = side << axis;
  return {base, base | 1 << b1, base | 1 << b2, base | 1 << b1 | 1 << b2};
}
constexpr std::array<std::array<int, 4>, 6> kFaceSquares = {make_face_square(0), make_face_square(1),
                                                            make_face_square(2), make_face_square(3),
                                                            make_face_square(4), make_face_square(5)};
const std::array<int, 4>& face_square(int f) { return kFaceSquares[size_t(f)]; }

bool is_inside(uint8_t inside, int c) { return (inside >> c) & 1; }

struct union_find {
  std::array<int, 8> parent{0, 1, 2, 3, 4, 5, 6, 7};
  int find(int c) {
    while (parent[c] != c) c = parent[c] = parent[parent[c]];
    return c;
  }
  void join(int a, int b) { parent[find(a)] = find(b); }
};

// ---- Regions: the inside and outside pieces of the cell, as sets of corners --------------------
// Every region of the cell's boundary holds a corner (a bilinear face has no
// interior extremum), and so does every piece of the cell (a trilinear
// function has none either), so pieces are unions of corners.

struct cell_regions {
  union_find inside, outside;
  int boundary_inside_regions = 0;
  int boundary_outside_regions = 0;
};

cell_regions find_regions(const cell_config& config) {
  cell_regions regions;
  for (int e = 0; e < kCellEdges; ++e) {
    const int a = kEdgeCorners[e][0], b = kEdgeCorners[e][1];
    const bool ia = is_inside(config.inside, a), ib = is_inside(config.inside, b);
    if (ia && ib) regions.inside.join(a, b);
    if (!ia && !ib) regions.outside.join(a, b);
  }
  const uint8_t ambiguous = ambiguous_faces(config.inside);
  for (int f = 0; f < 6; ++f) {
    if (!((ambiguous >> f) & 1)) continue;
    const auto q = face_square(f);
    const bool diagonal_00_11_inside = is_inside(config.inside, q[0]);
    const int p1 = diagonal_00_11_inside ? q[0] : q[1], p2 = diagonal_00_11_inside ? q[3] : q[2];
    const int n1 = diagonal_00_11_inside ? q[1] : q[0], n2 = diagonal_00_11_inside ? q[2] : q[3];
    if ((config.face_join >> f) & 1)
      regions.inside.join(p1, p2);
    else
      regions.outside.join(n1, n2);
  }
  for (int c = 0; c < kCellCorners; ++c) {
    if (is_inside(config.inside, c))
      regions.boundary_inside_regions += regions.inside.find(c) == c;
    else
      regions.boundary_outside_regions += regions.outside.find(c) == c;
  }
  // The interior joins: vertical edge q's part on the joined side holds its corner q or q + 4 on that side.
  auto side_corner = [&](int q, bool inside) {
    if (is_inside(config.inside, q) == inside) return q;
    if (is_inside(config.inside, q + 4) == inside) return q + 4;
    return -1;
  };
  auto join_through = [&](union_find& side, bool inside, int qa, int qb) {
    const int a = side_corner(qa, inside), b = side_corner(qb, inside);
    if (a >= 0 && b >= 0) side.join(a, b);
  };
  if (config.interior & kInsideJoins03) join_through(regions.inside, true, 0, 3);
  if (config.interior & kInsideJoins12) join_through(regions.inside, true, 1, 2);
  if (config.interior & kOutsideJoins03) join_through(regions.outside, false, 0, 3);
  if (config.interior & kOutsideJoins12) join_through(regions.outside, false, 1, 2);
  return regions;
}

// ---- Loops: the surface's trace on the cell's faces -----------------------------------------

struct cell_loops {
  int count = 0;
  std::array<std::array<int, 12>, 6> edges{};  // each loop's cut edges in order
  std::array<int, 6> size{};
};

// Each face contributes segments between its cut edges; a segment A -> B is
// oriented so that, seen from outside the cell, the outside corners lie on its
// left: n_F x (B - A) points to them. That is the orientation the surface's
// boundary gets from triangles whose normal points from inside to outside.
cell_loops trace_loops(const cell_config& config) {
  std::array<int, 12> next;
  next.fill(-1);
  const uint8_t ambiguous = ambiguous_faces(config.inside);
  auto add_segment = [&](int f, int a, int b) {
    const glm::dvec3 normal = double(f % 2 ? 1 : -1) * glm::dvec3(f / 2 == 0, f / 2 == 1, f / 2 == 2);
    const int outside_corner =
        is_inside(config.inside, kEdgeCorners[a][0]) ? kEdgeCorners[a][1] : kEdgeCorners[a][0];
    const glm::dvec3 pa = edge_midpoint(a), pb = edge_midpoint(b);
    if (glm::dot(glm::cross(normal, pb - pa), corner_position(outside_corner) - pa) < 0) std::swap(a, b);
    next[a] = b;
  };
  for (int f = 0; f < 6; ++f) {
    const auto q = face_square(f);
    // The square's corners in cyclic order and the edges between them.
    const std::array<int, 4> ring = {q[0], q[1], q[3], q[2]};
    std::array<int, 4> ring_edges;
    for (int i = 0; i < 4; ++i) ring_edges[i] = edge_between(ring[i], ring[(i + 1) % 4]);
    auto cut = [&](int i) {
      return is_inside(config.inside, ring[i]) != is_inside(config.inside, ring[(i + 1) % 4]);
    };
    if ((ambiguous >> f) & 1) {
      // Cut off the corners on the side the decider separates: ring corner i
      // sits between ring edges i - 1 and i.
      const bool inside_joined = (config.face_join >> f) & 1;
      for (int i = 0; i < 4; ++i)
        if (is_inside(config.inside, ring[i]) != inside_joined) add_segment(f, ring_edges[(i + 3) % 4], ring_edges[i]);
      continue;
    }
    int found[2], n = 0;
    for (int i = 0; i < 4; ++i)
      if (cut(i)) found[n++] = ring_edges[i];
    if (n == 2) add_segment(f, found[0], found[1]);
  }
  cell_loops loops;
  std::array<bool, 12> used{};
  for (int e = 0; e < kCellEdges; ++e) {
    if (next[e] < 0 || used[e]) continue;
    auto& loop = loops.edges[loops.count];
    int& size = loops.size[loops.count];
    for (int v = e; !used[v]; v = next[v]) {
      if (next[v] < 0) throw std::logic_error("cell_topology: an open loop");
      used[v] = true;
      loop[size++] = v;
    }
    ++loops.count;
  }
  return loops;
}

// ---- Triangulation: a disk per lone loop, a tube per pair ------------------------------------

struct triangle_writer {
  cell_triangulation& out;
  void add(int a, int b, int c) {
    if (out.triangle_count >= kMaxCellTriangles) throw std::logic_error("cell_topology: too many triangles");
    out.triangles[out.triangle_count++] = {uint8_t(a), uint8_t(b), uint8_t(c)};
  }
};

// A fan from one of the loop's vertices whose diagonals join no two edges of
// one face (or, failing that, of a high face only: share_low_face); else a fan
// around a centre vertex.
void triangulate_disk(const int* loop, int size, cell_triangulation& out) {
  triangle_writer writer{out};
  for (auto joins : {share_face, share_low_face})
    for (int apex = 0; apex < size; ++apex) {
      bool clean = true;
      for (int j = 2; j < size - 1 && clean; ++j) clean = !joins(loop[apex], loop[(apex + j) % size]);
      if (!clean) continue;
      for (int j = 1; j < size - 1; ++j) writer.add(loop[apex], loop[(apex + j) % size], loop[(apex + j + 1) % size]);
      return;
    }
  if (out.extra_count >= kMaxExtraVertices) throw std::logic_error("cell_topology: too many extra vertices");
  const int centre = kCellEdges + out.extra_count;
  uint16_t mask = 0;
  for (int i = 0; i < size; ++i) mask |= uint16_t(1 << loop[i]);
  out.extra_edges[out.extra_count++] = mask;
  for (int i = 0; i < size; ++i) writer.add(loop[i], loop[(i + 1) % size], centre);
}

// The table's stand-in for vertex positions: edge midpoints, and extra
// vertices at the mean of their edges' midpoints.
glm::dvec3 stand_in_position(int v, const cell_triangulation& out) {
  if (v < kCellEdges) return edge_midpoint(v);
  glm::dvec3 sum(0.0);
  int count = 0;
  for (int e = 0; e < kCellEdges; ++e)
    if ((out.extra_edges[v - kCellEdges] >> e) & 1) {
      sum += edge_midpoint(e);
      ++count;
    }
  return sum / double(count);
}

bool is_edge(int v) { return v < kCellEdges; }

// A strip between loops a and b running parallel (the same way round the
// tube they bound): a monotone walk over rungs (i, j) from (0, 0) to (m, n),
// one triangle per step; (i, j) names the rung between a[i mod m] and
// b[j mod n], so the walk starts along a, ends along b and never visits
// (m, 0), which keeps every rung distinct. Among all start pairs and walks it
// takes the shortest rungs (dynamic programming), avoiding rungs between two
// edges of one face and never taking one across a low face (share_low_face).
// False when no walk avoids the low faces.
bool triangulate_strip(const int* a, int m, const int* b, int n, cell_triangulation& out) {
  constexpr double kForbidden = 1e30;
  struct walk {
    double cost = kForbidden;
    int start_a = 0, start_b = 0;
    std::array<bool, 32> along_a{};  // each step: along a (true) or along b
  } best;
  double cost[13][13];
  bool from_a[13][13];
  // Every rung's cost, once: the walks below only shift which rungs they take.
  double rung_cost[12][12];
  for (int ia = 0; ia < m; ++ia)
    for (int ib = 0; ib < n; ++ib) {
      const int va = a[ia], vb = b[ib];
      const bool across = is_edge(va) && is_edge(vb) && share_face(va, vb);
      rung_cost[ia][ib] = across && share_low_face(va, vb)
                              ? kForbidden
                              : glm::distance(stand_in_position(va, out), stand_in_position(vb, out)) + (across ? 4.0 : 0.0);
    }
  for (int sa = 0; sa < m; ++sa)
    for (int sb = 0; sb < n; ++sb) {
      auto rung = [&](int i, int j) { return rung_cost[(sa + i) % m][(sb + j) % n]; };
      if (rung(0, 0) >= kForbidden) continue;
      for (int i = 0; i <= m; ++i)
        for (int j = 0; j <= n; ++j) cost[i][j] = kForbidden;
      cost[1][0] = rung(1, 0);
      from_a[1][0] = true;
      for (int i = 1; i <= m; ++i)
        for (int j = 0; j <= n; ++j) {
          if ((i == 1 && j == 0) || (i == m && j == 0)) continue;
          const double here = rung(i, j);
          if (here >= kForbidden) continue;
          // The last step, into (m, n), runs along b.
          const double via_a = (i > 1 || j == 0) && !(i == m && j == n) ? cost[i - 1][j] : kForbidden;
          const double via_b = j > 0 ? cost[i][j - 1] : kForbidden;
          if (std::min(via_a, via_b) >= kForbidden) continue;
          from_a[i][j] = via_a <= via_b;
          cost[i][j] = std::min(via_a, via_b) + here;
        }
      if (cost[m][n] >= best.cost) continue;
      best.cost = cost[m][n];
      best.start_a = sa;
      best.start_b = sb;
      for (int i = m, j = n, step = m + n - 1; step >= 0; --step) {
        best.along_a[size_t(step)] = from_a[i][j];
        from_a[i][j] ? --i : --j;
      }
    }
  if (best.cost >= kForbidden) return false;
  triangle_writer writer{out};
  auto va = [&](int k) { return a[(best.start_a + k) % m]; };
  auto vb = [&](int k) { return b[(best.start_b + k) % n]; };
  for (int i = 0, j = 0, step = 0; step < m + n; ++step) {
    if (best.along_a[size_t(step)]) {
      writer.add(va(i), va(i + 1), vb(j));
      ++i;
    } else {
      writer.add(vb(j + 1), vb(j), va(i));
      ++j;
    }
  }
  return true;
}

// A tube between loop a and loop b: both carry the orientation the tube
// induces on its boundary, so they run parallel once b is reversed. One strip
// where one avoids the low faces; else two strips through a ring of three
// extra vertices inside the cell (rungs to them cross no face).
void triangulate_tube(const int* a, int m, const int* b_forward, int n, cell_triangulation& out) {
  int b[12];
  for (int j = 0; j < n; ++j) b[j] = b_forward[n - 1 - j];
  const cell_triangulation before = out;
  if (triangulate_strip(a, m, b, n, out)) return;
  out = before;
  if (out.extra_count + 3 > kMaxExtraVertices) throw std::logic_error("cell_topology: too many extra vertices");
  // Ring vertex k: the mean of the k-th thirds of a and of b, aligned where their midpoints are closest.
  int shift = 0;
  double closest = 1e30;
  for (int s = 0; s < n; ++s) {
    double d = 0;
    for (int k = 0; k < 3; ++k)
      d += glm::distance(edge_midpoint(a[k * m / 3]), edge_midpoint(b[(s + k * n / 3) % n]));
    if (d < closest) {
      closest = d;
      shift = s;
    }
  }
  int ring[3];
  for (int k = 0; k < 3; ++k) {
    uint16_t mask = 0;
    for (int i = k * m / 3; i < (k + 1) * m / 3; ++i) mask |= uint16_t(1 << a[i]);
    for (int j = k * n / 3; j < (k + 1) * n / 3; ++j) mask |= uint16_t(1 << b[(shift + j) % n]);
    ring[k] = kCellEdges + out.extra_count;
    out.extra_edges[out.extra_count++] = mask;
  }
  if (!triangulate_strip(a, m, ring, 3, out) || !triangulate_strip(ring, 3, b, n, out))
    throw std::logic_error("cell_topology: no tube through the ring");
}

}  // namespace

uint8_t ambiguous_faces(uint8_t inside) {
  static const std::array<uint8_t, 256> table = [] {
    std::array<uint8_t, 256> masks{};
    for (int pattern = 0; pattern < 256; ++pattern)
      for (int f = 0; f < 6; ++f) {
        const auto& q = face_square(f);
        const bool a = is_inside(uint8_t(pattern), q[0]), d = is_inside(uint8_t(pattern), q[3]);
        const bool b = is_inside(uint8_t(pattern), q[1]), c = is_inside(uint8_t(pattern), q[2]);
        if (a == d && b == c && a != b) masks[size_t(pattern)] |= uint8_t(1 << f);
      }
    return masks;
  }();
  return table[inside];
}

uint8_t face_joins(const double v[8], uint8_t inside) {
  const uint8_t ambiguous = ambiguous_faces(inside);
  uint8_t joins = 0;
  for (int f = 0; ambiguous >> f; ++f) {
    if (!((ambiguous >> f) & 1)) continue;
    const auto& q = face_square(f);
    const double d00_11 = v[q[0]] * v[q[3]], d10_01 = v[q[1]] * v[q[2]];
    const bool inside_is_00_11 = is_inside(inside, q[0]);
    // Saddle value >= isovalue  <=>  product of the inside diagonal >= product of the outside one.
    if (inside_is_00_11 ? d00_11 >= d10_01 : d10_01 >= d00_11) joins |= uint8_t(1 << f);
  }
  return joins;
}

uint8_t interior_joins(const double v[8]) {
  // w_q(t) = b_q + t d_q along the vertical edge at square corner q.
  double b[4], d[4];
  for (int q = 0; q < 4; ++q) {
    b[q] = v[q];
    d[q] = v[q + 4] - v[q];
  }
  // {t in [0, 1] : sign * w_q(t) > 0} as [lo, hi].
  auto clip = [&](int q, double sign, double& lo, double& hi) {
    const double w0 = sign * b[q], w1 = sign * (b[q] + d[q]);
    if (w0 > 0 && w1 > 0) return;
    if (w0 <= 0 && w1 <= 0) {
      lo = 1;
      hi = 0;
      return;
    }
    const double t = w0 / (w0 - w1);
    if (w0 > 0)
      hi = std::min(hi, t);
    else
      lo = std::max(lo, t);
  };
  // D(t) = A t^2 + B t + C.
  const double A = d[0] * d[3] - d[1] * d[2];
  const double B = b[0] * d[3] + b[3] * d[0] - b[1] * d[2] - b[2] * d[1];
  const double C = b[0] * b[3] - b[1] * b[2];
  auto D = [&](double t) { return (A * t + B) * t + C; };
  auto range_of_D = [&](double lo, double hi, double& low, double& high) {
    low = std::min(D(lo), D(hi));
    high = std::max(D(lo), D(hi));
    if (A != 0) {
      const double t = -B / (2 * A);
      if (t > lo && t < hi) {
        low = std::min(low, D(t));
        high = std::max(high, D(t));
      }
    }
  };
  uint8_t joins = 0;
  for (int inside_03 = 0; inside_03 < 2; ++inside_03) {
    const double s = inside_03 ? 1.0 : -1.0;  // +: corners 0, 3 inside and 1, 2 outside
    double lo = 0, hi = 1;
    clip(0, s, lo, hi);
    clip(3, s, lo, hi);
    clip(1, -s, lo, hi);
    clip(2, -s, lo, hi);
    if (!(lo < hi)) continue;
    double low, high;
    range_of_D(lo, hi, low, high);
    if (inside_03) {
      if (high >= 0) joins |= kInsideJoins03;
      if (low < 0) joins |= kOutsideJoins12;
    } else {
      if (low <= 0) joins |= kInsideJoins12;
      if (high > 0) joins |= kOutsideJoins03;
    }
  }
  return joins;
}

cell_triangulation build_cell_triangulation(const cell_config& config) {
  cell_triangulation out;
  cell_regions regions = find_regions(config);
  out.needs_interior = regions.boundary_inside_regions > 1 || regions.boundary_outside_regions > 1;
  const cell_loops loops = trace_loops(config);
  // A loop separates the inside piece of its cut edges' inside corners from the
  // outside piece of their outside corners; loops between the same two pieces
  // bound one surface component.
  std::array<int, 6> component;
  component.fill(-1);
  for (int l = 0; l < loops.count; ++l) {
    if (component[l] >= 0) continue;
    component[l] = l;
    auto pieces = [&](int loop) {
      const int e = loops.edges[loop][0];
      const int a = kEdgeCorners[e][0], b = kEdgeCorners[e][1];
      const int in = is_inside(config.inside, a) ? a : b, out_corner = in == a ? b : a;
      return std::array<int, 2>{regions.inside.find(in), regions.outside.find(out_corner)};
    };
    const auto mine = pieces(l);
    int members[6], count = 0;
    members[count++] = l;
    for (int k = l + 1; k < loops.count; ++k)
      if (component[k] < 0 && pieces(k) == mine) {
        component[k] = l;
        members[count++] = k;
      }
    if (count == 1) {
      triangulate_disk(loops.edges[l].data(), loops.size[l], out);
    } else if (count == 2) {
      triangulate_tube(loops.edges[members[0]].data(), loops.size[members[0]], loops.edges[members[1]].data(),
                       loops.size[members[1]], out);
    } else {
      throw std::logic_error("cell_topology: a surface with " + std::to_string(count) + " loops in one cell");
    }
  }
  return out;
}

const cell_triangulation& triangulation_of(const cell_config& config) {
  // A small open-addressed cache of the configurations met: an extraction
  // meets a few hundred of the 2^18 keys, so a dense table would cost more to
  // clear than all its lookups. An entry is claimed and built by whichever
  // thread meets its key first; a thread that finds its probe run full, or an
  // entry still being built, builds its own copy and uses that.
  constexpr uint32_t kSlots = 1 << 12, kProbes = 16;
  struct table {
    std::array<cell_triangulation, kSlots> entries;
    std::array<std::atomic<uint32_t>, kSlots> keys{};  // 0 empty, key + 1 claimed
    std::array<std::atomic<uint8_t>, kSlots> ready{};
  };
  static const std::unique_ptr<table> cache = std::make_unique<table>();
  thread_local cell_triangulation scratch;
  const uint32_t key = config.key();
  // Fibonacci hashing spreads the keys' low bits (the corner pattern) over the slots.
  const uint32_t home = (key * 2654435769u) >> 20;
  for (uint32_t probe = 0; probe < kProbes; ++probe) {
    const uint32_t slot = (home + probe) & (kSlots - 1);
    uint32_t held = cache->keys[slot].load(std::memory_order_acquire);
    if (held == 0) {
      if (cache->keys[slot].compare_exchange_strong(held, key + 1, std::memory_order_acq_rel)) {
        cache->entries[slot] = build_cell_triangulation(config);
        cache->ready[slot].store(1, std::memory_order_release);
        return cache->entries[slot];
      }
    }
    if (held == key + 1) {
      if (cache->ready[slot].load(std::memory_order_acquire)) return cache->entries[slot];
      break;
    }
  }
  scratch = build_cell_triangulation(config);
  return scratch;
}

}  // namespace lamina
