// Bricks for empty-space skipping (GL-free): the volume's voxels cut into
// cubes of brick_size^3, the value range each one can show, boxes of whole
// bricks, and their slice polygons on the plane lattice of geometry/slicing.h.
//
// Boxes of bricks are drawn side by side on the same plane, so their polygons
// must tile it exactly: no pixel on a shared edge drawn twice or not at all,
// whichever bricks are drawn. brick_slice_polygon gives every box a vertex
// wherever the plane crosses a grid line on the box's surface, each computed
// from that one grid cell edge alone; boxes that share a face (or part of
// one) then have bit-identical vertices along it, with no T-junctions, and
// rasterisation is watertight across them. Given the marks of the drawn
// boxes' edges (mark_box_edges), it keeps only the crossings of lines on some
// box's edge: the others are inside a straight polygon edge on both sides.
#pragma once

#include <cstdint>
#include <glm/ext/vector_int3_sized.hpp>
#include <glm/vec3.hpp>
#include <vector>

#include "geometry/box.h"
#include "geometry/slicing.h"

namespace lamina {

struct BrickGrid {
  glm::ivec3 dims{0};          // voxels per axis
  glm::dvec3 spacing{1.0};     // world units per voxel
  int brick_size = 16;         // voxels per brick side
  glm::ivec3 bricks{0};        // bricks per axis: ceil(dims / brick_size)

  int64_t count() const { return int64_t(bricks.x) * bricks.y * bricks.z; }
  int64_t index(int i, int j, int k) const { return i + int64_t(bricks.x) * (j + int64_t(bricks.y) * k); }
  // Grid line i along `axis` (0 <= i <= bricks[axis]) in the volume's frame;
  // the last brick ends at the volume's face.
  double line(int axis, int i) const;
  glm::dvec3 node(int i, int j, int k) const { return {line(0, i), line(1, j), line(2, k)}; }
};

// The grid of a volume with `dims` voxels of `spacing`; brick_size >= 1.
BrickGrid make_brick_grid(const glm::ivec3& dims, const glm::dvec3& spacing, int brick_size);

// The values a brick's box can show under trilinear filtering: the range of
// the voxels whose cells touch it, i.e. its own voxels and one more on every
// side (clamped at the volume's faces, as CLAMP_TO_EDGE does).
struct BrickRange {
  float lo = 0;
  float hi = 0;
};

// One range per brick, indexed by BrickGrid::index; `values` holds the
// volume's data values, x fastest (dims.x * dims.y * dims.z of them).
std::vector<BrickRange> brick_ranges(const BrickGrid& grid, const std::vector<float>& values);

// Each brick's range joined with those of the neighbours at offsets
// [reach_lo, reach_hi] per axis (each within -1..1): the values a straight
// segment starting in the brick, no longer than a brick's smallest side and
// heading that way, can meet (pre-integrated slabs reach into the next brick).
std::vector<BrickRange> dilate_brick_ranges(const BrickGrid& grid, const std::vector<BrickRange>& ranges,
                                            const glm::ivec3& reach_lo, const glm::ivec3& reach_hi);

// A box of whole bricks: [lo, hi) in brick indices.
struct BrickBox {
  glm::ivec3 lo{0};
  glm::ivec3 hi{0};
};

// The box in the volume's frame.
Box brick_box_bounds(const BrickGrid& grid, const BrickBox& box);

// The occupied bricks (occupied[index] != 0) as disjoint boxes: runs along x,
// stacked along y while a run of the same extent continues, then along z.
// The whole grid, when every brick is occupied, is one box.
std::vector<BrickBox> merge_bricks(const BrickGrid& grid, const std::vector<uint8_t>& occupied);

// The cross-section of `box` with `plane`, counter-clockwise seen from
// +normal, with a vertex at every crossing of a grid line on the box's
// surface. A plane coincident with a face shared by two boxes belongs to the
// box before it along the normal (its far face), so it is drawn once. Empty
// when the plane misses the box or touches it in a point or an edge.
// `intermediate` (when given) is set when some vertex lies inside an edge of
// the polygon rather than at a corner: a fan from a vertex would then leave a
// T-junction, so the caller fans from the centroid.
std::vector<glm::dvec3> brick_slice_polygon(const BrickGrid& grid, const BrickBox& box, const Plane& plane,
                                            bool* intermediate = nullptr);

// Which cell edges of the grid (the segments between neighbouring grid
// nodes) lie on an edge of one of a set of disjoint boxes. Where two boxes'
// polygons share a segment, a vertex inside it is needed only where the plane
// crosses such a cell edge (there some box has a polygon corner); both boxes
// see the same marks, so they still get the same vertices along it.
struct BoxEdgeMarks {
  glm::ivec3 nodes{0};         // grid nodes per axis: bricks + 1
  std::vector<uint8_t> marks;  // per node (x fastest), bit a: the cell edge to the next node along axis a

  bool marked(const glm::ivec3& node, int axis) const {
    return (marks[size_t(node.x + int64_t(nodes.x) * (node.y + int64_t(nodes.y) * node.z))] >> axis) & 1;
  }
};

BoxEdgeMarks mark_box_edges(const BrickGrid& grid, const std::vector<BrickBox>& boxes);

// brick_slice_polygon with a vertex only where the plane crosses a cell edge
// marked in `edges` (which must mark the edges of `box` and of every box
// drawn beside it on the same planes): the same pixels with fewer vertices.
std::vector<glm::dvec3> brick_slice_polygon(const BrickGrid& grid, const BrickBox& box, const Plane& plane,
                                            const BoxEdgeMarks* edges, bool* intermediate);

// The lattice planes [first, last] that can cut `box` (a superset of those
// brick_slice_polygon gives a polygon for; first > last when none).
void brick_plane_range(const BrickGrid& grid, const BrickBox& box, const SliceLattice& lattice, int64_t& first,
                       int64_t& last);

}  // namespace lamina
