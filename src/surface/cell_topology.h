// The isosurface of the trilinear interpolant inside one cell, as triangles
// over the cell's cut edges: what Marching Cubes 33 tabulates, derived here
// from the interpolant itself instead of from a transcribed table.
//
// Cube conventions (used by every file of src/surface/):
//   corner c = x | y << 1 | z << 2 for x, y, z in {0, 1};
//   edges 0-3 run along x from corner 2e (edge e = y + 2z: corners (c, c|1)),
//   edges 4-7 along y (e - 4 = x + 2z: corners (c, c|2)),
//   edges 8-11 along z (e - 8 = x + 2y: corners (c, c|4));
//   face 2a + s holds the corners whose bit a equals s.
//
// A cell's surface is fixed by three kinds of facts (cell_config):
//   - which corners are inside (value >= isovalue: the equal-value rule);
//   - on each ambiguous face (inside corners on one diagonal only), whether the
//     bilinear interpolant joins the inside diagonal (asymptotic decider:
//     saddle value >= isovalue, i.e. v_p1 v_p2 >= v_n1 v_n2 for values shifted by the isovalue);
//   - inside the cell, which boundary regions of the same side the interpolant
//     joins through the interior (the z sweep of interior_joins below).
// From them cell_triangulation builds the loops the surface cuts on the cell's
// faces, groups the loops into surface components (each one the interface of an
// inside piece and an outside piece of the cell) and triangulates each
// component: one loop is a disk, two loops a tube (MC33's tunnels).
#pragma once

#include <array>
#include <cstdint>

namespace lamina {

inline constexpr int kCellCorners = 8;
inline constexpr int kCellEdges = 12;
// Corners of each edge, lower corner first.
inline constexpr std::array<std::array<int, 2>, 12> kEdgeCorners = {{
    {0, 1}, {2, 3}, {4, 5}, {6, 7},
    {0, 2}, {1, 3}, {4, 6}, {5, 7},
    {0, 4}, {1, 5}, {2, 6}, {3, 7}}};

// Interior join bits (see interior_joins): the z sweep's square corners are the
// vertical edges at (x, y) = q = x + 2y; diagonals {0, 3} and {1, 2}.
enum InteriorJoin : uint8_t {
  kInsideJoins03 = 1,
  kInsideJoins12 = 2,
  kOutsideJoins03 = 4,
  kOutsideJoins12 = 8,
};

// What decides a cell's triangulation; packed into an 18-bit key.
struct cell_config {
  uint8_t inside = 0;     // bit c: corner c is inside
  uint8_t face_join = 0;  // bit f: ambiguous face f joins its inside diagonal (0 on other faces)
  uint8_t interior = 0;   // InteriorJoin bits
  uint32_t key() const { return uint32_t(inside) | uint32_t(face_join) << 8 | uint32_t(interior) << 14; }
};

// Vertex ids of a triangulation: 0-11 the cut edges, 12 and up the cell's extra
// vertices (a disk whose every fan would cut across a face gets a centre
// vertex; a tube that no strip builds without cutting across a face gets a
// ring of three).
inline constexpr int kMaxCellTriangles = 24;
inline constexpr int kMaxExtraVertices = 6;
struct cell_triangulation {
  uint8_t triangle_count = 0;
  uint8_t extra_count = 0;
  // Whether the interior joins can change this configuration (two or more
  // boundary regions on one side); only computed for cells where they can.
  bool needs_interior = false;
  std::array<std::array<uint8_t, 3>, kMaxCellTriangles> triangles{};
  // Each extra vertex is the mean of the cut edges in its mask (its loop).
  std::array<uint16_t, kMaxExtraVertices> extra_edges{};
};

// The triangulation of `config`, built on first use and kept (thread-safe).
const cell_triangulation& triangulation_of(const cell_config& config);
// The same, built afresh (the table's builder; for tests).
cell_triangulation build_cell_triangulation(const cell_config& config);

// Bit per face of `inside` whose corners are inside on one diagonal only.
uint8_t ambiguous_faces(uint8_t inside);
// The asymptotic decider on the ambiguous faces: `v` are the corner values minus
// the isovalue (no zeros: the caller maps 0 to a tiny positive value).
uint8_t face_joins(const double v[8], uint8_t inside);
// The interior joins of the z sweep: for every height t the slice z = t is a
// bilinear square; where its corners are inside on one diagonal only, its
// saddle decides whether that diagonal (inside) or the other (outside) is
// joined through the slice. The numerator of the slice's saddle value,
// D(t) = w0 w3 - w1 w2 with w_q(t) the vertical edges' values, is quadratic in t,
// so its range over each checkerboard interval is exact.
uint8_t interior_joins(const double v[8]);

}  // namespace lamina
