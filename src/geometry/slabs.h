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
// must meet them in drawing order: the boxes are the leaves of
// geometry/brick_tree.h's tree, in the order its view gives them.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "lamina/geometry/box.h"
#include "lamina/geometry/slicing.h"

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

}  // namespace lamina
