// Proxy geometry for slicing renderers: plane/box cross-sections and the
// world-anchored lattice of view-aligned planes (GL-free, double precision).
//
// Every slicing mode (slice3d, slice2d, bricked empty-space skipping) cuts the
// volume's box with the planes of one lattice: plane k is the set of points p
// (in the volume's frame) with dot(n, p) = k * d, n the unit view direction and
// d the sample distance. The lattice is anchored at p = 0 (the box's min
// corner in the volume's frame), so planes do not swim when the camera moves
// and every box (the volume's, or a row of bricks, geometry/slabs.h) samples
// the same planes.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <vector>

#include "lamina/geometry/box.h"

namespace lamina {

// The points p with dot(normal, p) = offset; normal is unit length.
struct Plane {
  glm::dvec3 normal{0.0, 0.0, 1.0};
  double offset = 0;
};

// The convex cross-section of `box` with `plane`, vertices counter-clockwise
// seen from +normal (looking down -normal), duplicates merged (a plane through
// a vertex or along an edge). Empty when the plane misses the box or touches
// it only in a point or an edge; a plane coincident with a face gives the face.
std::vector<glm::dvec3> slice_polygon(const Box& box, const Plane& plane);

// The range [lo, hi] of dot(n, p) over the box's points.
void box_range_along(const Box& box, const glm::dvec3& n, double& lo, double& hi);

// The signed area of a planar polygon about `normal` (positive when CCW seen from +normal).
double polygon_area(const std::vector<glm::dvec3>& polygon, const glm::dvec3& normal);

// The planes k in [first, last] of the lattice with unit `normal` and `spacing` d.
struct SliceLattice {
  glm::dvec3 normal{0.0, 0.0, -1.0};
  double spacing = 1;
  int64_t first = 0;
  int64_t last = -1;   // last < first: no plane

  int64_t count() const { return last >= first ? last - first + 1 : 0; }
  double offset(int64_t k) const { return double(k) * spacing; }
  Plane plane(int64_t k) const { return Plane{normal, offset(k)}; }
};

// The lattice planes that cut `box` with a non-empty polygon: offsets strictly
// inside the box's range along `normal`, by more than a millionth of the
// spacing, so a plane grazing a face or a vertex (no area, or a polygon that
// rasterisation and a per-fragment test could disagree on) is never drawn.
SliceLattice make_slice_lattice(const Box& box, const glm::dvec3& normal, double spacing);

// Lattice index k of the planes from back to front for a viewer looking along
// +normal (the farthest plane first): last, last - 1, ..., first.
std::vector<int64_t> back_to_front(const SliceLattice& lattice);

// Slice polygons as triangles for one draw call: each polygon a fan from
// its first vertex, in the order the planes were appended.
struct SliceMesh {
  std::vector<glm::vec4> vertices;  // 3 per triangle: xyz in the box's frame, w the plane index k
  int64_t slices = 0;               // non-empty polygons
  int64_t polygon_vertices = 0;     // their vertices before triangulation
  int64_t triangles() const { return int64_t(vertices.size() / 3); }
};

// Appends the polygons of planes k = last, last - 1, ..., first cut from
// `box` (back to front for a viewer looking along +normal).
void append_slice_mesh(const Box& box, const SliceLattice& lattice, int64_t first, int64_t last, SliceMesh& mesh);

// The box's extent along a unit direction: sum_i |n_i| * extent_i.
double extent_along(const Box& box, const glm::dvec3& direction);

// How the user asked for the sample distance (--slices / --sample-distance).
struct SamplingRequest {
  int64_t slices = 0;          // > 0: this many planes across the box's extent along the view
  double sample_distance = 0;  // > 0: world units between planes
};

// A frame never uses more planes than this across the box's diagonal, so a
// mistyped --slices cannot exhaust memory.
inline constexpr double kMaxSlicesAcrossDiagonal = 1 << 18;

// The sample distance every mode uses (the one place these rules live):
//   --sample-distance D: d = D;
//   --slices N: d = extent_along(box, direction) / N;
//   neither: 2 slices per voxel, d = smallest voxel spacing / 2.
// Throws a usage error for both set, a negative or non-finite value, or a
// distance so small that the box's diagonal would hold more than
// kMaxSlicesAcrossDiagonal planes.
double resolve_sample_distance(const Box& box, const glm::dvec3& voxel_spacing, const glm::dvec3& direction,
                               const SamplingRequest& request);

}  // namespace lamina
