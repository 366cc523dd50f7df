// Slabs for slice3d (GL-free): runs of consecutive lattice planes drawn as
// one polygon, so that one fragment composites several samples of its ray in
// registers and blends once, instead of one fragment and one blend per plane.
//
// A slab is the planes [first, last] of geometry/slicing.h's lattice inside
// one box. Its polygon (slab_cover_polygon) lies on plane `first`, the
// nearest, and covers every pixel whose ray meets a plane of the slab inside
// the box; the fragment shader then finds which of those samples its ray has
// inside the box and takes exactly those. Coverage only has to be
// conservative: a pixel the polygon covers needlessly composites nothing.
//
// Boxes of one slab are drawn one after the other, so a ray meeting several
// must meet them in drawing order: boxes are rows of bricks along one axis
// (merge_brick_rows, row_axis) sorted by sort_rows_front_to_back, an order no ray
// contradicts.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "geometry/bricks.h"
#include "geometry/box.h"
#include "geometry/slicing.h"

namespace lamina {

// The rays of a view in the volume's frame: parallel to `direction`
// (orthographic) or from `eye` (perspective).
struct ViewRays {
  glm::dvec3 direction{0.0, 0.0, -1.0};  // unit; the lattice normal of slice3d
  bool perspective = false;
  glm::dvec3 eye{0.0};
};

// The convex polygon on lattice plane `first` that is the projection (along
// the normal, or through the eye) of the box grown by `margin` on every side
// and cut to planes [first, last]: every ray through a point of the box on
// one of those planes crosses plane `first` inside it, at least `margin`
// (scaled by the perspective) from its edges. Planes nearer than `first` to
// a perspective eye are not allowed (slice frames drop them). Empty when the
// planes miss the grown box.
std::vector<glm::dvec3> slab_cover_polygon(const Box& box, const SliceLattice& lattice, int64_t first, int64_t last,
                                           const ViewRays& rays, double margin);

// The occupied bricks as disjoint rows: runs along `axis` (0, 1, 2: x, y,
// z) one brick thick across it. Rows, unlike boxes merged in three
// dimensions, can always be put in visibility order (three boxes can overlap
// one another in a cycle).
std::vector<BrickBox> merge_brick_rows(const BrickGrid& grid, const std::vector<uint8_t>& occupied, int axis = 0);

// Sorts rows along `axis` so that a ray meets them in list order: a row
// comes after every row it lies behind along some ray.
//
// Along a ray from the eye, each coordinate moves away from the eye's, so the
// distance in cells from the eye's cell, per axis, never falls (for
// orthographic rays the eye is at infinity and the distance is the index
// counted along the direction's sign). Sorting by the two cross axes'
// distances' sum, then the distance along the rows, respects that on every
// ray: a later row has cross distances no smaller, and if their sum is equal
// they are equal and the rows share a line along `axis`, where the distance
// along it decides.
void sort_rows_front_to_back(const BrickGrid& grid, std::vector<BrickBox>& rows, const ViewRays& rays, int axis = 0);

// The axis rows should run along for a view: the one nearest the image's
// horizontal (`image_right`, the camera's right vector in the volume's
// frame). Measured on llvmpipe (engine and aneurism, five views): rows lying
// along the image's pixel rows draw 1.1-1.3x faster than rows along the view
// or up the image, for the same samples.
int row_axis(const glm::dvec3& image_right);

}  // namespace lamina
